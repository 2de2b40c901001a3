#!/usr/bin/env bash
# The main job on its built-in default: renders the demo figures headlessly into out/.
#   dev/demo.sh [--output DIR] [--resolution W H]
source "$(dirname "$0")/env.sh"

python="$(ensure_bpy_env "${MANIFOLD_BEZIER_DEMO_BPY:-5.2.3}")"
cd "$REPO"
exec "$python" dev/render_demo.py "$@"
