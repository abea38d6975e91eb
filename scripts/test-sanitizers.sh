#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (GCC, the `asan` preset:
# -fsanitize=address,undefined -fno-sanitize-recover=undefined, leak detection on): builds it and
# runs the tests through ctest. Any sanitizer report fails the test that caused it.
#
#   scripts/test-sanitizers.sh            # the CI subset below
#   scripts/test-sanitizers.sh --all      # every test (about SANITIZER_ALL_MINUTES on 2 cores)
#
# The subset. Under the sanitizers the tests run several times slower than in the ci build; the CI
# budget (scripts/test.sh, docs/reliability.md: the whole .ci/run within 25 minutes on 2 cores) has
# no room for all of them. What is left out, and why:
#   * perf_test (timer tests, RUN_SERIAL) and the benchmarks: they measure speed, which the
#     sanitizers distort, and touch no code the other tests do not;
#   * InstallConsumer: it re-configures and rebuilds a consumer project with the sanitizer flags,
#     minutes of compiling for a check of the install layout only;
#   * BoxKernelsMaxIsa_*: box_kernels_test again with fewer ISAs, whose code the full run covers;
#   * leaks_test, cli_fuzz_test and campaign_test: campaigns of 10^5–10^6 rays each, the long pole
#     under ASan; the same kernels, reference and oracle code runs in the other tests, and
#     scripts/test.sh replays the fuzz corpus through the libFuzzer targets (ASan + UBSan too).
# Everything else runs: kernels at every ISA, the exact reference, the Embree oracle, every parser
# and writer, the CLI, raygen, the frozen regression cases.
set -euo pipefail
cd "$(dirname "$0")/.."

exclude='^(InstallConsumer|BoxKernelsMaxIsa_.*|Perf.*|Timer.*|Leaks.*|Leak.*|CliFuzz.*|Campaign.*)$'
if [ "${1:-}" = "--all" ]; then
  exclude=''
elif [ $# -gt 0 ]; then
  echo "test-sanitizers.sh: unknown option '$1' (only --all)" >&2
  exit 2
fi

bash scripts/install-deps.sh
cmake --preset asan > /dev/null
cmake --build --preset asan
# halt_on_error: the first report fails the test; UBSan already stops (-fno-sanitize-recover).
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [ -n "$exclude" ]; then
  ctest --preset asan -E "$exclude"
else
  ctest --preset asan
fi
