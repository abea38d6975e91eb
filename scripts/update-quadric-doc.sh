#!/usr/bin/env bash
# Regenerates the generated sphere sections of docs/quadric.md: the agreement campaign of the sphere
# variants (exact reference, every ISA, Embree; disks and planes: update-planar-doc.sh) and the error sweeps against origin distance, sphere
# size and centre offset (isect-sphere-sweep).
# usage: scripts/update-quadric-doc.sh [--rays N] [--sweep-rays N] [--build-dir DIR]
#   --rays        cases per variant and distribution in the campaign (default 100000)
#   --sweep-rays  cases per sweep row (default 16384)
#   --build-dir   a configured Release build directory (default: the release preset's build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
rays=100000
sweep_rays=16384
build=""
while [ $# -gt 0 ]; do
  case "$1" in
    --rays) rays=$2; shift 2 ;;
    --sweep-rays) sweep_rays=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    *) echo "update-quadric-doc.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -z "$build" ]; then
  bash scripts/install-deps.sh
  cmake --preset release >/dev/null
  build=build/release
fi
cmake --build "$build" --target isect isect-sphere-sweep -j2
mkdir -p out
"$build/cli/isect" fuzz --kernel sphere.naive,sphere.stable,sphere.double --rays "$rays" --json out/fuzz-quadric.json >/dev/null || true
"$build/campaign/isect-sphere-sweep" --rays "$sweep_rays" --json out/sphere-sweep.json >/dev/null
command="scripts/update-quadric-doc.sh --rays $rays --sweep-rays $sweep_rays"
python3 scripts/render_tables.py --fuzz out/fuzz-quadric.json --doc docs/quadric.md --section "SPHERE ACCURACY" \
  --command "$command"
python3 scripts/render_sphere_sweep.py --sweep out/sphere-sweep.json --doc docs/quadric.md --section "SPHERE SWEEP" \
  --command "$command"
echo "docs/quadric.md updated"
