"""The sphere-curve operator and its stored settings, inside real Blender."""

import numpy as np
import pytest

import bpy
from scene_helpers import add_empties
import manifolds as mf
import sandbox

S2 = mf.Sphere(2)


def spline_points(obj):
    points = obj.data.splines[0].points
    flat = np.empty(len(points) * 4)
    points.foreach_get("co", flat)
    return flat.reshape(-1, 4)[:, :3]


def add_curve(**options):
    """Run the operator as the UI does (with an undo push); returns the new object."""
    before = set(bpy.data.objects)
    result = bpy.ops.mbezier.add_sphere_curve('EXEC_DEFAULT', True, **options)
    assert result == {'FINISHED'}
    (obj,) = set(bpy.data.objects) - before
    return obj


def test_default_points_give_a_curve_on_the_sphere(scene):
    obj = add_curve(samples=50, radius=2.5)
    points = spline_points(obj)
    assert points.shape == (50, 3)
    assert np.abs(np.linalg.norm(points, axis=1) - 2.5).max() < 1e-5  # float32 storage
    settings = obj.manifold_bezier
    assert settings.kind == 'SPHERE' and len(settings.controls) == 4 and settings.status == ""
    expected = 2.5 * mf.bezier(S2.geodesic, S2.from_directions(
        [c.co[:] for c in settings.controls]), np.linspace(0, 1, 50))
    assert np.abs(points - expected).max() < 1e-5


def test_selected_empties_are_the_control_points_in_name_order(scene):
    positions = [(0, 0, 3.0), (2.0, 0, 2.0), (0, 1.0, 0.2)]
    add_empties(positions, names=["C", "A", "B"])
    obj = add_curve(samples=20)
    ordered = S2.from_directions([positions[1], positions[2], positions[0]])
    points = spline_points(obj)
    assert np.abs(points[0] - ordered[0]).max() < 1e-6 and np.abs(points[-1] - ordered[-1]).max() < 1e-6
    assert np.abs(np.array([c.co[:] for c in obj.manifold_bezier.controls]) - ordered).max() < 1e-6


@pytest.mark.parametrize("segment", ['GEODESIC', 'TANGENT_PROJECTION', 'STEREOGRAPHIC'])
@pytest.mark.parametrize("evaluation", ['DIRECT', 'SUBDIVISION', 'INTERPOLATE'])
def test_every_option_matches_the_engine(scene, segment, evaluation):
    if (segment, evaluation) == ('TANGENT_PROJECTION', 'INTERPOLATE'):
        # f(x, v) = v + sqrt(1 − |v|²) x ends at |v| = 1, and Aitken extrapolates past it.
        with pytest.raises(RuntimeError, match="Aitken's algorithm evaluates Φ beyond its segment"):
            bpy.ops.mbezier.add_sphere_curve('EXEC_DEFAULT', True, segment=segment, evaluation=evaluation)
        return
    obj = add_curve(segment=segment, evaluation=evaluation, samples=33, depth=4)
    phi = {'GEODESIC': S2.geodesic, 'TANGENT_PROJECTION': S2.tangent_projection,
           'STEREOGRAPHIC': S2.stereographic_segment}[segment]
    controls = S2.from_directions([c.co[:] for c in obj.manifold_bezier.controls])
    t = np.linspace(0, 1, 33)
    expected = {'DIRECT': lambda: mf.bezier(phi, controls, t),
                'SUBDIVISION': lambda: mf.trace_by_subdivision(phi, controls, 4),
                'INTERPOLATE': lambda: mf.aitken(phi, controls, t)}[evaluation]()
    points = spline_points(obj)
    assert points.shape == expected.shape
    assert np.abs(points - expected).max() < 1e-5


def test_one_selected_empty_is_an_error_and_leaves_the_scene_unchanged(scene):
    add_empties([(1, 0, 0)])
    before = {o.name for o in bpy.data.objects}
    with pytest.raises(RuntimeError, match="select at least two empties"):
        bpy.ops.mbezier.add_sphere_curve('EXEC_DEFAULT', True)
    assert {o.name for o in bpy.data.objects} == before and len(bpy.data.curves) == 0


def test_empty_at_the_centre_is_an_error(scene):
    add_empties([(1, 0, 0), (0, 0, 0)])
    with pytest.raises(RuntimeError, match=r"control directions\[1\]: a zero vector has no direction"):
        bpy.ops.mbezier.add_sphere_curve('EXEC_DEFAULT', True)
    assert len(bpy.data.curves) == 0


def test_antipodal_empties_are_an_error(scene):
    add_empties([(0, 0, 1), (0, 0, -1)])
    with pytest.raises(RuntimeError, match="antipodal points"):
        bpy.ops.mbezier.add_sphere_curve('EXEC_DEFAULT', True)
    assert len(bpy.data.curves) == 0


def test_undo_and_redo(scene, undo):
    obj_name = add_curve().name
    with undo():
        bpy.ops.ed.undo()
        assert obj_name not in bpy.data.objects and len(bpy.data.curves) == 0
        bpy.ops.ed.redo()
    obj = bpy.data.objects[obj_name]
    assert obj.manifold_bezier.kind == 'SPHERE' and len(spline_points(obj)) == 64


def test_changing_settings_rebuilds_the_curve(scene):
    obj = add_curve(samples=64)
    obj.manifold_bezier.samples = 12
    assert len(spline_points(obj)) == 12
    obj.manifold_bezier.evaluation = 'SUBDIVISION'
    obj.manifold_bezier.depth = 3
    assert len(spline_points(obj)) == 9
    first = obj.manifold_bezier.controls[0]
    first.co = (0.0, -1.0, 0.5)
    assert np.abs(spline_points(obj)[0] - S2.from_directions([first.co[:]])[0]).max() < 1e-6


def test_a_bad_edit_keeps_the_last_good_curve_and_says_why(scene):
    obj = add_curve(samples=16)
    good = spline_points(obj).copy()
    obj.manifold_bezier.controls[1].co = (0.0, 0.0, 0.0)
    assert "zero vector" in obj.manifold_bezier.status
    assert np.array_equal(spline_points(obj), good)
    obj.manifold_bezier.controls[1].co = (0.5, 0.2, 0.95)
    assert obj.manifold_bezier.status == ""


def test_save_and_reload_keeps_the_curve_editable(scene, tmp_path):
    obj = add_curve(samples=24, segment='STEREOGRAPHIC')
    controls = [c.co[:] for c in obj.manifold_bezier.controls]
    path = str(tmp_path / "sphere_curve.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    assert "Sphere Bézier" not in bpy.data.objects
    bpy.ops.wm.open_mainfile(filepath=path)
    obj = bpy.data.objects["Sphere Bézier"]
    settings = obj.manifold_bezier
    assert settings.kind == 'SPHERE' and settings.segment == 'STEREOGRAPHIC' and settings.samples == 24
    assert np.allclose([c.co[:] for c in settings.controls], controls)
    settings.samples = 7
    assert len(spline_points(obj)) == 7


def test_preferences_give_the_defaults_of_unset_options(scene, addon):
    preferences = bpy.context.preferences.addons[sandbox.MODULE].preferences
    preferences.default_samples = 17
    preferences.default_segment = 'TANGENT_PROJECTION'
    try:
        bpy.ops.mbezier.add_sphere_curve()
        obj = bpy.context.active_object
        assert len(spline_points(obj)) == 17 and obj.manifold_bezier.segment == 'TANGENT_PROJECTION'
        obj = add_curve(samples=5)
        assert len(spline_points(obj)) == 5
    finally:
        preferences.property_unset("default_samples")
        preferences.property_unset("default_segment")


def test_rebuild_operator(scene):
    obj = add_curve(samples=10)
    obj.data.splines.clear()
    assert bpy.ops.mbezier.rebuild_curve() == {'FINISHED'}
    assert len(spline_points(obj)) == 10


def test_operator_is_in_the_add_curve_menu_and_panels_are_registered(addon):
    from bl_ext.user_default.manifold_bezier.ui import menus
    assert menus.draw_curve_add_menu in bpy.types.VIEW3D_MT_curve_add._dyn_ui_initialize()
    assert hasattr(bpy.types, "VIEW3D_PT_manifold_bezier")
    assert hasattr(bpy.types, "VIEW3D_PT_manifold_bezier_controls")
