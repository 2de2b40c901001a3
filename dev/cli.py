"""The extension's command line, `blender -c manifold_bezier ...`, on the bpy module instead of a
Blender binary, with this source tree as the enabled extension (in a throwaway user directory).

    python dev/cli.py figures --out out --only 1,3
"""

import importlib
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sandbox  # noqa: E402  (before bpy)

if __name__ == "__main__":
    sandbox.enable()
    sys.exit(importlib.import_module(sandbox.MODULE + ".cli").main(sys.argv[1:]))
