#!/usr/bin/env bash
# The main job on its built-in default: renders the paper's figures headlessly into out/figures
# (a PNG and a .blend each), on the newest supported Blender release.
#   dev/figures.sh [figures options, e.g. --only 1,3 --resolution 1920 1280 --engine cycles]
source "$(dirname "$0")/env.sh"

python="$(ensure_bpy_env "${MANIFOLD_BEZIER_DEMO_BPY:-5.2.3}")"
cd "$REPO"
exec "$python" dev/cli.py figures --out "$REPO/out/figures" "$@"
