#!/usr/bin/env bash
# Regenerates the generated cylinder accuracy section of docs/quadric.md (scripts/update-shape-doc.sh).
# usage: scripts/update-cylinder-doc.sh [--rays N] [--build-dir DIR]
exec bash "$(dirname "$0")/update-shape-doc.sh" cylinder "$@"
