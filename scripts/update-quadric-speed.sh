#!/usr/bin/env bash
# Regenerates the quadric speed section of docs/quadric.md from fresh runs: `isect bench` on every
# quadric variant (targets summary, stable-versus-fast cost per shape, throughput per variant, ISA,
# batch and query against the shape's plain loop and Embree), and the one-ray × M-spheres block
# kernels of isect_benchmarks (BM_SphereBlock / BM_PlainSphereBlock, BM_ShapeBlock for the other shapes).
# usage: scripts/update-quadric-speed.sh [--build DIR] [--batch LIST] [--reps R] [--min-time S]
#   --build     an existing Release build directory to use (default: configure and build build/release)
#   --batch     rays per batch (default 2048,16777216)
#   --reps      repetitions per measurement (default 7)
#   --min-time  seconds per repetition (default 0.1)
set -euo pipefail
cd "$(dirname "$0")/.."
batch=2048,16777216
reps=7
min_time=0.1
build=
while [ $# -gt 0 ]; do
  case "$1" in
    --batch) batch=$2; shift 2 ;;
    --reps) reps=$2; shift 2 ;;
    --min-time) min_time=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    *) echo "update-quadric-speed.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
bash scripts/install-deps.sh
if [ -z "$build" ]; then
  cmake --preset release >/dev/null
  build=build/release
fi
cmake --build "$build" --target isect isect_benchmarks -j2
mkdir -p out
kernels=$("$build"/cli/isect list --json | python3 -c '
import json, sys
print(",".join(v["name"] for v in json.load(sys.stdin)["variants"] if v["family"] == "quadric"))')
"$build"/cli/isect bench --kernel "$kernels" --query closest,closest-all,any --fields t,id --batch "$batch" \
  --reps "$reps" --min-time "$min_time" --json out/bench-quadric.json >/dev/null
"$build"/benchmarks/isect_benchmarks --benchmark_filter='SphereBlock|ShapeBlock' --benchmark_repetitions="$reps" \
  --benchmark_min_time="$min_time" --benchmark_report_aggregates_only=true --benchmark_format=json \
  --benchmark_out=out/bench-sphere-block.json --benchmark_out_format=json >/dev/null
python3 scripts/render_tables.py --bench out/bench-quadric.json --gbench out/bench-sphere-block.json \
  --doc docs/quadric.md --section "QUADRIC SPEED" \
  --command "scripts/update-quadric-speed.sh --batch $batch --reps $reps --min-time $min_time"
echo "docs/quadric.md (quadric speed) updated"
