#!/usr/bin/env bash
# Fetches the CGAL demo meshes (Debian package libcgal-demo: bunny00.off, armadillo.off,
# ChineseDragon-10kv.off, … in data/meshes) into a cache outside the source tree and prints the
# directory that holds the .off files.
#
#   scripts/fetch-meshes.sh            # → $HOME/.cache/isect/cgal/data/meshes
#   ISECT_MESH_CACHE=/tmp/m scripts/fetch-meshes.sh
#
# Cache: $ISECT_MESH_CACHE if set and not empty, else ${XDG_CACHE_HOME:-$HOME/.cache}/isect/cgal
# (isect::io::cgal_mesh_dir() looks in the same place). Needs apt-get (with package lists:
# `apt-get update`), dpkg-deb and tar; root is not needed. Once the meshes are there the script
# only prints the directory, without network or apt. The package version that was unpacked is
# written to CACHE/VERSION. Exit 1 with one line on stderr when something fails; no partial
# data/ is left behind then.
set -euo pipefail

die() {
  echo "fetch-meshes.sh: $*" >&2
  exit 1
}

if [[ -n "${ISECT_MESH_CACHE:-}" ]]; then
  cache=$ISECT_MESH_CACHE
elif [[ -n "${XDG_CACHE_HOME:-}" && "${XDG_CACHE_HOME}" == /* ]]; then
  cache=$XDG_CACHE_HOME/isect/cgal
elif [[ -n "${HOME:-}" ]]; then
  cache=$HOME/.cache/isect/cgal
else
  die "neither ISECT_MESH_CACHE nor HOME is set: no place for the cache"
fi
meshes=$cache/data/meshes

if [[ -d "$meshes" ]]; then
  echo "$meshes"
  exit 0
fi

for tool in apt-get dpkg-deb tar; do
  command -v "$tool" > /dev/null || die "$tool not found (this script needs a Debian-based system)"
done
mkdir -p "$cache" || die "cannot create the cache directory $cache"

# Everything happens in a scratch directory inside the cache; only a complete data/ is moved into
# place, so an interrupted run leaves nothing that looks like a cache.
work=$(mktemp -d "$cache/.fetch.XXXXXX") || die "cannot create a scratch directory in $cache"
trap 'rm -rf "$work"' EXIT

# apt-get download writes into the current directory; as root it warns that the _apt user cannot
# reach that directory, which does not matter here.
if ! (cd "$work" && apt-get download libcgal-demo) > "$work/apt.log" 2>&1; then
  why=$(grep -E '^E:' "$work/apt.log" | head -n 1 || true)
  [[ -n "$why" ]] || why=$(grep -E '^Err:' "$work/apt.log" | head -n 1 || true)
  [[ -n "$why" ]] || why=$(tail -n 1 "$work/apt.log")
  die "apt-get download libcgal-demo failed (offline, or no package lists: try 'apt-get update'): $why"
fi
deb=$(find "$work" -maxdepth 1 -name 'libcgal-demo_*.deb' | head -n 1)
[[ -n "$deb" ]] || die "apt-get download reported success but left no libcgal-demo_*.deb"
version=$(dpkg-deb -f "$deb" Version) || die "cannot read the version of $deb"

dpkg-deb -x "$deb" "$work/pkg" || die "dpkg-deb -x $deb failed"
# The meshes are in a tarball inside the package (usr/share/doc/libcgal-dev/data.tar.gz in 5.5.1).
data_tar=$(find "$work/pkg" -name data.tar.gz -print | head -n 1)
[[ -n "$data_tar" ]] || die "libcgal-demo $version has no data.tar.gz (its layout changed?)"
tar -xzf "$data_tar" -C "$work" data/meshes 2> "$work/tar.log" ||
  die "cannot unpack data/meshes from $data_tar: $(head -n 1 "$work/tar.log")"
compgen -G "$work/data/meshes/*.off" > /dev/null || die "libcgal-demo $version: data/meshes holds no .off file"

rm -rf "$cache/data"
mv "$work/data" "$cache/data" || die "cannot move the meshes into $cache"
echo "$version" > "$cache/VERSION"
echo "$meshes"
