#!/usr/bin/env bash
# Regenerates the sphere speed section of docs/quadric.md (targets summary, throughput per variant,
# ISA, batch and query against the plain naive loop and Embree's native spheres) from a fresh run of
# `isect bench` on the three sphere variants.
# usage: scripts/update-sphere-speed.sh [--build DIR] [--batch LIST] [--reps R] [--min-time S]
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
    *) echo "update-sphere-speed.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
bash scripts/install-deps.sh
if [ -z "$build" ]; then
  cmake --preset release >/dev/null
  build=build/release
fi
cmake --build "$build" --target isect -j2
mkdir -p out
"$build"/cli/isect bench --kernel sphere.naive,sphere.stable,sphere.double --query closest,closest-all,any --fields t,id --batch "$batch" \
  --reps "$reps" --min-time "$min_time" --json out/bench-sphere.json >/dev/null
python3 scripts/render_tables.py --bench out/bench-sphere.json --doc docs/quadric.md --section "SPHERE SPEED" \
  --command "scripts/update-sphere-speed.sh --batch $batch --reps $reps --min-time $min_time"
echo "docs/quadric.md (sphere speed) updated"
