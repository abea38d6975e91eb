#!/usr/bin/env bash
# Regenerates the triangle-family speed section of docs/performance.md (targets summary, throughput
# per variant, ISA, batch and query, and the brute-force / BVH crossover) from fresh runs of
# `isect bench` and `isect bench --crossover`.
# usage: scripts/update-triangle-speed.sh [--build DIR] [--batch LIST] [--reps R] [--min-time S] [--sizes LIST]
#   --build     an existing Release build directory to use (default: configure and build build/release)
#   --batch     rays per batch for the throughput table (default 2048,16777216)
#   --reps      repetitions per measurement (default 7)
#   --min-time  seconds per repetition (default 0.1)
#   --sizes     triangles per scene for the crossover (default 1,16,256,4096)
set -euo pipefail
cd "$(dirname "$0")/.."
batch=2048,16777216
reps=7
min_time=0.1
sizes=1,16,256,4096
build=
while [ $# -gt 0 ]; do
  case "$1" in
    --batch) batch=$2; shift 2 ;;
    --reps) reps=$2; shift 2 ;;
    --min-time) min_time=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    *) echo "update-triangle-speed.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
bash scripts/install-deps.sh
if [ -z "$build" ]; then
  cmake --preset release >/dev/null
  build=build/release
fi
cmake --build "$build" --target isect -j2
mkdir -p out
bin=$build/cli/isect
common=(--reps "$reps" --min-time "$min_time")
"$bin" bench --kernel triangle --query closest,closest-all,any --fields t,id --batch "$batch" "${common[@]}" \
  --json out/bench-triangle.json >/dev/null
"$bin" bench --crossover --kernel triangle --sizes "$sizes" "${common[@]}" --json out/crossover-triangle.json >/dev/null
python3 scripts/render_tables.py --bench out/bench-triangle.json --crossover out/crossover-triangle.json \
  --doc docs/performance.md --section triangle-speed \
  --command "scripts/update-triangle-speed.sh --batch $batch --reps $reps --min-time $min_time --sizes $sizes"
echo "docs/performance.md (triangle speed) updated"
