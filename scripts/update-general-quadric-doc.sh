#!/usr/bin/env bash
# Regenerates the generated general-quadric accuracy section of docs/quadric.md (scripts/update-shape-doc.sh).
# usage: scripts/update-general-quadric-doc.sh [--rays N] [--build-dir DIR]
exec bash "$(dirname "$0")/update-shape-doc.sh" quadric "$@"
