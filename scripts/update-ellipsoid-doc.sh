#!/usr/bin/env bash
# Regenerates the generated ellipsoid section of docs/quadric.md: the agreement campaign of
# ellipsoid.fast and ellipsoid.stable (exact reference, every ISA, Embree).
# usage: scripts/update-ellipsoid-doc.sh [--rays N] [--build-dir DIR]
#   --rays        cases per variant and distribution (default 100000)
#   --build-dir   a configured build directory (default: the release preset's build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
rays=100000
build=""
while [ $# -gt 0 ]; do
  case "$1" in
    --rays) rays=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    *) echo "update-ellipsoid-doc.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -z "$build" ]; then
  bash scripts/install-deps.sh
  cmake --preset release >/dev/null
  build=build/release
fi
cmake --build "$build" --target isect -j2
mkdir -p out
"$build/cli/isect" fuzz --kernel ellipsoid.fast,ellipsoid.stable --rays "$rays" \
  --json out/fuzz-ellipsoid.json >/dev/null || true
python3 scripts/render_tables.py --fuzz out/fuzz-ellipsoid.json --doc docs/quadric.md --section "ELLIPSOID ACCURACY" \
  --command "scripts/update-ellipsoid-doc.sh --rays $rays"
echo "docs/quadric.md updated"
