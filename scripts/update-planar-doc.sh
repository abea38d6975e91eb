#!/usr/bin/env bash
# Regenerates the generated disk and plane section of docs/quadric.md: the agreement campaign of
# disk.fast, disk.stable, plane.fast and plane.stable (exact reference, every ISA, Embree).
# usage: scripts/update-planar-doc.sh [--rays N] [--build-dir DIR]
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
    *) echo "update-planar-doc.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -z "$build" ]; then
  bash scripts/install-deps.sh
  cmake --preset release >/dev/null
  build=build/release
fi
cmake --build "$build" --target isect -j2
mkdir -p out
"$build/cli/isect" fuzz --kernel disk.fast,disk.stable,plane.fast,plane.stable --rays "$rays" \
  --json out/fuzz-planar.json >/dev/null || true
python3 scripts/render_tables.py --fuzz out/fuzz-planar.json --doc docs/quadric.md --section "PLANAR ACCURACY" \
  --command "scripts/update-planar-doc.sh --rays $rays"
echo "docs/quadric.md updated"
