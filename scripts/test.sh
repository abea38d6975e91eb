#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs what is missing, configures and builds
# the `ci` preset (optimized, assertions on) and runs every test through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --workflow --preset ci
