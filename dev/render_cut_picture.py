"""The README's picture of Cut Curve into Mesh: a closed live curve and an SVG star drawn on a
torus, each cut into the mesh and the region it bounds coloured (selected by the cut, given a
material), and an open curve over the front cut in with a round groove (its strip coloured),
rendered with Workbench to docs/images/cut.png (720 × 480).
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


def world_polyline(obj):
    bpy.context.view_layer.update()
    matrix = np.array(obj.matrix_world)
    points = np.array([p.co[:3] for p in obj.data.splines[0].points])
    return np.vstack([points, points[:1]]) @ matrix[:3, :3].T + matrix[:3, 3]


def colour_cut(mesh, index, along=None, within=0.0):
    """Material `index` on the faces whose centres are `within` of the polyline `along` (the
    groove; the torus's placement is the identity), or on the selected faces."""
    if along is None:
        chosen = np.zeros(len(mesh.polygons), dtype=bool)
        mesh.polygons.foreach_get("select", chosen)
    else:
        centres = np.zeros(3 * len(mesh.polygons))
        mesh.polygons.foreach_get("center", centres)
        centres = centres.reshape(-1, 1, 3)
        a, b = along[:-1][None], along[1:][None]
        t = np.clip(np.sum((centres - a) * (b - a), axis=2) / np.sum((b - a) ** 2, axis=2), 0.0, 1.0)
        distance = np.linalg.norm(centres - (a + t[..., None] * (b - a)), axis=2).min(axis=1)
        chosen = distance < within
    indices = np.zeros(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("material_index", indices)
    indices[chosen] = index
    mesh.polygons.foreach_set("material_index", indices)


def live_curve(torus, positions, **options):
    """A live curve on the torus through empties at `positions`, active."""
    empties = []
    for i, location in enumerate(positions):
        empty = bpy.data.objects.new(f"Control.{i:03d}", None)
        empty.location = tuple(location)
        bpy.context.collection.objects.link(empty)
        empties.append(empty)
    select_only(torus)
    for empty in empties:
        empty.select_set(True)
    bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', offset=0.0, **options)
    curve = bpy.context.active_object
    for empty in empties:
        bpy.data.objects.remove(empty)
    select_only(curve)
    return curve


def main(out):
    sandbox.enable()
    from bl_ext.user_default.manifold_bezier.figures import stage
    stage.fresh_scene()
    bpy.ops.mesh.primitive_torus_add(major_segments=128, minor_segments=48, major_radius=1.0, minor_radius=0.4)
    torus = bpy.context.active_object
    stage.paint(torus, (0.85, 0.80, 0.72), "Torus")
    torus.data.materials.append(stage.material("Groove", (0.10, 0.22, 0.45)))
    torus.data.materials.append(stage.material("Region", (0.85, 0.35, 0.15)))
    torus.data.materials.append(stage.material("Panel line", (0.18, 0.18, 0.20)))
    angles = np.linspace(0, 2 * np.pi, 6)[:-1]
    radii = 0.36 * (1.0 + 0.25 * np.cos(2 * angles))          # a closed loop on the right, over the top
    loop = np.stack([0.95 + radii * np.cos(angles), -0.45 + radii * np.sin(angles), np.full(5, 0.45)], axis=1)
    curve = live_curve(torus, loop, cyclic=True, samples=96)
    assert bpy.ops.mbezier.cut_curve_into_mesh('EXEC_DEFAULT', select=True) == {'FINISHED'}
    colour_cut(torus.data, 1)
    svg = os.path.join(bpy.app.tempdir, "star.svg")
    with open(svg, "w", encoding="utf-8") as file:
        file.write(STAR)
    bpy.context.scene.cursor.location = (-0.75, -0.75, 0.45)
    select_only(torus)
    bpy.ops.mbezier.draw_svg_on_mesh('EXEC_DEFAULT', filepath=svg, size=0.5, samples=2)
    drawing = bpy.context.active_object
    assert bpy.ops.mbezier.cut_curve_into_mesh('EXEC_DEFAULT', select=True) == {'FINISHED'}
    colour_cut(torus.data, 2)
    sweep = np.radians([-112.0, -92.0, -72.0, -52.0])           # an open curve over the front, grooved
    front = np.stack([1.05 * np.cos(sweep), 1.05 * np.sin(sweep), [0.30, 0.40, 0.36, 0.40]], axis=1)
    panel = live_curve(torus, front, samples=96)
    line = world_polyline(panel)[:-1]
    assert bpy.ops.mbezier.cut_curve_into_mesh('EXEC_DEFAULT', groove_width=0.07, groove_depth=0.025,
                                               groove_profile='ROUND', select=False) == {'FINISHED'}
    colour_cut(torus.data, 3, along=line, within=0.035)
    for obj in (curve, drawing, drawing.manifold_bezier_drawing_settings.anchor, panel):
        obj.hide_render = True
    stage.camera((0.3, -3.0, 2.6), (0.0, -0.1, -0.1), lens=42.0)
    stage.configure((720, 480), 16, "workbench")
    bpy.context.scene.display.shading.cavity_type = 'BOTH'
    stage.render_and_save(out, os.path.join(bpy.app.tempdir, "cut.blend"))


if __name__ == "__main__":
    main(os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(sandbox.REPO, "docs", "images", "cut.png")))
