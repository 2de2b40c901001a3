"""Live drawings on meshes (operators/drawings.py): a drawing keeps its strokes and placement on
its Curve object, and moving its anchor, changing its settings or editing the mesh maps it again,
still on the surface; undo and save/reload keep it live."""

import bpy
import numpy as np
import pytest
from mathutils.bvhtree import BVHTree

from test_live_updates import in_worker  # noqa: F401  (the fixture)
from test_mesh_curve_ops import extension

SQUARE = ('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 H 1 V 1 H 0 Z"/>'
          '<path d="M 0 0 C 0.3 1 0.7 1 1 0"/></svg>')


def world_points(obj):
    bpy.context.view_layer.update()
    matrix = np.array(obj.matrix_world)
    points = np.concatenate([np.array([p.co[:3] for p in spline.points]) for spline in obj.data.splines])
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def distance_to(mesh_obj, points):
    """The largest distance of world points (k, 3) from the mesh's evaluated surface."""
    bpy.context.view_layer.update()
    tree = BVHTree.FromObject(mesh_obj, bpy.context.evaluated_depsgraph_get())
    inverse = np.linalg.inv(np.array(mesh_obj.matrix_world))
    local = points @ inverse[:3, :3].T + inverse[:3, 3]
    scale = np.abs(np.array(mesh_obj.matrix_world)[:3, :3]).max()
    return max(tree.find_nearest(tuple(p))[3] for p in local) * scale


@pytest.fixture
def sphere(scene):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=1.0)
    return bpy.context.active_object


def draw(tmp_path, text=SQUARE, **options):
    svg = tmp_path / "drawing.svg"
    svg.write_text(text)
    assert bpy.ops.mbezier.draw_svg_on_mesh('EXEC_DEFAULT', filepath=str(svg), **options) == {'FINISHED'}
    return bpy.context.active_object


def test_a_drawing_keeps_its_settings_and_an_anchor(sphere, tmp_path):
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.2)
    drawing = draw(tmp_path, size=0.6, samples=6)
    settings = drawing.manifold_bezier_drawing_settings
    assert settings.kind == 'SVG' and settings.mesh == sphere and settings.source.endswith("drawing.svg")
    anchor = settings.anchor
    assert anchor.type == 'EMPTY' and anchor.parent == sphere
    assert np.allclose(anchor.matrix_world.translation, (0.0, 0.0, 1.2), atol=1e-6)
    assert settings.size == pytest.approx(0.6) and settings.samples == 6
    assert len(drawing.data.splines) == 2 and distance_to(sphere, world_points(drawing)) < 1e-6


def test_moving_the_anchor_maps_the_drawing_again(sphere, tmp_path):
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.0)
    drawing = draw(tmp_path, size=0.6, samples=6)
    anchor = drawing.manifold_bezier_drawing_settings.anchor
    before = world_points(drawing)
    anchor.location = (1.0, 0.0, 0.0)
    after = world_points(drawing)
    assert after.shape == before.shape and np.abs(after - before).max() > 0.5
    assert distance_to(sphere, after) < 1e-6
    assert np.abs(after.mean(axis=0)[0]) > 0.8                     # round (1, 0, 0) now
    anchor.rotation_euler = (0.0, 0.0, 0.5)                         # turning it turns the drawing
    turned = world_points(drawing)
    assert np.abs(turned - after).max() > 0.05 and distance_to(sphere, turned) < 1e-6
    extent = np.ptp(turned, axis=0).max()
    anchor.scale = (0.5, 0.5, 0.5)                                  # scaling it scales the drawing
    smaller = world_points(drawing)
    assert np.ptp(smaller, axis=0).max() == pytest.approx(extent / 2, rel=0.1)
    assert distance_to(sphere, smaller) < 1e-6


def test_settings_and_mesh_edits_map_it_again(sphere, tmp_path):
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.0)
    drawing = draw(tmp_path, size=0.6, samples=6)
    settings = drawing.manifold_bezier_drawing_settings
    before = world_points(drawing)
    settings.size = 0.3
    assert np.ptp(world_points(drawing), axis=0).max() == pytest.approx(np.ptp(before, axis=0).max() / 2, rel=0.1)
    settings.samples = 9
    assert len(drawing.data.splines[1].points) == 9
    mesh = sphere.data                                               # the sphere grows to radius 1.5
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    mesh.vertices.foreach_set("co", 1.5 * co)
    mesh.update()
    grown = world_points(drawing)
    assert np.linalg.norm(grown, axis=1).min() > 1.4 and distance_to(sphere, grown) < 1e-6
    sphere.scale = (1.0, 1.0, 2.0)                                   # stretched: on the ellipsoid
    stretched = world_points(drawing)
    assert distance_to(sphere, stretched) < 1e-6
    assert settings.status == ""


def test_a_drawing_maps_again_in_the_worker_locally_shortest_first(sphere, tmp_path, in_worker, monkeypatch):
    """Outside background mode a drawing maps again in the worker thread, as a curve updates: the
    viewport keeps the old drawing until the main thread keeps the result; a Shortest drawing
    comes first from Locally Shortest paths, then exactly, as mapping it at once does."""
    sphere.modifiers.new("Displace", 'DISPLACE').strength = 0.1              # not a sphere: paths differ
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.0)
    drawing = draw(tmp_path, size=0.8, samples=6)
    before = world_points(drawing)
    drawing.manifold_bezier_drawing_settings.anchor.location = (0.3, 0.0, 1.0)
    bpy.context.view_layer.update()                                          # the handler submits it
    assert in_worker.WORKER.wait(120)
    assert np.array_equal(world_points(drawing), before)                     # not kept yet
    results = in_worker.WORKER.finished()
    assert [type(r).__name__ for _, r in results] == ["Early", "tuple"]
    early, final = results
    monkeypatch.setattr(in_worker.WORKER, "finished", lambda: [early])
    in_worker.apply_finished()
    fast = world_points(drawing)
    assert np.abs(fast - before).max() > 0.1 and distance_to(sphere, fast) < 1e-5
    monkeypatch.setattr(in_worker.WORKER, "finished", lambda: [final])
    in_worker.apply_finished()
    exact = world_points(drawing)
    monkeypatch.undo()
    assert extension("operators.drawings").remap(drawing) == ""                # mapped at once, the same
    assert np.abs(world_points(drawing) - exact).max() < 1e-6 and np.abs(exact - fast).max() > 0


def test_a_lost_anchor_says_so_and_keeps_the_drawing(sphere, tmp_path):
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.0)
    drawing = draw(tmp_path, size=0.6, samples=4)
    settings = drawing.manifold_bezier_drawing_settings
    before = world_points(drawing)
    bpy.data.objects.remove(settings.anchor)
    settings.size = 0.4
    assert "anchor is gone" in settings.status
    assert np.array_equal(world_points(drawing), before)
    settings.anchor = sphere                                         # any object will do
    assert settings.status == "" and distance_to(sphere, world_points(drawing)) < 1e-6


def test_undo_and_save_reload_keep_it_live(sphere, tmp_path, undo):
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.0)
    bpy.ops.ed.undo_push(message="sphere")
    drawing = draw(tmp_path, size=0.6, samples=6)
    name = drawing.name
    bpy.ops.ed.undo_push(message="drawn")
    drawn = world_points(drawing)
    anchor = drawing.manifold_bezier_drawing_settings.anchor
    anchor.location = (0.0, 1.0, 0.0)
    bpy.context.view_layer.update()
    bpy.ops.ed.undo_push(message="moved")
    with undo():
        bpy.ops.ed.undo()
    drawing = bpy.data.objects[name]
    assert np.allclose(world_points(drawing), drawn, atol=1e-6)       # back where it was
    anchor = drawing.manifold_bezier_drawing_settings.anchor
    anchor.location = (0.0, -1.0, 0.0)                               # and still live
    moved = world_points(drawing)
    assert moved[:, 1].mean() < -0.8 and distance_to(sphere, moved) < 1e-6
    path = str(tmp_path / "drawing.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    drawing = bpy.data.objects[name]
    settings = drawing.manifold_bezier_drawing_settings
    assert settings.kind == 'SVG' and settings.strokes
    settings.anchor.location = (-1.0, 0.0, 0.0)                      # live after reload
    reloaded = world_points(drawing)
    assert reloaded[:, 0].mean() < -0.8 and distance_to(bpy.data.objects[settings.mesh.name], reloaded) < 1e-6


def pencil_object(strokes, name="Pencil"):
    """A Grease Pencil object (legacy on 4.2, the new type on 4.3 and later, bpy.data.grease_pencils
    again from 5.0) with one layer and frame holding the strokes [(points (k, 3) in its own space,
    cyclic)]."""
    data = getattr(bpy.data, "grease_pencils_v3", bpy.data.grease_pencils).new(name)
    layer = data.layers.new("Lines")
    frame = layer.frames.new(bpy.context.scene.frame_current)
    for points, cyclic in strokes:
        if hasattr(frame, "drawing"):
            frame.drawing.add_strokes([len(points)])
            stroke = frame.drawing.strokes[-1]
            stroke.cyclic = cyclic
            for point, position in zip(stroke.points, points):
                point.position = position
        else:
            stroke = frame.strokes.new()
            stroke.points.add(len(points))
            stroke.points.foreach_set("co", np.asarray(points, dtype=np.float64).ravel())
            stroke.use_cyclic = cyclic
    obj = bpy.data.objects.new(name, data)
    bpy.context.collection.objects.link(obj)
    return obj


def grid(scene):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=4.0)
    return bpy.context.active_object


def test_a_grease_pencil_square_drawn_on_a_plane_is_the_square(scene):
    plane = grid(scene)
    square = [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)]               # drawn in the front (X-Z) plane
    pencil = pencil_object([(square, True), ([(0, 0, 0), (1, 0, 1)], False)])
    pencil.select_set(True)
    bpy.context.view_layer.objects.active = plane
    bpy.context.scene.cursor.location = (0.3, 0.2, 0.0)
    assert bpy.ops.mbezier.draw_grease_pencil_on_mesh('EXEC_DEFAULT', size=1.0) == {'FINISHED'}
    drawing = bpy.context.active_object
    settings = drawing.manifold_bezier_drawing_settings
    assert settings.kind == 'GPENCIL' and settings.source == pencil.name
    assert [len(s.points) for s in drawing.data.splines] == [4, 2]
    assert [s.use_cyclic_u for s in drawing.data.splines] == [True, False]
    points = world_points(drawing)
    expected = np.array([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, 0.5)])
    assert np.abs(points[:, :2] - (expected + (0.3, 0.2))).max() < 1e-5 and np.abs(points[:, 2]).max() < 1e-6
    settings.anchor.location = (-0.5, 0.0, 0.0)                          # live, as an SVG drawing
    moved = world_points(drawing)
    assert np.abs(moved[:, :2] - (expected + (-0.5, 0.0))).max() < 1e-5


def pencil_stroke_points(pencil, index):
    """Point positions (k, 3) of a Grease Pencil object's stroke, and a setter for them."""
    frame = pencil.data.layers.active.frames[0]
    stroke = (frame.drawing.strokes if hasattr(frame, "drawing") else frame.strokes)[index]
    field = "position" if hasattr(stroke.points[0], "position") else "co"

    def set_points(points):
        for point, position in zip(stroke.points, points):
            setattr(point, field, position)
        pencil.data.update_tag()                       # as Blender's drawing tools do

    return np.array([getattr(p, field)[:] for p in stroke.points]), set_points


def test_editing_the_grease_pencil_draws_it_again(scene):
    plane = grid(scene)
    square = [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)]
    pencil = pencil_object([(square, True), ([(0, 0, 0), (1, 0, 1)], False)])
    bpy.context.view_layer.objects.active = plane
    bpy.context.scene.cursor.location = (0.3, 0.2, 0.0)
    assert bpy.ops.mbezier.draw_grease_pencil_on_mesh('EXEC_DEFAULT', pencil=pencil.name, size=1.0) == {'FINISHED'}
    drawing = bpy.context.active_object
    settings = drawing.manifold_bezier_drawing_settings
    assert settings.pencil == pencil and settings.plane == 'AUTO'
    _, set_diagonal = pencil_stroke_points(pencil, 1)
    set_diagonal([(0, 0, 0), (1, 0, 0.5)])                         # the square's size stays the drawing's
    points = world_points(drawing)
    assert np.abs(points[-1, :2] - (0.5 + 0.3, 0.0 + 0.2)).max() < 1e-5
    before = points.copy()
    settings.plane = 'XY'                                          # seen from above, the square is a line
    above = world_points(drawing)
    assert settings.status == "" and np.ptp(above[:, 1]) < 1e-5 and np.ptp(above[:, 0]) == pytest.approx(1, abs=1e-5)
    settings.plane = 'XZ'
    assert settings.status == "" and np.abs(world_points(drawing) - before).max() < 1e-6


def test_grease_pencil_planes_and_errors(scene):
    plane = grid(scene)
    top = pencil_object([([(0, 0, 0), (2, 0, 0), (2, 1, 0)], False)], "Top")
    bpy.context.view_layer.objects.active = plane
    bpy.context.scene.cursor.location = (0.03, 0.05, 0.0)                # inside a triangle
    assert bpy.ops.mbezier.draw_grease_pencil_on_mesh('EXEC_DEFAULT', pencil=top.name, size=2.0) == {'FINISHED'}
    points = world_points(bpy.context.active_object)                     # AUTO: the X-Y plane
    assert np.abs(points[:, :2] - [(-0.97, -0.45), (1.03, -0.45), (1.03, 0.55)]).max() < 1e-5
    bpy.context.view_layer.objects.active = plane
    line = pencil_object([([(0, 0, 0), (2, 0, 0)], False)], "Line")         # a point seen from the side
    bpy.context.view_layer.objects.active = plane
    with pytest.raises(RuntimeError, match="no extent in the YZ plane"):
        bpy.ops.mbezier.draw_grease_pencil_on_mesh('EXEC_DEFAULT', pencil=line.name, plane='YZ')
    bpy.context.view_layer.objects.active = plane
    assert bpy.ops.mbezier.draw_grease_pencil_on_mesh('EXEC_DEFAULT', pencil=top.name, plane='XZ') == {'FINISHED'}
    points = world_points(bpy.context.active_object)                     # seen from the front: a line
    assert np.abs(points[:, 1] - 0.05).max() < 1e-5 and np.ptp(points[:, 0]) == pytest.approx(0.5, abs=1e-5)
    bpy.context.view_layer.objects.active = plane
    with pytest.raises(RuntimeError, match="select a Grease Pencil object"):
        bpy.ops.mbezier.draw_grease_pencil_on_mesh('EXEC_DEFAULT')
    empty = pencil_object([], "Empty Pencil")
    bpy.context.view_layer.objects.active = plane
    with pytest.raises(RuntimeError, match="no strokes"):
        bpy.ops.mbezier.draw_grease_pencil_on_mesh('EXEC_DEFAULT', pencil=empty.name)


def test_a_grease_pencil_stroke_on_a_sphere_keeps_its_length(sphere):
    """Straight strokes through the anchor: their length along the surface is their 2D length."""
    pencil = pencil_object([([(-0.2, 0, 0), (0.2, 0, 0)], False), ([(0, 0, -0.2), (0, 0, 0.2)], False)])
    bpy.context.view_layer.objects.active = sphere
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.0)
    assert bpy.ops.mbezier.draw_grease_pencil_on_mesh('EXEC_DEFAULT', pencil=pencil.name, size=0.4,
                                                      samples=16) == {'FINISHED'}
    drawing = bpy.context.active_object
    assert distance_to(sphere, world_points(drawing)) < 1e-6
    for spline in drawing.data.splines:
        points = np.array([p.co[:3] for p in spline.points])
        length = np.linalg.norm(np.diff(points, axis=0), axis=1).sum()
        assert length == pytest.approx(0.4, rel=1e-2)                  # on a faceted sphere
