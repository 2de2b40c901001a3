"""Issue 18 §5: symmetry (mirrored twin curves that follow their source, live) and freezing a
live curve into a plain curve, a mesh, or a Grease Pencil stroke."""

import bpy
import numpy as np
import pytest

from scene_helpers import add_empties, world_curve_points
from test_mesh_curve_ops import activate, add_curve, curve_points, evaluated_surface, stored_positions


@pytest.fixture
def ball(scene):
    """An icosphere, symmetric across its own Y plane (vertices and triangles alike)."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=1.0)
    obj = bpy.context.active_object
    obj.location = (0.5, -0.3, 0.2)
    bpy.context.view_layer.update()
    return obj


def curve_on_ball(ball, **options):
    directions = np.array([(0.8, 0.5, 0.2), (0.2, 0.7, 0.6), (-0.5, 0.6, 0.3)])
    empties = add_empties(1.05 * directions / np.linalg.norm(directions, axis=1, keepdims=True)
                          + np.array(ball.location))
    activate(ball)
    for empty in empties:
        empty.select_set(True)
    options.setdefault("samples", 17)
    return add_curve(**options)


def twins(source):
    return {obj.manifold_bezier.mirror_axes: obj for obj in bpy.data.objects
            if obj.type == 'CURVE' and obj.manifold_bezier.mirror_of == source}


def flip(points, axes):
    return points * np.array([-1.0 if axis in axes else 1.0 for axis in "XYZ"])


def test_a_mirrored_twin_follows_its_curve(ball):
    """Mirror Y on a Y-symmetric mesh: the twin's control points and curve are the source's
    mirrored across the mesh's own Y plane, and stay so when the mesh changes and when the source
    is edited."""
    source = curve_on_ball(ball)
    source.manifold_bezier.mirror = {'Y'}
    (twin,) = twins(source).values()
    assert twin.manifold_bezier.mirror_axes == "Y" and twin.manifold_bezier.status == ""
    assert np.abs(stored_positions(twin) - flip(stored_positions(source), "Y")).max() < 1e-6
    assert np.abs(curve_points(twin) - flip(curve_points(source), "Y")).max() < 1e-5
    ball.modifiers.new("Displace", 'DISPLACE').strength = 0.2             # uniform: still symmetric
    bpy.context.view_layer.update()
    surface = evaluated_surface(ball)
    assert surface.closest_points(curve_points(twin))[1].max() < 1e-6
    assert np.abs(curve_points(twin) - flip(curve_points(source), "Y")).max() < 1e-5
    source.manifold_bezier.controls[1].co = (0.0, 0.9, 0.7)
    assert np.abs(stored_positions(twin) - flip(stored_positions(source), "Y")).max() < 1e-6
    assert np.abs(curve_points(twin) - flip(curve_points(source), "Y")).max() < 1e-5


def test_two_axes_make_three_twins_and_switching_off_removes_them(ball):
    """X and Y make the twins across X, across Y and across both (the X ones bound to the surface
    points nearest the mirrored positions, as the mesh is not X-symmetric); switched off, they are
    removed."""
    source = curve_on_ball(ball, samples=9)
    source.manifold_bezier.mirror = {'X', 'Y'}
    made = twins(source)
    assert sorted(made) == ["X", "XY", "Y"]
    surface = evaluated_surface(ball)
    for axes, twin in made.items():
        assert twin.manifold_bezier.status == ""
        assert surface.closest_points(stored_positions(twin))[1].max() < 1e-6
        assert np.linalg.norm(stored_positions(twin) - flip(stored_positions(source), axes), axis=1).max() < 0.05
    names = [twin.name for twin in made.values()]
    source.manifold_bezier.mirror = set()
    assert twins(source) == {} and not any(name in bpy.data.objects for name in names)


def test_a_twin_whose_source_is_deleted_becomes_a_curve_of_its_own(ball):
    source = curve_on_ball(ball, samples=9)
    source.manifold_bezier.mirror = {'Y'}
    (twin,) = twins(source).values()
    bpy.data.objects.remove(source)
    bpy.context.view_layer.update()
    settings = twin.manifold_bezier
    assert settings.mirror_axes == "" and "curve of its own" in settings.note
    settings.samples = 5
    assert len(curve_points(twin)) == 5 and settings.status == ""


def test_freeze_to_a_plain_curve_keeps_the_shape_and_stops_following(ball, undo):
    source = curve_on_ball(ball, samples=9, offset=0.05)
    source.manifold_bezier.mirror = {'Y'}
    (twin,) = twins(source).values()
    bpy.context.view_layer.update()
    shape, twin_shape = world_curve_points(source), world_curve_points(twin)
    activate(source)
    bpy.ops.ed.undo_push(message="before freezing")
    assert bpy.ops.mbezier.freeze_curve('EXEC_DEFAULT', True, target='CURVE') == {'FINISHED'}
    assert source.manifold_bezier.kind == 'NONE' and source.parent is None
    assert np.abs(world_curve_points(source) - shape).max() < 1e-6
    assert twin.manifold_bezier.kind == 'NONE'                                 # its twin is frozen with it
    ball.modifiers.new("Displace", 'DISPLACE').strength = 0.3
    bpy.context.view_layer.update()
    assert np.abs(world_curve_points(source) - shape).max() < 1e-6             # no longer follows
    assert np.abs(world_curve_points(twin) - twin_shape).max() < 1e-6
    name = source.name
    with undo():
        bpy.ops.ed.undo()
    assert bpy.data.objects[name].manifold_bezier.kind == 'MESH'


def test_freeze_to_a_mesh_makes_the_tube(ball):
    source = curve_on_ball(ball, samples=9, offset=0.05, bevel_depth=0.02)
    centre_line = world_curve_points(source)
    name = source.name
    activate(source)
    assert bpy.ops.mbezier.freeze_curve('EXEC_DEFAULT', True, target='MESH') == {'FINISHED'}
    frozen = bpy.data.objects[name]
    assert frozen.type == 'MESH' and frozen.manifold_bezier.kind == 'NONE' and len(frozen.data.polygons) > 0
    flat = np.empty(3 * len(frozen.data.vertices))
    frozen.data.vertices.foreach_get("co", flat)
    world = flat.reshape(-1, 3) @ np.array(frozen.matrix_world)[:3, :3].T + np.array(frozen.matrix_world)[:3, 3]
    gaps = np.linalg.norm(world[:, None] - centre_line[None], axis=2).min(axis=1)
    assert gaps.max() < 0.02 + 0.02                            # the tube's vertices round its centre line


def test_bake_to_a_grease_pencil_stroke(ball):
    """A Grease Pencil object (legacy on 4.2, the new type on 4.3 and later) with one stroke along
    the curve, as thick as its tube; the live curve stays."""
    source = curve_on_ball(ball, samples=9, bevel_depth=0.02)
    shape = world_curve_points(source)
    activate(source)
    before = set(bpy.data.objects)
    assert bpy.ops.mbezier.freeze_curve('EXEC_DEFAULT', True, target='GREASE_PENCIL') == {'FINISHED'}
    (stroke_object,) = set(bpy.data.objects) - before
    assert stroke_object.type in {'GPENCIL', 'GREASEPENCIL'} and source.manifold_bezier.kind == 'MESH'
    layer = stroke_object.data.layers[0]
    frame = layer.frames[0]
    if hasattr(frame, "drawing"):
        stroke = frame.drawing.strokes[0]
        points = np.array([p.position[:] for p in stroke.points])
        assert np.allclose([p.radius for p in stroke.points], 0.02)
    else:
        stroke = frame.strokes[0]
        points = np.array([p.co[:] for p in stroke.points])
    points = points @ np.array(stroke_object.matrix_world)[:3, :3].T + np.array(stroke_object.matrix_world)[:3, 3]
    assert points.shape == shape.shape and np.abs(points - shape).max() < 1e-5
    assert len(stroke_object.data.materials) == 1
