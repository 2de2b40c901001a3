"""Curves on meshes inside Blender: picking, drawing with every option, the live link to the
mesh, splines, undo, save and reload, the draw tool's logic and the overlay."""

import os
import sys

import bmesh
import bpy
import numpy as np
import pytest
import sandbox
from mathutils import Vector

from manifolds.mesh import curves
from scene_helpers import add_empties, evaluated_surface


def extension(module):
    """One of the extension's own modules (\"operators.live\"), as Blender loaded it."""
    return sys.modules[f"{sandbox.MODULE}.{module}"]


def curve_points(obj):
    spline = obj.data.splines[0]
    flat = np.empty(len(spline.points) * 4)
    spline.points.foreach_get("co", flat)
    return flat.reshape(-1, 4)[:, :3]


def stored_positions(obj):
    return np.array([c.co[:] for c in obj.manifold_bezier.controls])


def add_curve(**options):
    """A curve on the active mesh by the operator; on the surface itself unless an offset is given
    (new curves are lifted by their tube's radius by default)."""
    options.setdefault("offset", 0.0)
    before = set(bpy.data.objects)
    assert bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, **options) == {'FINISHED'}
    (obj,) = set(bpy.data.objects) - before
    return obj


def fails(message, **options):
    """The operator is cancelled with an error mentioning `message`, and no object is added."""
    before = set(bpy.data.objects)
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, **options)
    assert set(bpy.data.objects) == before


def activate(obj):
    for other in bpy.context.selected_objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


@pytest.fixture
def torus(scene):
    bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16, major_radius=1.0, minor_radius=0.35)
    return bpy.context.active_object


@pytest.fixture
def suzanne(scene):
    bpy.ops.mesh.primitive_monkey_add()
    obj = bpy.context.active_object
    obj.modifiers.new("Subdivision", 'SUBSURF').levels = 1
    return obj


def ring_empties(mesh_obj, count, radius=1.268, height=0.225, span=2 * np.pi):
    """Empties around the torus (`span` radians of it, evenly), 40° up its tube (off the rings of
    vertices, where shortest paths could pass either side of a row of cone vertices)."""
    angles = np.linspace(0, span, count + 1)[:-1] + 0.2
    positions = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.full(count, height)], axis=1)
    empties = add_empties(positions)
    activate(mesh_obj)
    for empty in empties:
        empty.select_set(True)
    return positions


def select_in_order(obj, indices):
    bpy.ops.object.mode_set(mode='EDIT')
    bm = bmesh.from_edit_mesh(obj.data)
    bm.verts.ensure_lookup_table()
    for vertex in bm.verts:
        vertex.select = False
    for i in indices:
        bm.verts[i].select = True
        bm.select_history.add(bm.verts[i])
    bmesh.update_edit_mesh(obj.data)


def head_vertices(obj, count):
    """Original vertices of Suzanne's head (not its eyes), spread over it."""
    surface = evaluated_surface(obj)
    original = len(obj.data.vertices)        # Subdivision keeps the original vertices first
    labels = surface.component[surface.topology.vertex_corner[surface.input_vertex[:original]] // 3]
    head = np.flatnonzero(labels == np.bincount(labels).argmax())
    return [int(head[i]) for i in np.linspace(0, len(head) - 1, count + 2)[1:-1].astype(int)]


def test_curve_through_vertices_selected_in_order(suzanne):
    picked = head_vertices(suzanne, 3)
    select_in_order(suzanne, picked)
    obj = add_curve(samples=33, geodesic='SHORTEST')
    assert bpy.context.object.mode == 'OBJECT' and bpy.context.active_object == obj
    settings = obj.manifold_bezier
    assert settings.kind == 'MESH' and settings.mesh == suzanne and obj.parent == suzanne
    # each picked vertex is its own vertex of the evaluated (subdivided) surface, where Blender
    # shows it, not the surface point nearest the cage vertex (0.01 to 0.1 away)
    surface = evaluated_surface(suzanne)
    controls = surface.at_vertices(np.array(picked))
    assert np.abs(stored_positions(obj) - surface.positions(controls)).max() < 1e-6
    corners = np.array([suzanne.data.vertices[i].co[:] for i in picked])
    assert np.linalg.norm(stored_positions(obj) - corners, axis=1).min() > 1e-3
    assert settings.note == ""
    # the same curve from an independent reading of the mesh and the engine
    expected, _, _ = curves.evaluate_curve(surface, controls, samples=33)
    assert np.abs(curve_points(obj) - expected).max() < 1e-5


def test_unknown_selection_order_is_an_error(suzanne):
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    fails("order of the")
    assert bpy.context.object.mode == 'EDIT'


def test_errors_leave_the_scene_unchanged(torus):
    fails("no control points")
    add_empties([(1.35, 0, 0)])
    activate(torus)
    bpy.data.objects["Empty.000"].select_set(True)
    fails("no control points")
    # two components: a second torus joined into the mesh, a control point on each
    bpy.ops.mesh.primitive_torus_add(location=(4, 0, 0))
    other = bpy.context.active_object
    activate(torus)
    other.select_set(True)
    bpy.ops.object.join()
    for obj in list(bpy.data.objects):
        if obj.type == 'EMPTY':
            bpy.data.objects.remove(obj)
    add_empties([(1.35, 0, 0), (5.35, 0, 0)])
    activate(torus)
    for name in ("Empty.000", "Empty.001"):
        bpy.data.objects[name].select_set(True)
    fails("different connected component")


def test_a_non_manifold_mesh_is_reported(scene):
    vertices = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)]
    faces = [(0, 1, 2), (1, 0, 3), (0, 1, 4)]          # three faces on edge 0–1
    mesh = bpy.data.meshes.new("fin")
    mesh.from_pydata(vertices, [], faces)
    obj = bpy.data.objects.new("fin", mesh)
    bpy.context.collection.objects.link(obj)
    add_empties([(0.2, 0.5, 0), (0.2, -0.5, 0)])
    activate(obj)
    for name in ("Empty.000", "Empty.001"):
        bpy.data.objects[name].select_set(True)
    fails("non-manifold")
    assert len(mesh.vertices) == 5 and len(mesh.polygons) == 3          # the source is untouched


def test_no_active_mesh_fails_the_poll(scene):
    with pytest.raises(RuntimeError, match="poll"):
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True)


@pytest.mark.parametrize("geodesic", ['SHORTEST', 'LOCALLY_SHORTEST', 'STRAIGHTEST', 'TANGENT_PROJECTION'])
def test_every_geodesic_and_a_closed_c1_chain_on_a_torus(torus, geodesic):
    ring_empties(torus, 6)
    obj = add_curve(geodesic=geodesic, layout='C1', degree=3, cyclic=True, samples=9)
    points = curve_points(obj)
    assert obj.data.splines[0].use_cyclic_u and len(points) == 2 * 8
    _, gaps = evaluated_surface(torus).closest_points(points)
    assert gaps.max() < 1e-6                                    # on the surface
    turning = np.diff(np.unwrap(np.arctan2(points[:, 1], points[:, 0])))
    assert np.all(turning > 0) and turning.sum() == pytest.approx(2 * np.pi * 15 / 16, abs=0.3)   # once round


def test_offset_and_evaluations(torus):
    ring_empties(torus, 4)
    flat = curve_points(add_curve(layout='SINGLE', samples=17))
    activate(torus)
    for name in ("Empty.000", "Empty.001", "Empty.002", "Empty.003"):
        bpy.data.objects[name].select_set(True)
    lifted = curve_points(add_curve(layout='SINGLE', samples=17, offset=0.1))
    assert np.abs(np.linalg.norm(lifted - flat, axis=1) - 0.1).max() < 1e-5
    activate(torus)
    for name in ("Empty.000", "Empty.001", "Empty.002", "Empty.003"):
        bpy.data.objects[name].select_set(True)
    subdivided = add_curve(evaluation='SUBDIVISION', depth=3)
    assert len(subdivided.data.splines[0].points) == 2 ** 3 + 1
    activate(torus)
    for name in ("Empty.000", "Empty.001", "Empty.002", "Empty.003"):
        bpy.data.objects[name].select_set(True)
    # Aitken evaluates Φ beyond its segment: the shortest geodesic goes on straightest past its ends
    through = add_curve(evaluation='INTERPOLATE', samples=13)
    points = curve_points(through)
    assert np.abs(points[::4] - stored_positions(through)).max() < 1e-5      # Aitken: through every point


def test_straightest_geodesics_on_a_cube_stay_on_its_faces(scene):
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.active_object
    add_empties([(1.2, -0.5, 0.3), (0.4, 0.6, 1.2), (-0.5, 1.2, -0.2)])
    activate(cube)
    for name in ("Empty.000", "Empty.001", "Empty.002"):
        bpy.data.objects[name].select_set(True)
    points = curve_points(add_curve(geodesic='STRAIGHTEST', samples=33))
    assert np.abs(np.abs(points).max(axis=1) - 1.0).max() < 1e-5


def test_settings_rebuild_the_curve_and_bad_values_keep_it(torus):
    ring_empties(torus, 7)
    obj = add_curve(layout='C0', samples=9)
    assert len(curve_points(obj)) == 2 * 8 + 1
    obj.manifold_bezier.samples = 5
    assert len(curve_points(obj)) == 2 * 4 + 1 and obj.manifold_bezier.status == ""
    obj.manifold_bezier.degree = 4                     # 7 points make no chain of quartics
    assert "multiple of 4" in obj.manifold_bezier.status
    assert len(curve_points(obj)) == 2 * 4 + 1
    obj.manifold_bezier.degree = 2
    assert obj.manifold_bezier.status == "" and len(curve_points(obj)) == 3 * 4 + 1


def test_a_moved_control_point_rebinds_to_the_surface(torus):
    ring_empties(torus, 4)
    obj = add_curve(samples=9)
    obj.manifold_bezier.controls[1].co = (0.0, 1.6, 0.0)      # off the surface
    surface = evaluated_surface(torus)
    moved = stored_positions(obj)[1]
    assert np.linalg.norm(moved - (0.0, 1.35, 0.0)) < 0.02     # onto the outer equator
    assert surface.closest_points(moved[None])[1][0] < 1e-6
    assert np.abs(curve_points(obj)[0] - stored_positions(obj)[0]).max() < 1e-6


def test_a_mesh_edit_rebinds_the_curve(torus):
    ring_empties(torus, 4)
    obj = add_curve(samples=17)
    mesh = torus.data
    flat = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", flat)
    vertices = flat.reshape(-1, 3)
    vertices[:, 2] += 0.1 * np.cos(3 * np.arctan2(vertices[:, 1], vertices[:, 0]))   # a wavy edit
    mesh.vertices.foreach_set("co", vertices.ravel())
    mesh.update()
    bpy.context.view_layer.update()                          # the live link rebuilds now (background)
    surface = evaluated_surface(torus)
    _, gaps = surface.closest_points(curve_points(obj))
    assert gaps.max() < 1e-6
    _, control_gaps = surface.closest_points(stored_positions(obj))
    assert control_gaps.max() < 1e-6


def test_a_modifier_change_updates_the_curve(torus):
    ring_empties(torus, 4)
    obj = add_curve(samples=17)
    before = curve_points(obj).copy()
    torus.modifiers.new("Displace", 'DISPLACE').strength = 0.2
    bpy.context.view_layer.update()
    assert np.abs(curve_points(obj) - before).max() > 0.1
    _, gaps = evaluated_surface(torus).closest_points(curve_points(obj))
    assert gaps.max() < 1e-6


def test_undo_and_redo(torus, undo):
    ring_empties(torus, 4)
    bpy.ops.ed.undo_push(message="before")
    obj = add_curve(samples=9)
    name = obj.name
    with undo():
        bpy.ops.ed.undo()
        assert name not in bpy.data.objects
        bpy.ops.ed.redo()
    assert name in bpy.data.objects and bpy.data.objects[name].manifold_bezier.kind == 'MESH'


def test_save_and_reload_keep_the_curve_editable(torus, tmp_path):
    ring_empties(torus, 4)
    obj = add_curve(samples=9, offset=0.05)
    name, saved = obj.name, stored_positions(obj)
    path = os.path.join(tmp_path, "curve.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects[name]
    settings = obj.manifold_bezier
    assert settings.kind == 'MESH' and settings.geodesic == 'SHORTEST' and settings.offset == pytest.approx(0.05)
    assert np.abs(stored_positions(obj) - saved).max() < 1e-6
    assert all(c.triangle >= 0 for c in settings.controls)
    before = curve_points(obj).copy()
    settings.controls[2].co = (-1.0, -1.0, 0.0)
    assert settings.status == "" and np.abs(curve_points(obj) - before).max() > 0.1


def test_insert_and_delete_keep_the_chain_whole(torus):
    ring_empties(torus, 7)
    obj = add_curve(layout='C0', samples=9)
    before = curve_points(obj).copy()
    assert bpy.ops.mbezier.insert_control('EXEC_DEFAULT', True, index=4) == {'FINISHED'}
    assert len(obj.manifold_bezier.controls) == 10 and obj.manifold_bezier.status == ""
    assert len(curve_points(obj)) == 3 * 8 + 1
    assert np.abs(curve_points(obj)[:9] - before[:9]).max() < 1e-6          # the first segment is as it was
    assert bpy.ops.mbezier.delete_control('EXEC_DEFAULT', True, index=4) == {'FINISHED'}
    assert len(obj.manifold_bezier.controls) == 7
    obj.manifold_bezier.layout = 'SINGLE'
    assert bpy.ops.mbezier.delete_control('EXEC_DEFAULT', True, index=0) == {'FINISHED'}
    assert len(obj.manifold_bezier.controls) == 6


def test_draw_tool_logic_places_moves_and_deletes_points(torus):
    session = extension("operators.draw_tool").PickSession(torus, bpy.context.evaluated_depsgraph_get())
    down = Vector((0.0, 0.0, -1.0))
    assert session.press(Vector((1.0, 0.0, 2.0)), down) == 0
    assert np.abs(session.points[0] - (1.0, 0.0, 0.35)).max() < 0.02           # the top of the tube
    assert session.press(Vector((1.0, 0.0, 2.0)), down) == 0 and len(session.points) == 1   # grabbed
    assert session.press(Vector((0.0, 1.0, 2.0)), down) == 1
    assert session.press(Vector((0.0, 0.0, 2.0)), down) == -1                   # through the hole
    session.drag(1, Vector((-1.0, 0.0, 2.0)), down)
    assert np.abs(session.points[1] - (-1.0, 0.0, 0.35)).max() < 0.02
    session.press(Vector((0.0, -1.0, 2.0)), down)
    session.delete()
    assert len(session.points) == 2
    torus.location = (0.0, 0.0, 1.0)                                             # rays are in world space
    bpy.context.view_layer.update()
    assert np.abs(session.world_points()[0] - (session.points[0] + (0, 0, 1))).max() < 1e-9
    # the tool's Enter makes the curve through the picked points
    activate(torus)
    obj = add_curve(picked=[{"name": f"p{i}", "co": tuple(p)} for i, p in enumerate(session.points)], samples=9)
    assert np.abs(stored_positions(obj) - np.array(session.points)).max() < 1e-5


def test_overlay_shows_the_active_curves_control_points(torus):
    ring_empties(torus, 4)
    obj = add_curve(samples=9)
    torus.location = (0.0, 2.0, 0.0)
    bpy.context.view_layer.update()
    (line,) = extension("ui.overlay").overlay_polylines(bpy.context)
    assert np.abs(line - (stored_positions(obj) + (0, 2, 0))).max() < 1e-6
    # the toggle (in the panel's header and the preferences) hides them
    preferences = bpy.context.preferences.addons[sandbox.MODULE].preferences
    preferences.show_control_polygon = False
    try:
        assert extension("ui.overlay").overlay_polylines(bpy.context) == []
    finally:
        preferences.show_control_polygon = True


TUBE_RADIUS, TUBE_SIDES = 0.03, 8


def curve_with_tube(torus):
    """A curve on the torus, lifted by 0.05, and an open canal tube along it."""
    ring_empties(torus, 4)
    curve = add_curve(samples=17, offset=0.05)
    activate(curve)
    before = set(bpy.data.objects)
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL', along_curve=True, radius=TUBE_RADIUS,
                                       sides=TUBE_SIDES, caps=False) == {'FINISHED'}
    (tube,) = set(bpy.data.objects) - before
    return curve, tube


def tube_radius_error(tube, curve):
    """How far the tube's rings are from lying at its radius round the curve's points."""
    flat = np.empty(len(tube.data.vertices) * 3)
    tube.data.vertices.foreach_get("co", flat)
    rings = flat.reshape(-1, TUBE_SIDES, 3)
    spine = curve_points(curve) @ np.array(curve.matrix_world)[:3, :3].T + np.array(curve.matrix_world)[:3, 3]
    return np.abs(np.linalg.norm(rings - spine[:, None], axis=2) - TUBE_RADIUS).max()


def test_a_canal_tube_follows_a_curve_on_a_sculpt(torus):
    curve, tube = curve_with_tube(torus)
    assert tube_radius_error(tube, curve) < 1e-5
    torus.modifiers.new("Displace", 'DISPLACE').strength = 0.2                 # a sculpt-like change
    bpy.context.view_layer.update()                 # the curve rebuilds, and the tube along it
    assert tube_radius_error(tube, curve) < 1e-5


def test_a_tube_along_a_closed_curve_is_a_ring_without_caps(torus):
    ring_empties(torus, 6)
    loop = add_curve(layout='C1', cyclic=True, samples=9)
    activate(loop)
    before = set(bpy.data.objects)
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL', along_curve=True, radius=0.03,
                                       sides=8, caps=True) == {'FINISHED'}
    (tube,) = set(bpy.data.objects) - before
    rows = len(curve_points(loop)) + 1                     # the closing point repeats the first
    assert len(tube.data.vertices) == rows * 8 and len(tube.data.polygons) == (rows - 1) * 8


def test_picking_another_mesh_moves_the_curve_onto_it(torus):
    ring_empties(torus, 4)
    obj = add_curve(samples=9)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1.3)
    ball = bpy.context.active_object
    obj.manifold_bezier.mesh = ball
    assert obj.parent == ball and obj.manifold_bezier.status == ""
    _, gaps = evaluated_surface(ball).closest_points(curve_points(obj))
    assert gaps.max() < 1e-6
