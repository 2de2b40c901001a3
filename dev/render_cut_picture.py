"""The README's picture of Cut Curve into Mesh: a closed curve and an SVG star drawn on a torus,
each cut in as a V-shaped groove (panel lines), rendered with Workbench to docs/images/cut.png.
    python dev/render_cut_picture.py [out.png]   (with a bpy environment's python)"""

import math
import os
import sys

import sandbox  # noqa: F401  (before bpy)

import bpy  # noqa: E402
import numpy as np  # noqa: E402

STAR = ('<svg xmlns="http://www.w3.org/2000/svg"><path d="'
        + " ".join(f"{'M' if i == 0 else 'L'} {math.cos(math.pi / 2 + i * math.pi / 5) * (1.0 if i % 2 == 0 else 0.45):.4f}"
                   f" {-math.sin(math.pi / 2 + i * math.pi / 5) * (1.0 if i % 2 == 0 else 0.45):.4f}" for i in range(10))
        + ' Z"/></svg>')


def select_only(obj):
    for other in bpy.context.selected_objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def main(out):
    sandbox.enable()
    from bl_ext.user_default.manifold_bezier.figures import stage
    stage.fresh_scene()
    bpy.ops.mesh.primitive_torus_add(major_segments=96, minor_segments=32, major_radius=1.0, minor_radius=0.4)
    torus = bpy.context.active_object
    stage.paint(torus, (0.80, 0.62, 0.42), "Torus")
    angles = np.linspace(0, 2 * np.pi, 7)[:-1]
    for i, angle in enumerate(angles):                      # a wavy closed ring over the top
        empty = bpy.data.objects.new(f"Empty.{i:03d}", None)
        radius = 1.0 + 0.3 * math.cos(3 * angle)
        empty.location = (radius * math.cos(angle), radius * math.sin(angle), 0.4)
        bpy.context.collection.objects.link(empty)
    select_only(torus)
    for obj in bpy.data.objects:
        if obj.type == 'EMPTY':
            obj.select_set(True)
    bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', cyclic=True, samples=96, offset=0.0)
    curve = bpy.context.active_object
    for obj in [o for o in bpy.data.objects if o.type == 'EMPTY']:
        bpy.data.objects.remove(obj)
    select_only(curve)
    assert bpy.ops.mbezier.cut_curve_into_mesh('EXEC_DEFAULT', groove_width=0.03, groove_depth=0.015,
                                               select=False) == {'FINISHED'}
    svg = os.path.join(bpy.app.tempdir, "star.svg")
    with open(svg, "w", encoding="utf-8") as file:
        file.write(STAR)
    bpy.context.scene.cursor.location = (-1.0, -0.3, 0.5)
    select_only(torus)
    bpy.ops.mbezier.draw_svg_on_mesh('EXEC_DEFAULT', filepath=svg, size=0.45, samples=2)
    drawing = bpy.context.active_object
    assert bpy.ops.mbezier.cut_curve_into_mesh('EXEC_DEFAULT', groove_width=0.02, groove_depth=0.01,
                                               select=False) == {'FINISHED'}
    for obj in (curve, drawing, drawing.manifold_bezier_drawing_settings.anchor):
        obj.hide_render = True
    stage.camera((0.2, -3.6, 3.0), (0.0, 0.0, -0.1), lens=42.0)
    stage.configure((720, 480), 16, "workbench")
    bpy.context.scene.display.shading.cavity_type = 'BOTH'
    stage.render_and_save(out, os.path.join(bpy.app.tempdir, "cut.blend"))


if __name__ == "__main__":
    main(os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(sandbox.REPO, "docs", "images", "cut.png")))
