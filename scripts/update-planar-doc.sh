#!/usr/bin/env bash
# Regenerates the generated planar accuracy section of docs/quadric.md (scripts/update-shape-doc.sh).
# usage: scripts/update-planar-doc.sh [--rays N] [--build-dir DIR]
exec bash "$(dirname "$0")/update-shape-doc.sh" planar "$@"
