#!/usr/bin/env bash
# Regenerates the accuracy and leak tables of docs/triangle.md from a fresh campaign.
# usage: scripts/update-triangle-doc.sh [--rays N] [--leak-rays N] [--real-rays N]
#   --rays       cases per variant and distribution (default 100000)
#   --leak-rays  rays per generated mesh for the leak table, every ISA (default 30000)
#   --real-rays  rays per real mesh, best ISA only (brute force over up to ~90k triangles; default
#                2000); the CGAL demo meshes are fetched first (scripts/fetch-meshes.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
rays=100000
leak_rays=30000
real_rays=2000
while [ $# -gt 0 ]; do
  case "$1" in
    --rays) rays=$2; shift 2 ;;
    --leak-rays) leak_rays=$2; shift 2 ;;
    --real-rays) real_rays=$2; shift 2 ;;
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
"$bin" leaks --rays "$leak_rays" --json out/leaks-generated.json >/dev/null
"$bin" leaks --real --isa auto --rays "$real_rays" --json out/leaks-real.json >/dev/null
# One table: the generated meshes at every ISA, then the real ones (their generated rows dropped).
python3 - "$leak_rays" "$real_rays" <<'PY'
import json, sys
gen = json.load(open("out/leaks-generated.json"))
real = json.load(open("out/leaks-real.json"))
names = {c["mesh"] for c in gen["cells"]}
gen["cells"] += [c for c in real["cells"] if c["mesh"] not in names]
gen["rays_per_mesh"] = f"{sys.argv[1]} (generated meshes, every ISA) or {sys.argv[2]} (CGAL meshes, best ISA)"
json.dump(gen, open("out/leaks-triangle.json", "w"), indent=1)
PY
python3 scripts/render_tables.py --fuzz out/fuzz-triangle.json --leaks out/leaks-triangle.json --doc docs/triangle.md \
  --command "scripts/update-triangle-doc.sh --rays $rays --leak-rays $leak_rays --real-rays $real_rays"
echo "docs/triangle.md updated"
