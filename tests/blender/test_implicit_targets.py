"""Curves on metaballs and on analytic empties (issue 19 §2): made by Curve on Mesh and the draw
tool with the same options as on meshes, on the surface Blender shows, following the metaball's
elements as they move, with undo and save/reload."""

import os

import bpy
import numpy as np
import pytest
from mathutils import Vector

import manifolds
from manifolds import implicit
from scene_helpers import add_empties, in_world, world_curve_points, world_surface
from test_mesh_curve_ops import activate, curve_points, extension


def add_curve(**options):
    options.setdefault("offset", 0.0)
    before = set(bpy.data.objects)
    assert bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, **options) == {'FINISHED'}
    (obj,) = set(bpy.data.objects) - before
    return obj


@pytest.fixture
def metaball(scene):
    """A metaball of three elements (one an ellipsoid), its polygonisation fine (resolution 0.05),
    moved, turned and stretched."""
    data = bpy.data.metaballs.new("Blob")
    data.resolution = 0.05
    data.threshold = 0.6
    for co, radius, kind in (((-0.9, 0.0, 0.0), 1.0, 'BALL'), ((0.0, 0.4, 0.1), 1.1, 'BALL'),
                             ((0.9, 0.0, -0.1), 1.0, 'ELLIPSOID')):
        element = data.elements.new(type=kind)
        element.co, element.radius, element.stiffness = co, radius, 2.0
        if kind == 'ELLIPSOID':
            element.size_x, element.size_y, element.size_z = 1.3, 0.8, 1.0
    obj = bpy.data.objects.new("Blob", data)
    scene.collection.objects.link(obj)
    obj.location = (0.3, -0.2, 0.5)
    obj.rotation_euler = (0.2, 0.0, 0.4)
    obj.scale = (1.2, 1.0, 0.9)
    activate(obj)
    bpy.context.view_layer.update()
    return obj


def around(obj, count, radius=1.1, height=0.3):
    """Empties round an object's local z axis, placed in the world (control points near its surface)."""
    angles = np.linspace(0.3, 2.6, count)
    local = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.full(count, height)], axis=1)
    empties = add_empties(in_world(obj, local))
    select_with(obj, empties)
    return empties


def select_with(target, empties):
    """The target active, the empties (the control points) selected with it."""
    activate(target)
    for empty in empties:
        empty.select_set(True)


def blender_surface_gap(obj, points):
    """Distances of world points to Blender's own polygonisation of the object (its evaluated mesh)."""
    _, gaps = world_surface(obj).closest_points(points)
    return gaps


@pytest.mark.parametrize("geodesic", ['SHORTEST', 'STRAIGHTEST', 'PROJECTION'])
def test_a_metaball_curve_lies_on_the_surface_blender_shows(metaball, geodesic):
    around(metaball, 4)
    obj = add_curve(samples=17, geodesic=geodesic)
    settings = obj.manifold_bezier
    assert settings.kind == 'MESH' and settings.mesh == metaball and settings.status == ""
    points = world_curve_points(obj)
    # Blender's mesh interpolates the field linearly inside cells of the resolution: its distance
    # to the true surface is a small fraction of a cell.
    assert blender_surface_gap(metaball, points).max() <= 0.3 * metaball.data.resolution * max(metaball.scale)
    assert obj.parent == metaball


def test_the_curve_follows_the_elements_as_they_move(metaball):
    around(metaball, 4)
    obj = add_curve(samples=9)
    before = world_curve_points(obj).copy()
    metaball.data.elements[1].co = (0.1, 0.6, 0.2)
    bpy.context.view_layer.update()
    after = world_curve_points(obj)
    assert obj.manifold_bezier.status == ""
    assert np.abs(after - before).max() > 0.05
    assert blender_surface_gap(metaball, after).max() <= 0.3 * metaball.data.resolution * max(metaball.scale)


def test_undo_and_save_and_reload(metaball, undo, tmp_path):
    around(metaball, 4)
    bpy.ops.ed.undo_push(message="before")
    obj = add_curve(samples=9)
    name = obj.name
    with undo():
        bpy.ops.ed.undo()
        assert name not in bpy.data.objects
        bpy.ops.ed.redo()
    assert bpy.data.objects[name].manifold_bezier.mesh.name == "Blob"
    saved = curve_points(bpy.data.objects[name]).copy()
    path = os.path.join(tmp_path, "metaball.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    assert np.abs(curve_points(obj) - saved).max() < 1e-6
    bpy.data.objects["Blob"].data.elements[0].co = (-1.2, -0.3, 0.0)
    bpy.context.view_layer.update()
    assert obj.manifold_bezier.status == "" and np.abs(curve_points(obj) - saved).max() > 0.02


@pytest.fixture
def analytic_torus(scene):
    empty = bpy.data.objects.new("Torus", None)
    scene.collection.objects.link(empty)
    empty.location = (0.5, 0.0, -0.3)
    empty.rotation_euler = (0.4, 0.1, 0.0)
    shape = empty.manifold_bezier_analytic
    shape.shape, shape.major_radius, shape.minor_radius = 'TORUS', 1.0, 0.42
    activate(empty)
    bpy.context.view_layer.update()
    return empty


def torus_local(points, empty):
    matrix = np.linalg.inv(np.array(empty.matrix_world))
    return np.asarray(points) @ matrix[:3, :3].T + matrix[:3, 3]


def test_a_curve_on_an_analytic_torus_is_the_engines_curve(analytic_torus):
    angles = np.radians([[-160, 60], [-95, 165], [-40, 0], [25, 120]])
    ring = 1.0 + 0.42 * np.cos(angles[:, 1])
    local = np.stack([ring * np.cos(angles[:, 0]), ring * np.sin(angles[:, 0]), 0.42 * np.sin(angles[:, 1])], 1)
    select_with(analytic_torus, add_empties(in_world(analytic_torus, local)))
    obj = add_curve(samples=17)
    points = torus_local(world_curve_points(obj), analytic_torus)
    torus = implicit.surface(implicit.torus(1.0, 0.42))
    expected = manifolds.bezier(torus.geodesic, local, np.linspace(0, 1, 17))
    # float32 storage of the control points and of the curve's points: 1e-6 of the size
    assert np.abs(points - expected).max() < 1e-5
    # Changing the radii moves the curve onto the new torus.
    analytic_torus.manifold_bezier_analytic.minor_radius = 0.3
    bpy.context.view_layer.update()
    moved = torus_local(world_curve_points(obj), analytic_torus)
    tube = np.hypot(np.hypot(moved[:, 0], moved[:, 1]) - 1.0, moved[:, 2])
    assert obj.manifold_bezier.status == "" and np.abs(tube - 0.3).max() < 1e-5


def test_a_sphere_empty_and_the_draw_tool(scene):
    empty = bpy.data.objects.new("Ball", None)
    scene.collection.objects.link(empty)
    empty.manifold_bezier_analytic.shape, empty.manifold_bezier_analytic.radius = 'SPHERE', 2.0
    activate(empty)
    bpy.context.view_layer.update()
    session = extension("operators.draw_tool").PickSession(empty, bpy.context.evaluated_depsgraph_get())
    point = session.hit(Vector((0.0, -5.0, 0.3)), Vector((0.0, 1.0, 0.0)))
    assert point is not None and np.linalg.norm(point) == pytest.approx(2.0, abs=1e-10) and point[1] < 0
    assert session.hit(Vector((0.0, -5.0, 3.0)), Vector((0.0, 1.0, 0.0))) is None


def test_targets_are_refused_clearly(scene):
    empty = bpy.data.objects.new("Plain", None)
    scene.collection.objects.link(empty)
    activate(empty)
    assert not bpy.ops.mbezier.add_mesh_curve.poll()
    empty.manifold_bezier_analytic.shape = 'TORUS'
    empty.manifold_bezier_analytic.major_radius, empty.manifold_bezier_analytic.minor_radius = 0.3, 0.5
    select_with(empty, add_empties([(0.8, 0.0, 0.0), (0.0, 0.8, 0.0)]))
    with pytest.raises(RuntimeError, match="ring torus"):
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True)


def test_projection_is_refused_on_a_mesh(scene):
    bpy.ops.mesh.primitive_torus_add()
    torus = bpy.context.active_object
    select_with(torus, add_empties([(1.2, 0.0, 0.1), (0.0, 1.2, 0.1)]))
    with pytest.raises(RuntimeError, match="Projection works on metaballs and analytic surfaces only"):
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, geodesic='PROJECTION')


def test_projection_and_shortest_agree_for_near_points(metaball):
    """Both leave a control point along the chord's tangent part: for control points close
    together their curves nearly coincide (Example 11 against Example 15)."""
    around(metaball, 4, radius=0.9, height=0.2)
    for empty, angle in zip(sorted((o for o in bpy.context.selected_objects if o.type == 'EMPTY'),
                                   key=lambda o: o.name), np.linspace(0.9, 1.3, 4)):
        empty.location = in_world(metaball, [[0.9 * np.cos(angle), 0.9 * np.sin(angle), 0.2]])[0]
    bpy.context.view_layer.update()
    shortest = world_curve_points(add_curve(samples=9))
    select_with(metaball, [o for o in bpy.data.objects if o.type == 'EMPTY'])
    projected = world_curve_points(add_curve(samples=9, geodesic='PROJECTION'))
    assert np.abs(shortest - projected).max() < 0.01


def test_tangent_projection_says_when_the_surface_bends_too_much(metaball):
    around(metaball, 4)
    with pytest.raises(RuntimeError, match="Tangent Projection failed: the surface bends too much"):
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, geodesic='TANGENT_PROJECTION', samples=9)
