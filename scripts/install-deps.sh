#!/usr/bin/env bash
# Installs the Debian 12 packages isect needs. Idempotent; prints nothing when all is there.
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config g++ clang libclang-rt-14-dev
      libembree-dev libtbb-dev libglm-dev libgtest-dev libbenchmark-dev
      nlohmann-json3-dev libgmp-dev libmpfr-dev python3 python3-matplotlib valgrind)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
