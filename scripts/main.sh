#!/usr/bin/env bash
# The main job: installs what is missing, builds Release, then runs the default agreement campaign
# (every box-, triangle- and quadric-family variant × every ISA × every ray distribution, against the exact
# reference and Embree), the watertightness campaign on closed meshes, and the throughput comparison
# (kernels vs a plain compiler-vectorized loop vs Embree), printing the summary tables. Results
# (JSON) go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target isect
mkdir -p out
bin=build/release/cli/isect
echo "== agreement campaign (isect fuzz --kernel box,triangle,quadric) =="
status=0
"$bin" fuzz --kernel box,triangle,quadric --json out/fuzz.json || status=$?
echo
echo "== watertightness (isect leaks) =="
"$bin" leaks --json out/leaks.json || status=$?
echo
echo "== throughput (isect bench --kernel all) =="
"$bin" bench --json out/bench-box.json
echo
echo "JSON written to out/fuzz.json, out/leaks.json and out/bench-box.json"
exit "$status"
