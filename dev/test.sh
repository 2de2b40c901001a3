#!/usr/bin/env bash
# All the tests (engine, Blender, install tiers) on each supported Blender release.
#   dev/test.sh [pytest arguments]     e.g. dev/test.sh -k sphere
# MANIFOLD_BEZIER_BPY_VERSIONS overrides the releases (default: 4.2 LTS, the newest 4.5 LTS and 5.2 LTS).
source "$(dirname "$0")/env.sh"

VERSIONS="${MANIFOLD_BEZIER_BPY_VERSIONS:-4.2.23 4.5.18 5.2.3}"
status=0
summary=()
for version in $VERSIONS; do
  python="$(ensure_bpy_env "$version")"
  export MANIFOLD_BEZIER_MESHES="${MANIFOLD_BEZIER_MESHES:-$(ensure_real_meshes "$python")}"
  echo "=== Blender $version ==="
  set +e
  (cd "$REPO" && MANIFOLD_BEZIER_REQUIRE_BPY=1 "$python" -m pytest -p no:cacheprovider "$@")
  code=$?
  set -e
  summary+=("Blender $version: pytest exit $code")
  [ $code -eq 0 ] || status=1
done
# The Flamenco job type (JavaScript) once, with Node's test runner.
if [ $# -eq 0 ]; then
  echo "=== Flamenco job type ==="
  set +e
  node="$(ensure_node)" && (cd "$REPO" && "$node" --test tests/flamenco/)
  code=$?
  set -e
  summary+=("Flamenco job type: node --test exit $code")
  [ $code -eq 0 ] || status=1
fi
printf '%s\n' "${summary[@]}"
exit $status
