"""Issue 18 §2: curves are computed on the mesh as it stands in the world, so non-uniform and
negative object scales give the world's geodesics, and offsets and tube radii are world units;
moving or rotating the mesh carries its curves along at once, without a rebuild."""

import bpy
import numpy as np
import pytest
from mathutils import Euler

from manifolds.mesh import curves
from scene_helpers import add_empties, in_world, world_curve_points, world_surface
from test_mesh_curve_ops import activate, add_curve
from test_surface_artists_see import counted  # noqa: F401  (the fixture)


@pytest.fixture
def stretched(scene):
    """An icosphere under a non-uniform scale, rotated and moved."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=1.0)
    obj = bpy.context.active_object
    obj.scale = (1.5, 0.7, 2.0)
    obj.rotation_euler = Euler((0.3, 0.2, 0.5))
    obj.location = (1.0, 2.0, 3.0)
    bpy.context.view_layer.update()
    return obj


def curve_between(mesh_obj, vertices, **options):
    """A curve through empties at the world positions of some of the mesh's vertices."""
    positions = in_world(mesh_obj, [mesh_obj.data.vertices[i].co[:] for i in vertices])
    empties = add_empties(positions)
    activate(mesh_obj)
    for empty in empties:
        empty.select_set(True)
    return add_curve(**options), positions


def polyline_length(points):
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def test_a_shortest_curve_under_non_uniform_scale_is_the_world_geodesic(stretched):
    """Two control points: the curve is the shortest path of the mesh as it stands in the world,
    as long as the exact world geodesic (5.6% too long when computed in local space)."""
    obj, ends = curve_between(stretched, [10, 600], samples=65)
    world = world_surface(stretched)
    a, b = world.closest_points(ends)[0]
    points = world_curve_points(obj)
    assert world.closest_points(points)[1].max() < 1e-5
    assert np.abs(points[[0, -1]] - ends).max() < 1e-5
    # the samples' polyline cuts the path's bends by less than 1e-3 of its length, and is no longer
    length = float(world.dist(a, b))
    assert length * (1 - 1e-3) < polyline_length(points) <= length * (1 + 1e-9)
    expected, _, _ = curves.evaluate_curve(world, np.stack([a, b]), samples=65)
    assert np.abs(points - expected).max() < 1e-5


def test_offset_and_tube_radius_are_world_units(stretched):
    """A Normal Offset of 0.05 lifts the curve 0.05 in the world, and the curve object carries no
    scale, so its Bevel Depth is the tube's radius in the world."""
    flat, _ = curve_between(stretched, [10, 300, 600], samples=17, offset=0.0)
    lifted, _ = curve_between(stretched, [10, 300, 600], samples=17, offset=0.05, bevel_depth=0.02)
    gaps = np.linalg.norm(world_curve_points(lifted) - world_curve_points(flat), axis=1)
    assert np.abs(gaps - 0.05).max() < 1e-5
    linear = np.array(lifted.matrix_world)[:3, :3]
    assert np.abs(linear.T @ linear - np.eye(3)).max() < 1e-6                   # a rigid motion
    assert lifted.data.bevel_depth == pytest.approx(0.02)


def test_negative_scale_is_exact_and_offsets_outwards(scene):
    """A mirrored, stretched sphere: the curve is still the world geodesic, and a positive offset
    lifts it away from the centre."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=1.0)
    mirrored = bpy.context.active_object
    mirrored.scale = (-1.5, 0.8, 1.2)
    bpy.context.view_layer.update()
    obj, ends = curve_between(mirrored, [10, 600], samples=33, offset=0.05)
    flat, _ = curve_between(mirrored, [10, 600], samples=33)
    world = world_surface(mirrored)
    a, b = world.closest_points(ends)[0]
    length = float(world.dist(a, b))
    assert length * (1 - 1e-3) < polyline_length(world_curve_points(flat)) <= length * (1 + 1e-9)
    expected, _, _ = curves.evaluate_curve(world, np.stack([a, b]), samples=33)
    assert np.abs(world_curve_points(flat) - expected).max() < 1e-5
    assert np.all(np.linalg.norm(world_curve_points(obj), axis=1) > np.linalg.norm(world_curve_points(flat), axis=1))


def test_moving_the_mesh_carries_its_curves_and_scaling_it_rebuilds_them(stretched, counted):
    """Rotating and moving the mesh moves its curve rigidly with it and evaluates nothing; a new
    scale rebuilds the curve on the newly stretched surface."""
    obj, _ = curve_between(stretched, [10, 300, 600], samples=17)
    before = world_curve_points(obj)
    old = np.array(stretched.matrix_world)
    counted.clear()
    stretched.rotation_euler = Euler((1.0, -0.4, 2.0))
    stretched.location = (-2.0, 0.5, 1.0)
    bpy.context.view_layer.update()
    assert counted["curves"] == 0
    motion = np.array(stretched.matrix_world) @ np.linalg.inv(old)
    assert np.abs(world_curve_points(obj) - in_world_of(motion, before)).max() < 1e-5
    stretched.scale = (0.6, 1.4, 1.0)
    bpy.context.view_layer.update()
    assert counted["curves"] == 1 and obj.manifold_bezier.status == ""
    assert world_surface(stretched).closest_points(world_curve_points(obj))[1].max() < 1e-5


def in_world_of(matrix, points):
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def test_save_and_reload_keep_the_world_placement(stretched, tmp_path):
    """The parent inverse that undoes the stretch is saved with the curve: after reloading, the
    curve is where it was and a moved control point rebuilds it on the world surface."""
    obj, _ = curve_between(stretched, [10, 300, 600], samples=17)
    name, before = obj.name, world_curve_points(obj)
    path = str(tmp_path / "stretched.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    assert np.abs(world_curve_points(obj) - before).max() < 1e-6
    obj.manifold_bezier.controls[1].co = obj.manifold_bezier.controls[1].co * 1.2
    assert obj.manifold_bezier.status == ""
    mesh_obj = obj.manifold_bezier.mesh
    assert world_surface(mesh_obj).closest_points(world_curve_points(obj))[1].max() < 1e-5
