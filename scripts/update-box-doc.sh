#!/usr/bin/env bash
# Regenerates the accuracy and speed tables of docs/box.md from a fresh campaign and benchmark run.
# usage: scripts/update-box-doc.sh [--rays N]   (default 100000 cases per variant and distribution)
set -euo pipefail
cd "$(dirname "$0")/.."
rays=100000
if [ "${1:-}" = "--rays" ]; then rays=$2; fi
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target isect
mkdir -p out
bin=build/release/cli/isect
"$bin" fuzz --kernel box --rays "$rays" --json out/fuzz-box.json >/dev/null || true
"$bin" bench --kernel box --fields t --json out/bench-box.json >/dev/null
python3 scripts/render_tables.py --fuzz out/fuzz-box.json --bench out/bench-box.json --doc docs/box.md \
  --command "scripts/update-box-doc.sh --rays $rays"
echo "docs/box.md updated"
