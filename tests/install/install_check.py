"""Install the built zip into a throwaway Blender user directory, enable it, run the operator and
the command line, disable it; prints one JSON line of what it saw. Run as: python install_check.py ZIP USER_DIR"""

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
# the command line, from the installed module (what `blender -c manifold_bezier` calls)
cli = sys.modules[MODULE + ".cli"]
seen["cli_registered"] = cli._handle is not None
out_dir = os.path.join(user_dir, "figures")
seen["cli_status"] = cli.main(["figures", "--only", "7", "--out", out_dir, "--resolution", "40", "30",
                               "--samples", "1"])
png = os.path.join(out_dir, "figure_7.png")
seen["cli_png_bytes"] = os.path.getsize(png) if os.path.exists(png) else 0
bpy.ops.preferences.addon_disable(module=MODULE)
seen["cli_unregistered"] = cli._handle is None
seen["disabled"] = MODULE not in bpy.context.preferences.addons
seen["operator_gone"] = not hasattr(bpy.types, "MBEZIER_OT_add_sphere_curve")
seen["property_gone"] = not hasattr(bpy.types.Object, "manifold_bezier")
print("RESULT " + json.dumps(seen))
