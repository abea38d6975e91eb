#!/usr/bin/env bash
# The test suite and the libFuzzer targets under AddressSanitizer + UndefinedBehaviorSanitizer: the
# `fuzz` preset (clang-14, -fsanitize=address,undefined -fno-sanitize-recover=undefined on every
# library, test and fuzz target; leak detection on) is configured, built and tested through ctest,
# which also replays the committed fuzz corpus (FuzzCorpus_*). Any sanitizer report fails the test
# that caused it.
#
#   scripts/test-sanitizers.sh            # the CI subset (the `fuzz` test preset's filter)
#   scripts/test-sanitizers.sh --all      # every test
#
# The subset leaves out, to fit the CI budget (docs/reliability.md):
#   * perf_test (Perf*, Timer*) and the install check (InstallConsumer): they time code or
#     re-configure a consumer project, and touch no code the other tests do not;
#   * BoxKernelsMaxIsa_*: box_kernels_test again with fewer ISAs, whose code the full run covers;
#   * Contracts.HoldForEveryVariantIsaAndDistribution: the whole default campaign, about 7 minutes
#     under the sanitizers; the other campaign tests (one family or distribution each) run.
# The `asan` preset builds the same suite with GCC 12 instead (about four times longer to compile).
set -euo pipefail
cd "$(dirname "$0")/.."

all=0
if [ "${1:-}" = "--all" ]; then
  all=1
elif [ $# -gt 0 ]; then
  echo "test-sanitizers.sh: unknown option '$1' (only --all)" >&2
  exit 2
fi

bash scripts/install-deps.sh
cmake --preset fuzz > /dev/null
cmake --build --preset fuzz
if [ "$all" = 1 ]; then
  ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/fuzz --output-on-failure -j 2
else
  ctest --preset fuzz
fi
