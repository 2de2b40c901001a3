"""Canal, ruled and developable surface objects inside Blender."""

import numpy as np
import pytest

import bpy
from scene_helpers import add_empties
import manifolds as mf
from manifolds import surfaces


def add_surface(**options):
    before = set(bpy.data.objects)
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, **options) == {'FINISHED'}
    (obj,) = set(bpy.data.objects) - before
    return obj


def vertices_of(obj):
    flat = np.empty(len(obj.data.vertices) * 3)
    obj.data.vertices.foreach_get("co", flat)
    return flat.reshape(-1, 3)


def test_canal_surface_from_default_points(scene):
    obj = add_surface(kind='CANAL', samples=20, sides=12, radius=0.25)
    mesh = obj.data
    assert len(mesh.vertices) == 20 * 12
    assert len(mesh.polygons) == 19 * 12 + 2          # quads and two caps
    assert mesh.uv_layers and all(p.use_smooth for p in mesh.polygons)
    settings = obj.manifold_bezier_surface
    centres = np.array([c.co[:] for c in settings.controls])
    scales = np.array([c.scale for c in settings.controls])
    expected, _, _ = surfaces.canal_surface(surfaces.canal_controls(centres, 0.25 * scales), 20, 12)
    assert np.abs(vertices_of(obj) - expected.reshape(-1, 3)).max() < 1e-5


def test_surface_follows_its_empties(scene):
    empties = add_empties([(0, 0, 0), (1, 1, 0), (2, 0, 1)], scales=[1.0, 2.0, 1.0])
    obj = add_surface(kind='CANAL', samples=10, sides=8, radius=0.2, caps=False)
    before = vertices_of(obj).copy()
    empties[1].location = (1, 3, 0)
    bpy.context.view_layer.update()
    after = vertices_of(obj)
    assert np.abs(after - before).max() > 0.5
    controls = surfaces.canal_controls([(0, 0, 0), (1, 3, 0), (2, 0, 1)], 0.2 * np.array([1.0, 2.0, 1.0]))
    expected, _, _ = surfaces.canal_surface(controls, 10, 8)
    assert np.abs(after - expected.reshape(-1, 3)).max() < 1e-5


def test_ruled_and_developable_surfaces_report_developability(scene):
    ruled = add_surface(kind='RULED', samples=16, ruling_points=3)
    assert len(ruled.data.vertices) == 16 * 3 and ruled.manifold_bezier_surface.developability > 1e-3
    developable = add_surface(kind='DEVELOPABLE', samples=16, ruling_points=2, tangent_start=0.0, tangent_end=0.5)
    assert developable.manifold_bezier_surface.developability < 1e-5


def test_settings_rebuild_and_bad_values_keep_the_last_surface(scene):
    obj = add_surface(kind='CANAL', samples=10, sides=6)
    obj.manifold_bezier_surface.sides = 9
    assert len(obj.data.vertices) == 10 * 9
    good = vertices_of(obj).copy()
    obj.manifold_bezier_surface.controls[1].co = obj.manifold_bezier_surface.controls[0].co
    obj.manifold_bezier_surface.controls[2].co = obj.manifold_bezier_surface.controls[0].co
    obj.manifold_bezier_surface.controls[3].co = obj.manifold_bezier_surface.controls[0].co
    assert "repeated spine points" in obj.manifold_bezier_surface.status
    assert np.array_equal(vertices_of(obj), good)


def test_errors_leave_the_scene_unchanged(scene):
    add_empties([(0, 0, 0)])
    with pytest.raises(RuntimeError, match="select at least two empties"):
        bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL')
    bpy.ops.object.select_all(action='DESELECT')
    add_empties([(0, 0, 0), (1, 0, 0)], scales=[1.0, 0.0])
    with pytest.raises(RuntimeError, match="radii > 0"):
        bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL')
    assert len(bpy.data.meshes) == 0


def test_undo_redo_and_save_reload(scene, undo, tmp_path):
    name = add_surface(kind='RULED', samples=8, ruling_points=2).name
    with undo():
        bpy.ops.ed.undo()
        assert name not in bpy.data.objects
        bpy.ops.ed.redo()
    assert name in bpy.data.objects
    path = str(tmp_path / "surface.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    settings = bpy.data.objects[name].manifold_bezier_surface
    assert settings.kind == 'RULED' and settings.samples == 8 and len(settings.controls) == 4
    settings.samples = 5
    assert len(bpy.data.objects[name].data.vertices) == 5 * 2


def test_surfaces_are_in_the_add_mesh_menu(addon):
    from bl_ext.user_default.manifold_bezier.operators import surfaces as surface_ops
    from bl_ext.user_default.manifold_bezier.ui import menus
    assert menus.draw_mesh_add_menu in bpy.types.VIEW3D_MT_mesh_add._dyn_ui_initialize()
    assert surface_ops.follow_sources in bpy.app.handlers.depsgraph_update_post


def test_tube_along_a_sphere_curve_follows_the_curve(scene):
    """The spine from another curve tool: a tube around a sphere Bézier curve, rebuilt when the
    curve is."""
    assert bpy.ops.mbezier.add_sphere_curve(samples=30) == {'FINISHED'}
    curve = bpy.context.active_object
    tube = add_surface(kind='CANAL', along_curve=True, sides=6, radius=0.05, caps=False)
    assert tube.manifold_bezier_surface.spine == curve
    assert len(tube.data.vertices) == 30 * 6
    curve.manifold_bezier.samples = 12
    bpy.context.view_layer.update()
    assert len(tube.data.vertices) == 12 * 6
    points = np.array([p.co.xyz[:] for p in curve.data.splines[0].points])
    expected = surfaces.canal_along(points, 0.05, 6)
    assert np.abs(vertices_of(tube) - expected.reshape(-1, 3)).max() < 1e-5


def test_along_curve_needs_an_active_curve(scene):
    with pytest.raises(RuntimeError, match="needs an active Curve object"):
        bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL', along_curve=True)


def test_tube_along_a_curve_on_a_sculpt_lies_on_the_sculpt(scene):
    """A curve on a mesh (a geodesic Bézier by the mesh engine, as the mesh curve tools will make
    it) gives a tube whose circles stay at the radius from the surface."""
    from manifolds.mesh import MeshSurface
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=1.0)
    sculpt = bpy.context.active_object
    mesh = sculpt.data
    positions = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", positions)
    mesh.calc_loop_triangles()
    triangles = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("vertices", triangles)
    surface = MeshSurface(positions.reshape(-1, 3), triangles=triangles.reshape(-1, 3))
    controls = surface.at_vertices(np.array([0, 20, 45, 60]))
    on_surface = surface.positions(mf.bezier(surface.geodesic, controls, np.linspace(0, 1, 40)))
    curve_data = bpy.data.curves.new("On sculpt", 'CURVE')
    spline = curve_data.splines.new('POLY')
    spline.points.add(len(on_surface) - 1)
    spline.points.foreach_set("co", np.hstack([on_surface, np.ones((40, 1))]).ravel())
    curve = bpy.data.objects.new("On sculpt", curve_data)
    bpy.context.collection.objects.link(curve)
    bpy.context.view_layer.objects.active = curve
    tube = add_surface(kind='CANAL', along_curve=True, sides=8, radius=0.02, caps=False)
    rings = vertices_of(tube).reshape(40, 8, 3)
    distance_to_curve = np.linalg.norm(rings - on_surface[:, None, :], axis=2)
    assert np.abs(distance_to_curve - 0.02).max() < 1e-5
    assert np.all(np.abs(np.linalg.norm(on_surface, axis=1) - 1.0) < 0.01)   # the spine is on the sculpt
