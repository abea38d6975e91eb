#!/usr/bin/env bash
# Fuzz campaigns with the libFuzzer targets of fuzz/ (docs/reliability.md).
#
#   scripts/fuzz-long.sh --hours H [--targets a,b] [--jobs N]   long local campaign, H hours of wall time
#   scripts/fuzz-long.sh --seconds S [--targets a,b]            short mode (CI): S seconds per target
#
# Options:
#   --targets a,b     a subset of the targets (default: all of them, see TARGETS below)
#   --jobs N          targets run in parallel, N at a time (default: the core count). With --hours the
#                     wall time is shared out: each target gets H·3600·N / (number of targets) seconds.
#   --preset P        fuzz (default: ASan + UBSan) or fuzz-ubsan (UBSan only, about 2.5 times the
#                     executions per second of the parser targets; it cannot see memory errors that do
#                     not crash, nor enforce -malloc_limit_mb, which needs ASan's allocator)
#   --build-dir DIR   the build to use (default build/P); it is configured with the preset and the
#                     targets are built first, unless --no-build
#   --corpus DIR      working corpus, one folder per target (default out/fuzz-corpus); it starts as a
#                     copy of fuzz/corpus/<target> plus fresh seeds (fuzz_make_seeds) and keeps what
#                     libFuzzer adds, so later campaigns resume from it
#   --log FILE        summary lines are appended here (default out/fuzz-long.log)
#   --markdown        also print the results as markdown table rows (for docs/reliability.md)
#   --no-build        use the binaries in the build directory as they are
#
# Each target runs with -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10: an allocation past
# 1 GiB or an input that takes longer than 10 s is a finding like a crash or a sanitizer report.
# Findings are written to out/fuzz-findings/<target>/ (crash-*, leak-*, timeout-*, oom-*); a target
# stops at its first finding. For each target the script prints executions, executions per second,
# libFuzzer's coverage (cov: edges, ft: features) and the corpus size at the end, and the number of
# findings; the exit status is 1 when there is a finding, 2 for bad usage or a build failure.
set -euo pipefail
cd "$(dirname "$0")/.."

TARGETS=(fuzz_box fuzz_triangle fuzz_quadric fuzz_watertight fuzz_rays_csv fuzz_scene_json fuzz_off fuzz_obj fuzz_ply)

die() {
  echo "fuzz-long.sh: $*" >&2
  exit 2
}

hours=""
seconds=""
targets=("${TARGETS[@]}")
jobs=$(nproc)
preset=fuzz
build=""
corpus=out/fuzz-corpus
log=out/fuzz-long.log
markdown=0
do_build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --hours) hours=${2:-}; shift 2 ;;
    --seconds) seconds=${2:-}; shift 2 ;;
    --targets) IFS=, read -r -a targets <<< "${2:-}"; shift 2 ;;
    --jobs) jobs=${2:-}; shift 2 ;;
    --preset) preset=${2:-}; shift 2 ;;
    --build-dir) build=${2:-}; shift 2 ;;
    --corpus) corpus=${2:-}; shift 2 ;;
    --log) log=${2:-}; shift 2 ;;
    --markdown) markdown=1; shift ;;
    --no-build) do_build=0; shift ;;
    -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[ -n "$hours" ] || [ -n "$seconds" ] || die "give --hours H or --seconds S"
[ -z "$hours" ] || [ -z "$seconds" ] || die "give --hours or --seconds, not both"
case "$preset" in fuzz|fuzz-ubsan) ;; *) die "--preset is fuzz or fuzz-ubsan, got '$preset'" ;; esac
[ -n "$build" ] || build=build/$preset
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || die "--jobs needs a positive integer, got '$jobs'"
for t in "${targets[@]}"; do
  [[ " ${TARGETS[*]} " == *" $t "* ]] || die "unknown target '$t' (targets: ${TARGETS[*]})"
done
if [ -n "$hours" ]; then
  [[ "$hours" =~ ^[0-9]*\.?[0-9]+$ ]] || die "--hours needs a number, got '$hours'"
  per_target=$(awk -v h="$hours" -v j="$jobs" -v n="${#targets[@]}" \
    'BEGIN { if (j > n) j = n; s = int(h * 3600 * j / n); print (s < 1 ? 1 : s) }')
else
  [[ "$seconds" =~ ^[1-9][0-9]*$ ]] || die "--seconds needs a positive integer, got '$seconds'"
  per_target=$seconds
fi

if [ "$do_build" = 1 ]; then
  if [ "$build" = "build/$preset" ]; then
    cmake --preset "$preset" > /dev/null || die "configuring the $preset preset failed"
  else
    cmake --preset "$preset" -B "$build" > /dev/null || die "configuring the $preset preset in $build failed"
  fi
  cmake --build "$build" -j "$(nproc)" --target "${targets[@]}" fuzz_make_seeds > /dev/null ||
    die "building the fuzz targets failed (cmake --build $build)"
fi
for t in "${targets[@]}" fuzz_make_seeds; do
  [ -x "$build/fuzz/$t" ] || die "$build/fuzz/$t is missing (build the $preset preset first, or drop --no-build)"
done

# The commit the targets were built from: read before the campaign, which may outlast later commits.
rev=$(git rev-parse --short HEAD 2> /dev/null || echo unknown)
findings_dir=out/fuzz-findings
run_dir=$(mktemp -d "${TMPDIR:-/tmp}/isect-fuzz.XXXXXX")
trap 'rm -rf "$run_dir"' EXIT
mkdir -p "$corpus" "$findings_dir" "$(dirname "$log")"
"$build/fuzz/fuzz_make_seeds" "$run_dir/seeds" || die "fuzz_make_seeds failed"

run_target() {
  local t=$1
  local dir=$corpus/$t
  mkdir -p "$dir" "$findings_dir/$t"
  [ -d "fuzz/corpus/$t" ] && cp -n fuzz/corpus/"$t"/* "$dir"/ 2> /dev/null || true
  cp -n "$run_dir/seeds/$t"/* "$dir"/ 2> /dev/null || true
  local before
  before=$(find "$findings_dir/$t" -type f | wc -l)
  "$build/fuzz/$t" -max_total_time="$per_target" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$findings_dir/$t/" "$dir" > "$run_dir/$t.out" 2> "$run_dir/$t.log" || true
  local after
  after=$(find "$findings_dir/$t" -type f | wc -l)
  echo $((after - before)) > "$run_dir/$t.findings"
}

running=0
for t in "${targets[@]}"; do
  run_target "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n
    running=$((running - 1))
  fi
done
wait

stamp=$(date -u +%Y-%m-%dT%H:%M:%SZ)
status=0
printf '%-16s %8s %12s %9s %7s %8s %7s %8s\n' target seconds execs exec/s cov ft corpus findings
rows=()
for t in "${targets[@]}"; do
  l=$run_dir/$t.log
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$l" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$l" | tail -n 1)
  # The last status line (#N ... cov: X ft: Y corp: Z/...) holds the final coverage.
  last=$(grep -E '^#[0-9]+' "$l" | grep ' cov: ' | tail -n 1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<< "$last")
  found=$(cat "$run_dir/$t.findings")
  : "${execs:=0}" "${rate:=0}" "${cov:=?}" "${ft:=?}" "${corp:=?}"
  if [ "$found" != 0 ] || ! grep -q '^stat::number_of_executed_units' "$l"; then
    status=1
    [ "$found" != 0 ] || found="1 (no final stats)"
  fi
  printf '%-16s %8s %12s %9s %7s %8s %7s %8s\n' "$t" "$per_target" "$execs" "$rate" "$cov" "$ft" "$corp" "$found"
  echo "$stamp rev=$rev build=$preset target=$t seconds=$per_target execs=$execs exec_per_sec=$rate cov=$cov ft=$ft corpus=$corp findings=$found" >> "$log"
  rows+=("| \`$t\` | $per_target | $execs | $rate | $cov | $ft | $corp | $found |")
  if [ "$found" != 0 ]; then
    # The one-line description the target printed, and libFuzzer's summary, for the report.
    grep -E "^$t: |^SUMMARY: |^==[0-9]+==ERROR" "$l" | head -n 3 | sed "s/^/  $t: /" >&2 || true
  fi
done
if [ "$markdown" = 1 ]; then
  echo
  echo "| target | seconds | executions | exec/s | cov | ft | corpus | findings |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|"
  printf '%s\n' "${rows[@]}"
fi
echo "summary lines appended to $log; findings (if any) in $findings_dir/"
exit "$status"
