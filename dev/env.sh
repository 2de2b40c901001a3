# Sourced by dev/test.sh and dev/figures.sh: makes a Python environment with one bpy release.
#   ensure_bpy_env VERSION   ->  prints the environment's python path
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENVS="${MANIFOLD_BEZIER_VENVS:-$REPO/.venvs}"

# The shared libraries the bpy wheel links (soname:debian-package).
BPY_SYSTEM_LIBS="libX11.so.6:libx11-6 libXrender.so.1:libxrender1 libXfixes.so.3:libxfixes3 \
libXi.so.6:libxi6 libxkbcommon.so.0:libxkbcommon0 libSM.so.6:libsm6 libGL.so.1:libgl1 \
libEGL.so.1:libegl1 libvulkan.so.1:libvulkan1"

ensure_system_libs() {
  local missing=() pair
  for pair in $BPY_SYSTEM_LIBS; do
    ldconfig -p | grep -q "${pair%%:*}" || missing+=("${pair##*:}")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
    echo "missing system libraries for bpy: ${missing[*]} (install them with your package manager)" >&2
    return 1
  fi
  echo "installing system libraries for bpy: ${missing[*]}" >&2
  apt-get update -qq >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >&2
}

# The Python minor version each bpy release is built for.
python_for_bpy() {
  case "$1" in
    4.*|5.0.*) echo 3.11 ;;
    *) echo 3.13 ;;
  esac
}

# A python of version $1 (3.11, 3.13): $PYTHON_<major><minor> if set, then pythonX.Y on the PATH,
# then pyenv's installs; says exactly what is missing otherwise.
find_python() {
  local want="$1" candidate override="PYTHON_${1/./}"
  local candidates=("${!override:-}" "python$want" "python3")
  local root="${PYENV_ROOT:-$HOME/.pyenv}"
  command -v pyenv >/dev/null && root="$(pyenv root)"
  candidates+=($(ls -d "$root"/versions/"$want".*/bin/python 2>/dev/null | sort -V -r))
  for candidate in "${candidates[@]}"; do
    [ -n "$candidate" ] && command -v "$candidate" >/dev/null || continue
    if "$candidate" -c "import sys; sys.exit(sys.version_info[:2] != tuple(map(int, '$want'.split('.'))))" 2>/dev/null; then
      command -v "$candidate"; return 0
    fi
  done
  echo "this bpy release needs Python $want; none found on the PATH or under pyenv" \
       "(install it, e.g. 'pyenv install $want', or set $override=/path/to/python$want)" >&2
  return 1
}

# One environment per bpy release and version of the test requirements (a checkout with other
# requirements gets its own, beside this one's).
ensure_bpy_env() {
  local version="$1" hash env stamp
  hash="$(sha1sum < "$REPO/dev/requirements-test.txt" | cut -c1-12)"
  env="$VENVS/bpy-$version-$hash"
  stamp="bpy==$version $hash"
  if [ ! -x "$env/bin/python" ] || [ "$(cat "$env/.stamp" 2>/dev/null)" != "$stamp" ]; then
    ensure_system_libs
    local python; python="$(find_python "$(python_for_bpy "$version")")"
    echo "setting up $env (bpy $version)" >&2
    rm -rf "$env"
    "$python" -m venv "$env"
    "$env/bin/python" -m pip install -q --disable-pip-version-check -r "$REPO/dev/requirements-test.txt" "bpy==$version" >&2
    echo "$stamp" > "$env/.stamp"
  fi
  echo "$env/bin/python"
}

# Node.js 18 or newer (its test runner runs the Flamenco job type's tests); prints its path.
ensure_node() {
  local node
  node="$(command -v node || true)"
  if [ -z "$node" ] || ! "$node" -e 'process.exit(parseInt(process.versions.node) < 18 ? 1 : 0)'; then
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
      echo "the Flamenco job type's tests need Node.js 18 or newer (install it with your package manager)" >&2
      return 1
    fi
    echo "installing Node.js for the Flamenco job type's tests" >&2
    apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq nodejs >&2
    node="$(command -v node)"
  fi
  echo "$node"
}

# The real meshes of dev/real_meshes.py, fetched once with `python` into $VENVS/meshes; prints that
# directory.
ensure_real_meshes() {
  "$1" "$REPO/dev/real_meshes.py" "$VENVS/meshes"
}
