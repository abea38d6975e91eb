#!/usr/bin/env bash
# Regenerates one generated accuracy section of docs/quadric.md: the agreement campaign (exact
# reference, every ISA, Embree) of a quadric shape's variants. scripts/update-planar-doc.sh,
# update-cylinder-doc.sh, update-ellipsoid-doc.sh, update-cone-doc.sh and update-general-quadric-doc.sh
# call it with their shape.
# usage: scripts/update-shape-doc.sh planar|cylinder|ellipsoid|cone|quadric [--rays N] [--build-dir DIR]
#   --rays        cases per variant and distribution (default 100000)
#   --build-dir   a configured build directory (default: the release preset's build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
shape=${1:-}
case "$shape" in
  planar) kernels=disk.fast,disk.stable,plane.fast,plane.stable; section="PLANAR ACCURACY" ;;
  cylinder) kernels=cylinder.fast,cylinder.stable; section="CYLINDER ACCURACY" ;;
  ellipsoid) kernels=ellipsoid.fast,ellipsoid.stable; section="ELLIPSOID ACCURACY" ;;
  cone) kernels=cone.fast,cone.stable; section="CONE ACCURACY" ;;
  quadric) kernels=quadric.fast,quadric.stable; section="GENERAL QUADRIC ACCURACY"; script=general-quadric ;;
  *) echo "update-shape-doc.sh: unknown shape '$shape' (planar, cylinder, ellipsoid, cone, quadric)" >&2; exit 2 ;;
esac
script=${script:-$shape}
shift
rays=100000
build=""
while [ $# -gt 0 ]; do
  case "$1" in
    --rays) rays=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    *) echo "update-$script-doc.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -z "$build" ]; then
  bash scripts/install-deps.sh
  cmake --preset release >/dev/null
  build=build/release
fi
cmake --build "$build" --target isect -j2
mkdir -p out
"$build/cli/isect" fuzz --kernel "$kernels" --rays "$rays" --json "out/fuzz-$shape.json" >/dev/null || true
python3 scripts/render_tables.py --fuzz "out/fuzz-$shape.json" --doc docs/quadric.md --section "$section" \
  --command "scripts/update-$script-doc.sh --rays $rays"
echo "docs/quadric.md updated"
