#!/usr/bin/env bash
# Regenerates the "price of the contract" tables (isect bench --obligations): box.slab's in
# docs/box.md, triangle.moller's and triangle.moller_double's in docs/performance.md, sphere.naive's
# (with sphere.stable) in docs/quadric.md.
# usage: scripts/update-obligations-doc.sh [--build DIR] [--batch LIST] [--reps R] [--min-time S]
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
    *) echo "update-obligations-doc.sh: unknown option $1" >&2; exit 2 ;;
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
command="scripts/update-obligations-doc.sh --batch $batch --reps $reps --min-time $min_time"
for pair in box.slab:docs/box.md triangle.moller:docs/performance.md triangle.moller_double:docs/performance.md \
  sphere.naive:docs/quadric.md; do
  kernel=${pair%%:*}
  doc=${pair#*:}
  "$bin" bench --obligations --kernel "$kernel" --batch "$batch" --reps "$reps" --min-time "$min_time" \
    --json "out/obligations-$kernel.json" >/dev/null
  python3 scripts/render_tables.py --obligations "out/obligations-$kernel.json" --doc "$doc" \
    --section "OBLIGATIONS $kernel" --command "$command"
  echo "$doc ($kernel obligations) updated"
done
