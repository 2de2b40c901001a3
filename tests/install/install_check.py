"""Install the built zip into a throwaway Blender user directory, enable it, run the operator,
disable it; prints one JSON line of what it saw. Run as: python install_check.py ZIP USER_DIR"""

import json
import os
import sys

zip_path, user_dir = sys.argv[1], sys.argv[2]
os.environ["BLENDER_USER_RESOURCES"] = user_dir
os.environ["HOME"] = user_dir

import bpy  # noqa: E402

MODULE = "bl_ext.user_default.manifold_bezier"
seen = {"version": bpy.app.version_string}
bpy.ops.wm.read_homefile(use_factory_startup=True)
bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
seen["enabled"] = MODULE in bpy.context.preferences.addons
seen["installed_at"] = os.path.realpath(os.path.dirname(sys.modules[MODULE].__file__))
seen["operator"] = sorted(bpy.ops.mbezier.add_sphere_curve(samples=20))
curve = bpy.context.active_object
seen["points"] = len(curve.data.splines[0].points)
seen["norms"] = [round(p.co.xyz.length, 5) for p in curve.data.splines[0].points][:3]
bpy.ops.preferences.addon_disable(module=MODULE)
seen["disabled"] = MODULE not in bpy.context.preferences.addons
seen["operator_gone"] = not hasattr(bpy.types, "MBEZIER_OT_add_sphere_curve")
seen["property_gone"] = not hasattr(bpy.types.Object, "manifold_bezier")
print("RESULT " + json.dumps(seen))
