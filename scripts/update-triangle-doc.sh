#!/usr/bin/env bash
# Regenerates the accuracy and leak tables of docs/triangle.md from a fresh campaign.
# usage: scripts/update-triangle-doc.sh [--rays N] [--leak-rays N]
#   --rays       cases per variant and distribution (default 100000)
#   --leak-rays  rays per mesh for the leak table (default 30000); the CGAL demo meshes are
#                fetched first (scripts/fetch-meshes.sh) so the table covers real meshes too
set -euo pipefail
cd "$(dirname "$0")/.."
rays=100000
leak_rays=30000
while [ $# -gt 0 ]; do
  case "$1" in
    --rays) rays=$2; shift 2 ;;
    --leak-rays) leak_rays=$2; shift 2 ;;
    *) echo "update-triangle-doc.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
bash scripts/install-deps.sh
bash scripts/fetch-meshes.sh >/dev/null
cmake --preset release >/dev/null
cmake --build --preset release --target isect
mkdir -p out
bin=build/release/cli/isect
"$bin" fuzz --kernel triangle --rays "$rays" --json out/fuzz-triangle.json >/dev/null || true
"$bin" leaks --real --rays "$leak_rays" --json out/leaks-triangle.json >/dev/null
python3 scripts/render_tables.py --fuzz out/fuzz-triangle.json --leaks out/leaks-triangle.json --doc docs/triangle.md \
  --command "scripts/update-triangle-doc.sh --rays $rays --leak-rays $leak_rays"
echo "docs/triangle.md updated"
