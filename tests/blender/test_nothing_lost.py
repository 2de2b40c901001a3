"""Issue 18 §4: nothing stale, nothing lost. Blender's own operators (Convert, Delete, Join,
Duplicate Linked) leave curves in a clear state; worker results reach the curve they were made
for, by identity, and only while they are its newest state; edits by hand are not overwritten;
values read from a file are checked like values typed in the panel."""

import os

import bmesh
import bpy
import numpy as np
import pytest

from test_live_updates import in_worker  # noqa: F401  (the fixture)
from test_mesh_curve_ops import activate, add_curve, curve_points, evaluated_surface, ring_empties
from test_mesh_curve_ops import torus  # noqa: F401  (the fixture)


def select_only(objects, active):
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    bpy.context.view_layer.objects.active = active


def ring_curve(torus, **options):
    ring_empties(torus, 4)
    options.setdefault("samples", 9)
    return add_curve(**options)


@pytest.mark.parametrize("target", [t for t in ('MESH', 'GPENCIL', 'GREASEPENCIL')
                                    if t in bpy.ops.object.convert.get_rna_type().properties['target'].enum_items])
def test_a_converted_curve_is_no_longer_live(torus, target):
    """Object > Convert (to a mesh, or to Grease Pencil): the object is no longer a live curve, and
    later changes of the mesh leave it alone."""
    curve = ring_curve(torus)
    select_only([curve], curve)
    assert bpy.ops.object.convert(target=target) == {'FINISHED'}
    bpy.context.view_layer.update()
    converted = bpy.context.active_object
    assert converted.type != 'CURVE' and converted.manifold_bezier.kind == 'NONE'
    shape = converted.data.copy()
    torus.modifiers.new("Displace", 'DISPLACE').strength = 0.2
    bpy.context.view_layer.update()
    assert converted.manifold_bezier.kind == 'NONE' and converted.manifold_bezier.status == ""
    assert type(converted.data) is type(shape)


def test_a_surface_converted_to_a_curve_no_longer_follows_its_empties(scene):
    from scene_helpers import add_empties
    empties = add_empties([(0, 0, 0), (1, 1, 0), (2, 0, 1)])
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='RULED', samples=8, sides=2) == {'FINISHED'}
    surface = bpy.context.active_object
    select_only([surface], surface)
    assert bpy.ops.object.convert(target='CURVE') == {'FINISHED'}
    bpy.context.view_layer.update()
    assert surface.type == 'CURVE' and surface.manifold_bezier_surface.kind == 'NONE'
    splines = len(surface.data.splines)
    empties[1].location = (1, 3, 0)
    bpy.context.view_layer.update()
    assert len(surface.data.splines) == splines


def test_a_result_goes_to_its_own_curve_not_to_a_new_one_of_that_name(torus, in_worker):
    """A curve deleted while its update runs, and a new one of the same name on the same mesh:
    the new curve does not receive the old one's result."""
    curve = ring_curve(torus)
    name = curve.name
    curve.manifold_bezier.samples = 17                       # an update in the worker
    assert in_worker.WORKER.wait(60)
    bpy.data.objects.remove(curve)
    ring_empties(torus, 4)
    fresh = add_curve(samples=9)
    assert fresh.name == name
    in_worker.apply_finished()
    assert len(curve_points(fresh)) == 9 and fresh.manifold_bezier.status == ""


def test_a_curve_renamed_during_its_update_receives_it(torus, in_worker):
    curve = ring_curve(torus)
    curve.manifold_bezier.samples = 17
    assert in_worker.WORKER.wait(60)
    curve.name = "Renamed meanwhile"
    in_worker.apply_finished()
    assert len(curve_points(curve)) == 17 and curve.manifold_bezier.status == ""


def test_a_mesh_that_loses_its_faces_during_an_update_keeps_the_error(torus, in_worker):
    """The update under way is stale once the mesh has no faces: the error stays, and the last
    good curve with it."""
    curve = ring_curve(torus)
    curve.manifold_bezier.samples = 17
    assert in_worker.WORKER.wait(60)
    bm = bmesh.new()
    bm.from_mesh(torus.data)
    bmesh.ops.delete(bm, geom=list(bm.faces), context='FACES_ONLY')
    bm.to_mesh(torus.data)
    bm.free()
    torus.data.update()
    bpy.context.view_layer.update()
    in_worker.apply_finished()
    assert "no faces" in curve.manifold_bezier.status and len(curve_points(curve)) == 9


def test_a_mesh_deleted_during_an_update_is_gone(torus, in_worker):
    curve = ring_curve(torus)
    curve.manifold_bezier.samples = 17
    assert in_worker.WORKER.wait(60)
    select_only([torus], torus)
    bpy.ops.object.delete()
    bpy.context.view_layer.update()
    in_worker.apply_finished()
    assert "is gone" in curve.manifold_bezier.status and len(curve_points(curve)) == 9


@pytest.mark.parametrize("how", ["delete", "join"])
def test_a_deleted_or_joined_mesh_is_let_go_of(torus, how, undo):
    """A mesh deleted with X, or joined into another, lives on outside the scene only through the
    curve: the curve says it is gone, lets go of it and stays where it was; undo brings it all
    back."""
    curve = ring_curve(torus)
    before = np.array(curve.matrix_world) @ np.c_[curve_points(curve), np.ones(9)].T
    bpy.ops.ed.undo_push(message="curve made")
    if how == "delete":
        select_only([torus], torus)
        bpy.ops.object.delete()
    else:
        bpy.ops.mesh.primitive_cube_add(location=(5, 0, 0))
        cube = bpy.context.active_object
        select_only([cube, torus], cube)
        bpy.ops.object.join()
    bpy.context.view_layer.update()
    settings = curve.manifold_bezier
    assert "is gone" in settings.status and settings.mesh is None and curve.parent is None
    assert np.abs(np.array(curve.matrix_world) @ np.c_[curve_points(curve), np.ones(9)].T - before).max() < 1e-6
    assert "Torus" not in {o.name for o in bpy.data.objects if o.users}             # nothing holds it
    name = curve.name
    with undo():
        bpy.ops.ed.undo()
    curve = bpy.data.objects[name]
    assert curve.manifold_bezier.mesh is not None and curve.parent == curve.manifold_bezier.mesh


def test_control_edits_after_the_mesh_was_removed_report_it(torus):
    curve = ring_curve(torus, layout='C0', degree=1)
    bpy.data.objects.remove(torus)
    activate(curve)
    for operator in (bpy.ops.mbezier.insert_control, bpy.ops.mbezier.delete_control):
        with pytest.raises(RuntimeError, match="mesh is gone") as raised:
            operator('EXEC_DEFAULT', True, index=0)
        assert "Traceback" not in str(raised.value)
    assert len(curve.manifold_bezier.controls) == 4


def test_a_linked_duplicate_gets_its_own_curve_data(torus):
    """Alt+D shares the Curve datablock; the duplicate is given its own, so each curve keeps the
    shape its own settings make."""
    curve = ring_curve(torus)
    select_only([curve], curve)
    bpy.ops.object.duplicate(linked=True)
    twin = bpy.context.active_object
    bpy.context.view_layer.update()
    assert twin != curve and twin.data != curve.data and twin.data.users == 1
    twin.manifold_bezier.samples = 5
    assert len(curve_points(twin)) == 5 and len(curve_points(curve)) == 9


def test_edits_by_hand_and_joined_splines_are_kept_and_said(torus):
    """A curve point moved by hand, or another curve joined in: the next change of the mesh
    leaves the curve as it is and says why; Rebuild Curve puts it back on the mesh."""
    curve = ring_curve(torus)
    curve.data.splines[0].points[4].co = (0.0, 0.0, 3.0, 1.0)
    torus.modifiers.new("Displace", 'DISPLACE').strength = 0.2
    bpy.context.view_layer.update()
    assert "by hand" in curve.manifold_bezier.status
    assert tuple(curve.data.splines[0].points[4].co) == (0.0, 0.0, 3.0, 1.0)
    activate(curve)
    assert bpy.ops.mbezier.rebuild_curve() == {'FINISHED'}
    assert curve.manifold_bezier.status == ""
    assert evaluated_surface(torus).closest_points(curve_points(curve))[1].max() < 1e-6
    data = bpy.data.curves.new("Plain", 'CURVE')
    data.splines.new('POLY').points.add(2)
    plain = bpy.data.objects.new("Plain", data)
    bpy.context.collection.objects.link(plain)
    select_only([curve, plain], curve)
    assert bpy.ops.object.join() == {'FINISHED'}
    torus.modifiers["Displace"].strength = 0.3
    bpy.context.view_layer.update()
    assert "joined" in curve.manifold_bezier.status and len(curve.data.splines) == 2


def test_values_from_a_file_are_checked_as_typed_values_are(torus, tmp_path):
    """A file with a subdivision depth of 24, 2³¹ − 1 samples, a NaN offset, a curve saved in the
    middle of an update and one pairing Interpolate with Tangent Projection: each value falls back to its
    default (the pair to Direct), says so in the note, and the curves update (at once, not for
    minutes)."""
    deep = ring_curve(torus, evaluation='SUBDIVISION', depth=3)
    dense = ring_curve(torus)
    deep.manifold_bezier["depth"] = 24
    dense.manifold_bezier["samples"] = 2 ** 31 - 1
    dense.manifold_bezier["offset"] = float("nan")
    dense.manifold_bezier["building"] = 1
    paired = ring_curve(torus, geodesic='SHORTEST', evaluation='INTERPOLATE')
    paired.manifold_bezier["geodesic"] = 2                   # Tangent Projection, which cannot serve it
    names = deep.name, dense.name, paired.name
    path = os.path.join(tmp_path, "bad values.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    deep, dense, paired = (bpy.data.objects[name] for name in names)
    assert not dense.manifold_bezier.building and "saved in the middle" in dense.manifold_bezier.note
    bpy.data.objects["Torus"].modifiers.new("Displace", 'DISPLACE').strength = 0.1
    bpy.context.view_layer.update()
    assert deep.manifold_bezier.depth == 6 and "Subdivision Depth was 24" in deep.manifold_bezier.note
    assert len(curve_points(deep)) == 2 ** 6 + 1 and deep.manifold_bezier.status == ""
    settings = dense.manifold_bezier
    assert settings.samples == 64 and settings.offset == 0.0 and settings.status == ""
    assert "Samples was 2147483647" in settings.note and "Normal Offset was nan" in settings.note
    assert len(curve_points(dense)) == 64 and np.all(np.isfinite(curve_points(dense)))
    settings = paired.manifold_bezier
    assert settings.geodesic == 'TANGENT_PROJECTION' and settings.evaluation == 'DIRECT'
    assert "Interpolate needs a geodesic that goes on past its end points" in settings.note


def test_surface_and_sphere_curve_values_from_a_file_are_checked(scene, tmp_path):
    assert bpy.ops.mbezier.add_surface('EXEC_DEFAULT', True, kind='CANAL', samples=10, sides=6) == {'FINISHED'}
    surface = bpy.context.active_object
    assert bpy.ops.mbezier.add_sphere_curve('EXEC_DEFAULT', True, samples=10) == {'FINISHED'}
    sphere_curve = bpy.context.active_object
    surface.manifold_bezier_surface["sides"] = 2 ** 31 - 1
    sphere_curve.manifold_bezier["radius"] = float("inf")
    names = surface.name, sphere_curve.name
    path = os.path.join(tmp_path, "surface.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    surface, sphere_curve = (bpy.data.objects[name] for name in names)
    surface.manifold_bezier_surface.samples = 12
    settings = surface.manifold_bezier_surface
    assert settings.sides == 32 and "Sides was 2147483647" in settings.note and settings.status == ""
    assert len(surface.data.vertices) == 12 * 32
    sphere_curve.manifold_bezier.samples = 12
    assert sphere_curve.manifold_bezier.radius == 1.0 and "Radius was inf" in sphere_curve.manifold_bezier.note
    assert np.abs(np.linalg.norm(curve_points(sphere_curve), axis=1) - 1.0).max() < 1e-6
