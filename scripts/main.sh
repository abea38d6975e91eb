#!/usr/bin/env bash
# The main job: installs what is missing, builds Release, then runs the speed–accuracy report
# (`isect report`: every variant × ISA through the agreement campaign on every ray distribution
# against the exact reference and Embree, the watertightness campaign on closed meshes, self-hits
# after reintersection, the extremes sweeps and the throughput comparison against the plain
# compiler-vectorized loop and Embree), printing the recommendation and frontier tables. The
# report (Markdown, JSON, PNG/SVG plots) goes to out/report/. Exits 1 if any contract is broken.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# The CGAL demo meshes (Debian's libcgal-demo, cached outside the tree) for the real-mesh cases; without
# them (no apt package lists, no network) those cases are skipped, and the run says so.
bash scripts/fetch-meshes.sh > /dev/null || echo "real meshes not fetched (scripts/fetch-meshes.sh failed): real-mesh cases are skipped"
cmake --preset release >/dev/null
cmake --build --preset release --target isect
bin=build/release/cli/isect
out=out/report
# A finished earlier report's checkpoint would otherwise be refused (or, with --resume, reused).
rm -rf "$out"
mkdir -p out
echo "== speed-accuracy report (isect report --out $out) =="
status=0
"$bin" report --out "$out" || status=$?
echo
echo "Report: $out/report.md (JSON $out/report.json, plots $out/plots/)"
exit "$status"
