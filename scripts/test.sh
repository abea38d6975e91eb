#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs what is missing, then
#   1. configures, builds and tests the `ci` preset (GCC 12, optimized, assertions on): every test;
#   2. builds the test suite and the libFuzzer targets with clang-14 under ASan + UBSan and runs the
#      tests there (scripts/test-sanitizers.sh; a subset, see its header), the committed fuzz corpus
#      included;
#   3. fuzzes every target for a bounded time (scripts/fuzz-long.sh --seconds, two at a time).
# Each step's wall time is printed when it ends, and all of them at the end (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
fuzz_seconds=${ISECT_CI_FUZZ_SECONDS:-30}
# Each step's wall time, printed as it ends and summed up at the end (docs/reliability.md, "CI budget").
times=()
step() {
  local name=$1 start=$SECONDS
  shift
  "$@"
  times+=("$(printf '%5d s  %s' $((SECONDS - start)) "$name")")
  echo "test.sh: $name took $((SECONDS - start)) s"
}
step "install-deps" bash scripts/install-deps.sh
# The CGAL demo meshes (Debian's libcgal-demo, cached outside the tree) for the real-mesh cases; without
# them (no apt package lists, no network) those cases are skipped, and the run says so.
step "fetch-meshes" bash -c 'bash scripts/fetch-meshes.sh > /dev/null || echo "real meshes not fetched (scripts/fetch-meshes.sh failed): real-mesh cases are skipped"'
step "ci workflow (GCC build + tests)" cmake --workflow --preset ci
step "sanitizers (clang build + tests)" bash scripts/test-sanitizers.sh
step "fuzzing" bash scripts/fuzz-long.sh --seconds "$fuzz_seconds" --no-build --corpus out/ci-fuzz-corpus --log out/ci-fuzz.log
echo "test.sh: all steps passed in $SECONDS s"
printf '%s\n' "${times[@]}"
