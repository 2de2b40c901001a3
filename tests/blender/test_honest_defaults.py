"""Issue 18 §3: correct results and honest defaults. Only the evaluations a geodesic can serve are
offered (operator, panel, preferences); Tangent Projection says when it applies and why it
failed; tube sizes scale with the mesh and the tube rests on the surface; the Add entries work
where they are offered; Along Active Curve follows a Bézier curve as Blender draws it; surfaces
default to one sheet and two points per ruling."""

import sys
from types import SimpleNamespace

import bpy
import numpy as np
import pytest
import sandbox
from mathutils.geometry import interpolate_bezier

from scene_helpers import add_empties, world_curve_points, world_surface
from test_mesh_curve_ops import activate, add_curve, curve_points, evaluated_surface, fails, ring_empties
from test_mesh_curve_ops import torus  # noqa: F401  (the fixture)


def extension(module):
    return sys.modules[f"{sandbox.MODULE}.{module}"]


class Recorder:
    """A stand-in for a UILayout that records what is drawn into it."""

    def __init__(self):
        self.drawn = []

    def row(self, **_):
        return self

    def prop_enum(self, owner, name, value):
        self.drawn.append(value)

    def operator(self, idname, **_):
        self.drawn.append(idname)
        return SimpleNamespace()

    def separator(self):
        pass


def offered_evaluations(owner, geodesic_name="geodesic", evaluation_name="evaluation"):
    layout = Recorder()
    extension("operators.mesh_curves").draw_evaluation(layout, owner, geodesic_name, evaluation_name)
    return layout.drawn


def test_interpolate_is_offered_only_with_a_geodesic_that_goes_on(torus):
    """Tangent Projection cannot go on past its end points (Aitken's parameters outside [0, 1]),
    so Interpolate is not offered with it: in the panel and the preferences, a switch to it turns
    Interpolate into Direct (and says so); asked for anyway, the operator says what to choose in
    one sentence. Shortest and Straightest go on, and serve it."""
    ring_empties(torus, 4)
    obj = add_curve(geodesic='SHORTEST', evaluation='INTERPOLATE', samples=13)
    settings = obj.manifold_bezier
    assert settings.evaluation == 'INTERPOLATE' and settings.status == ""
    assert offered_evaluations(settings) == ['DIRECT', 'SUBDIVISION', 'INTERPOLATE']
    straightest = SimpleNamespace(geodesic='STRAIGHTEST', evaluation='INTERPOLATE')
    assert offered_evaluations(straightest) == ['DIRECT', 'SUBDIVISION', 'INTERPOLATE']
    settings.geodesic = 'TANGENT_PROJECTION'
    assert settings.evaluation == 'DIRECT' and "Direct now" in settings.note
    assert offered_evaluations(settings) == ['DIRECT', 'SUBDIVISION']
    settings.geodesic = 'SHORTEST'
    assert settings.status == ""
    assert evaluated_surface(torus).closest_points(curve_points(obj))[1].max() < 1e-6
    preferences = bpy.context.preferences.addons[sandbox.MODULE].preferences
    preferences.default_geodesic, preferences.default_mesh_evaluation = 'SHORTEST', 'INTERPOLATE'
    preferences.default_geodesic = 'TANGENT_PROJECTION'
    try:
        assert preferences.default_mesh_evaluation == 'DIRECT'
        assert offered_evaluations(preferences, "default_geodesic", "default_mesh_evaluation") == ['DIRECT',
                                                                                                    'SUBDIVISION']
        ring_empties(torus, 4)
        assert add_curve(samples=9, geodesic='SHORTEST').manifold_bezier.evaluation == 'DIRECT'
    finally:
        preferences.default_geodesic, preferences.default_mesh_evaluation = 'SHORTEST', 'DIRECT'
    ring_empties(torus, 4)
    with pytest.raises(RuntimeError) as raised:
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, geodesic='TANGENT_PROJECTION', evaluation='INTERPOLATE')
    message = str(raised.value)
    assert "Interpolate needs a geodesic that goes on past its end points" in message and len(message) < 200


@pytest.mark.parametrize("geodesic, span", [('SHORTEST', 2 * np.pi), ('STRAIGHTEST', 1.2)])
def test_interpolate_passes_through_every_point(torus, geodesic, span):
    """Aitken's variant with both geodesics that go on past their ends; the straightest one on
    points a quarter of the ring apart (round the whole ring, Aitken's parameters up to ±3 send
    its walks into the shadow of the torus' saddle vertices, which it reports)."""
    ring_empties(torus, 4, span=span)
    obj = add_curve(geodesic=geodesic, evaluation='INTERPOLATE', samples=13)
    controls = np.array([c.co[:] for c in obj.manifold_bezier.controls])
    assert np.abs(curve_points(obj)[::4] - controls).max() < 1e-5
    ring_empties(torus, 4)
    with pytest.raises(RuntimeError, match="Interpolate needs"):
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, geodesic='TANGENT_PROJECTION', evaluation='INTERPOLATE')


def test_tangent_projection_says_when_it_applies_and_why_it_failed(scene):
    """Its description says it is for points close together; control points across a torus' hole
    are not (the step in the tangent plane lands over the hole), and the error says why and what
    to choose instead."""
    description = dict((item[0], item[2]) for item in extension("operators.mesh_curves").GEODESIC_ITEMS)
    assert "close" in description['TANGENT_PROJECTION'] and "Straightest or Shortest" in description['TANGENT_PROJECTION']
    bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16, major_radius=1.0, minor_radius=0.35)
    ring = bpy.context.active_object
    add_empties([(1.0, 0.0, 0.4), (-1.0, 0.0, 0.4)])          # on top of the tube, across the hole
    activate(ring)
    for name in ("Empty.000", "Empty.001"):
        bpy.data.objects[name].select_set(True)
    fails("Tangent Projection failed: the surface bends too much between neighbouring control points",
          geodesic='TANGENT_PROJECTION', samples=9)
    with pytest.raises(RuntimeError, match="choose Straightest or Shortest"):
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, geodesic='TANGENT_PROJECTION', samples=9)
    assert add_curve(geodesic='STRAIGHTEST', samples=9).manifold_bezier.status == ""


def test_tube_sizes_scale_with_the_mesh_and_rest_on_the_surface(scene):
    """On a sphere 70 units across, a new curve's tube is 0.4% of the mesh's size thick and lifted
    by its radius, so it rests on the surface; with the preference off it lies in it."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=1.0)
    big = bpy.context.active_object
    big.scale = (35.0, 35.0, 35.0)
    bpy.context.view_layer.update()
    add_empties([(36, 0, 0), (0, 36, 0), (0, 0, 36)])
    activate(big)
    for name in ("Empty.000", "Empty.001", "Empty.002"):
        bpy.data.objects[name].select_set(True)
    before = set(bpy.data.objects)
    assert bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, samples=17) == {'FINISHED'}
    (obj,) = set(bpy.data.objects) - before
    surface = world_surface(big)
    radius = obj.data.bevel_depth
    assert radius == pytest.approx(0.004 * surface.scale, rel=1e-6) and radius > 0.3
    assert obj.manifold_bezier.offset == pytest.approx(radius)
    gaps = surface.closest_points(world_curve_points(obj))[1]
    assert np.abs(gaps - radius).max() < 0.02 * radius                       # the tube touches the surface
    preferences = bpy.context.preferences.addons[sandbox.MODULE].preferences
    preferences.default_on_surface = False
    try:
        activate(big)
        for name in ("Empty.000", "Empty.001", "Empty.002"):
            bpy.data.objects[name].select_set(True)
        assert bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, samples=17) == {'FINISHED'}
        assert bpy.context.active_object.manifold_bezier.offset == 0.0
    finally:
        preferences.default_on_surface = True


def test_add_entries_are_offered_where_they_work(scene):
    """In Edit Mode, Blender's Add menus add to the edited object: the extension's entries are not
    there. Run in Edit Mode anyway (F3), the operators leave it first, as Blender's own do."""
    menus = extension("ui.menus")
    for draw in (menus.draw_curve_add_menu, menus.draw_mesh_add_menu):
        for mode, offered in (('EDIT_MESH', False), ('EDIT_CURVE', False), ('OBJECT', True)):
            menu = SimpleNamespace(layout=Recorder())
            draw(menu, SimpleNamespace(mode=mode))
            assert bool(menu.layout.drawn) == offered
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.active_object
    for add in (lambda: bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL', samples=8, sides=6),
                lambda: bpy.ops.mbezier.add_sphere_curve('EXEC_DEFAULT', True, samples=8)):
        activate(cube)
        bpy.ops.object.mode_set(mode='EDIT')
        assert add() == {'FINISHED'}
        assert cube.mode == 'OBJECT' and bpy.context.mode == 'OBJECT' and bpy.context.active_object != cube


def test_along_active_curve_follows_a_bezier_curve_as_blender_draws_it(scene):
    """An ordinary Bézier curve: the tube runs along the curve Blender draws (its resolution's
    points on each segment), not the straight line between its two knots."""
    bpy.ops.curve.primitive_bezier_curve_add(location=(1.0, 2.0, 0.0))
    spine = bpy.context.active_object
    spine.data.resolution_u = 10
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL', along_curve=True, radius=0.05, sides=6,
                                       caps=False) == {'FINISHED'}
    tube = bpy.context.active_object
    flat = np.empty(len(tube.data.vertices) * 3)
    tube.data.vertices.foreach_get("co", flat)
    centres = flat.reshape(-1, 6, 3).mean(axis=1)
    a, b = spine.data.splines[0].bezier_points
    drawn = np.array([p[:] for p in interpolate_bezier(a.co, a.handle_right, b.handle_left, b.co, 11)])
    drawn = drawn @ np.array(spine.matrix_world)[:3, :3].T + np.array(spine.matrix_world)[:3, 3]
    assert len(centres) == 11 and np.abs(centres - drawn).max() < 1e-5
    assert tube.manifold_bezier_surface.note == ""


def test_tangent_developable_is_one_sheet_and_rulings_have_two_points(scene):
    """The default tangent developable starts its rulings at the curve (s ≥ 0: one sheet, no fold at
    the cuspidal edge); ruled surfaces and developables have two vertices per straight ruling."""
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='DEVELOPABLE', samples=16) == {'FINISHED'}
    developable = bpy.context.active_object
    settings = developable.manifold_bezier_surface
    assert settings.s_min == 0.0 and settings.s_max > 0.0 and settings.sides == 2
    assert len(developable.data.vertices) == 16 * 2 and settings.developability < 1e-5
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='RULED', samples=16) == {'FINISHED'}
    ruled = bpy.context.active_object
    assert len(ruled.data.vertices) == 16 * 2 and ruled.manifold_bezier_surface.s_min == -0.5
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL', samples=16) == {'FINISHED'}
    assert len(bpy.context.active_object.data.vertices) == 16 * 32
