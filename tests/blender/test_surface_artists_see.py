"""Issue 18 §1: curves are built on the surface the artist sees (Object Mode's evaluated mesh,
whatever the mode), a picked vertex is the point Blender shows for it, control points stay pinned
to their (triangle, barycentric) while the connectivity is unchanged (exact round trips), and
only the curves whose inputs changed are rebuilt."""

import sys
from collections import Counter

import bpy
import numpy as np
import pytest
import sandbox

from scene_helpers import add_empties
from test_mesh_curve_ops import activate, add_curve, curve_points, evaluated_surface, select_in_order, stored_positions


def extension(module):
    return sys.modules[f"{sandbox.MODULE}.{module}"]


@pytest.fixture
def displaced(scene):
    """An icosphere of radius 1 sculpted by a Displace modifier (clouds, strength 0.2), hidden in
    Edit Mode as Displace is by default."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=1.0)
    obj = bpy.context.active_object
    texture = bpy.data.textures.new("bumps", 'CLOUDS')
    texture.noise_scale = 0.6
    modifier = obj.modifiers.new("Displace", 'DISPLACE')
    modifier.texture, modifier.strength, modifier.show_in_editmode = texture, 0.2, False
    bpy.context.view_layer.update()
    return obj


def curve_on(mesh_obj, directions, **options):
    """A curve on `mesh_obj` through empties placed along `directions` (bound to the nearest
    surface points)."""
    directions = np.asarray(directions, dtype=np.float64)
    empties = add_empties(1.05 * directions / np.linalg.norm(directions, axis=1, keepdims=True))
    activate(mesh_obj)
    for empty in empties:
        empty.select_set(True)
    obj = add_curve(**options)
    for empty in empties:
        bpy.data.objects.remove(empty)
    return obj


FOUR = [(1, 0.2, 0.3), (0.6, 0.8, 0.1), (0.1, 0.9, 0.5), (-0.4, 0.7, 0.6)]


def test_edit_mode_builds_on_the_surface_of_object_mode(displaced):
    """Through Selected from Edit Mode, where the Displace modifier is hidden: the curve lies on
    the displaced surface of Object Mode, not on the icosphere under it."""
    select_in_order(displaced, [0, 40, 120])
    obj = add_curve(samples=17)
    assert bpy.context.object.mode == 'OBJECT' and obj.manifold_bezier.status == ""
    surface = evaluated_surface(displaced)
    assert surface.closest_points(curve_points(obj))[1].max() < 1e-6
    assert np.abs(np.linalg.norm(curve_points(obj), axis=1) - 1.0).max() > 0.02      # off the bare sphere
    # the picked vertices are their own displaced vertices (Displace keeps the vertex numbers)
    assert np.abs(stored_positions(obj) - surface.vertices[surface.input_vertex[[0, 40, 120]]]).max() < 1e-6


def test_picked_vertices_under_a_renumbering_modifier_say_so(scene):
    """Under Decimate, Blender cannot tell which evaluated point a picked vertex is: the curve
    binds the vertices to the nearest surface points and says so in the panel."""
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12)
    ball = bpy.context.active_object
    ball.modifiers.new("Decimate", 'DECIMATE').ratio = 0.5
    select_in_order(ball, [30, 100, 200])
    obj = add_curve(samples=9)
    note = obj.manifold_bezier.note
    assert "nearest points" in note and "Decimate" in note
    surface = evaluated_surface(ball)
    assert surface.closest_points(stored_positions(obj))[1].max() < 1e-6


def test_multires_on_a_non_manifold_base_from_edit_mode(scene):
    """Suzanne's base mesh fails the surface check; with Multires, the surface a curve is built on
    (the subdivided one) passes it, from Edit Mode as from empties in Object Mode."""
    bpy.ops.mesh.primitive_monkey_add()
    monkey = bpy.context.active_object
    bpy.ops.object.modifier_add(type='MULTIRES')
    bpy.ops.object.multires_subdivide(modifier="Multires", mode='CATMULL_CLARK')
    head = [i for i in (100, 200, 300) if i < len(monkey.data.vertices)]
    select_in_order(monkey, head)
    obj = add_curve(samples=9)
    assert obj.manifold_bezier.status == "" and bpy.context.object.mode == 'OBJECT'
    assert evaluated_surface(monkey).closest_points(curve_points(obj))[1].max() < 1e-6


def test_edit_mode_toggles_and_a_strength_round_trip_leave_the_curve_exactly(displaced):
    """Entering and leaving Edit Mode changes nothing; a strength of 0.4 moves the control points
    with the surface at their (triangle, barycentric) bindings, and 0.2 again gives the curve it
    had, bit for bit."""
    obj = curve_on(displaced, FOUR, samples=17)
    shape, controls = curve_points(obj).copy(), stored_positions(obj).copy()
    bindings = [(c.triangle, tuple(c.barycentric)) for c in obj.manifold_bezier.controls]
    for _ in range(5):
        activate(displaced)
        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.object.mode_set(mode='OBJECT')
    assert np.array_equal(curve_points(obj), shape) and np.array_equal(stored_positions(obj), controls)
    displaced.modifiers["Displace"].strength = 0.4
    bpy.context.view_layer.update()
    assert [(c.triangle, tuple(c.barycentric)) for c in obj.manifold_bezier.controls] == bindings
    assert np.abs(stored_positions(obj) - controls).max() > 1e-3                   # moved with the surface
    stronger = evaluated_surface(displaced)
    assert stronger.closest_points(curve_points(obj))[1].max() < 1e-6
    displaced.modifiers["Displace"].strength = 0.2
    bpy.context.view_layer.update()
    assert np.array_equal(curve_points(obj), shape) and np.array_equal(stored_positions(obj), controls)
    assert obj.manifold_bezier.status == ""


def test_a_new_connectivity_rebinds_to_the_nearest_points(displaced):
    """A Subdivision modifier added under the curve changes the connectivity: the control points
    bind to the surface points nearest where they were."""
    obj = curve_on(displaced, FOUR, samples=9)
    before = stored_positions(obj).copy()
    displaced.modifiers.new("Subdivision", 'SUBSURF').levels = 1
    bpy.context.view_layer.update()
    surface = evaluated_surface(displaced)
    assert surface.closest_points(stored_positions(obj))[1].max() < 1e-6
    assert np.linalg.norm(stored_positions(obj) - before, axis=1).max() < 0.05


@pytest.fixture
def counted(monkeypatch):
    """How many curves are evaluated and mesh surfaces set up by the extension."""
    counts = Counter()
    curves = extension("manifolds.mesh.curves")
    surface_class = extension("manifolds.mesh").MeshSurface
    evaluate_curve, set_up = curves.evaluate_curve, surface_class.__init__

    def counting_evaluation(*args, **kwargs):
        counts["curves"] += 1
        return evaluate_curve(*args, **kwargs)

    def counting_set_up(*args, **kwargs):
        counts["surfaces"] += 1
        return set_up(*args, **kwargs)

    monkeypatch.setattr(curves, "evaluate_curve", counting_evaluation)
    monkeypatch.setattr(surface_class, "__init__", counting_set_up)
    return counts


def test_only_the_curves_whose_inputs_changed_rebuild(displaced, counted):
    """Three curves on a mesh: Edit Mode toggles rebuild none, a fourth curve evaluates only
    itself, a setting of one rebuilds that one, a strength change all four, and going back to a
    strength seen before sets up no surface."""
    curves = [curve_on(displaced, np.roll(FOUR, i, axis=0), samples=9) for i in range(3)]
    counted.clear()
    for _ in range(3):
        activate(displaced)
        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.object.mode_set(mode='OBJECT')
    assert counted["curves"] == 0
    select_in_order(displaced, [5, 50, 90])
    curves.append(add_curve(samples=9))
    assert counted["curves"] == 1 and counted["surfaces"] == 0
    curves[0].manifold_bezier.samples = 11
    assert counted["curves"] == 2
    displaced.modifiers["Displace"].strength = 0.3
    bpy.context.view_layer.update()
    assert counted["curves"] == 6 and counted["surfaces"] == 1
    displaced.modifiers["Displace"].strength = 0.2
    bpy.context.view_layer.update()
    assert counted["curves"] == 10 and counted["surfaces"] == 1                  # the 0.2 surface was kept
    assert all(c.manifold_bezier.status == "" for c in curves)
