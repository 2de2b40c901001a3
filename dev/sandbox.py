"""Run Blender (the bpy module) with this source tree as an enabled extension, in a throwaway
user directory that is never a real user's configuration.

Import this module *before* bpy: Blender reads BLENDER_USER_RESOURCES when bpy is first imported.
"""

import atexit
import os
import shutil
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXTENSION_ID = "manifold_bezier"
MODULE = f"bl_ext.user_default.{EXTENSION_ID}"

if "bpy" in sys.modules:
    raise RuntimeError("dev/sandbox.py must be imported before bpy")

USER_DIR = tempfile.mkdtemp(prefix="manifold-bezier-user-")
atexit.register(shutil.rmtree, USER_DIR, ignore_errors=True)
os.environ["BLENDER_USER_RESOURCES"] = USER_DIR
_repo_dir = os.path.join(USER_DIR, "extensions", "user_default")
os.makedirs(_repo_dir)
os.symlink(REPO, os.path.join(_repo_dir, EXTENSION_ID))

import bpy  # noqa: E402  (after BLENDER_USER_RESOURCES is set)
import addon_utils  # noqa: E402  (Blender's own module, on the path once bpy is imported)


def enable():
    """Enable the extension from the source tree; returns its module."""
    module = addon_utils.enable(MODULE, default_set=True, handle_error=_raise)
    if module is None:
        raise RuntimeError(f"could not enable {MODULE}")
    return module


def disable():
    addon_utils.disable(MODULE, default_set=True, handle_error=_raise)


def _raise(error):
    raise error


def fresh_scene():
    """Factory startup file, emptied of objects: a known state that keeps a window for undo, with
    the undo system started (background mode leaves it off until the first push)."""
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for collection in (bpy.data.meshes, bpy.data.curves, bpy.data.cameras, bpy.data.lights):
        for block in list(collection):
            collection.remove(block)
    bpy.ops.ed.undo_push(message="fresh scene")


def undo_context():
    """A context override under which ed.undo / ed.redo pass their poll in background mode."""
    window = bpy.context.window_manager.windows[0]
    return bpy.context.temp_override(window=window, screen=window.screen)
