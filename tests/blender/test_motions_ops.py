"""Rigid-body motions in the scene (issue 22 §1): key poses from selected objects or from an
object's keys, baked as location and quaternion keys with foreach_set, the pose trail, live
updates, undo and save/reload. The engine's poses (manifolds.motions, tested on its own in
tests/engine/test_motions.py) are the reference the baked F-curves are held to."""

import bpy
import mathutils
import numpy as np
import pytest

import manifolds as mf

#: F-curve keys are float32: values up to about 4 in size keep 4 · 6e-8 ≈ 2.4e-7.
FLOAT32 = 1e-6
GEOMETRIES = ('SCREW', 'PRODUCT', 'PROJECTION', 'CAYLEY')
EVALUATIONS = ('C1', 'INTERPOLATE', 'BEZIER')


def pose_objects(count=5, seed=3, scale=None):
    """Empties at random nearby poses, named Key.0, Key.1, … (their order is the names'), selected,
    and a fresh cube, the object to animate, active. Returns (cube, empties, poses (k, 4, 4))."""
    rng = np.random.default_rng(seed)
    se3 = mf.RigidMotions()
    base = np.broadcast_to(np.eye(4), (count, 4, 4))
    poses = se3.exp(base, se3.random_tangent(rng, base, 0.6))
    empties = []
    for i, pose in enumerate(poses):
        empty = bpy.data.objects.new(f"Key.{i}", None)
        bpy.context.collection.objects.link(empty)
        empty.matrix_world = mathutils.Matrix(pose.tolist())
        if scale is not None:
            empty.scale = scale
        empties.append(empty)
    bpy.ops.mesh.primitive_cube_add('EXEC_DEFAULT', True, size=0.3)      # with an undo push, as the UI does
    target = bpy.context.active_object
    for empty in empties:
        empty.select_set(True)
    bpy.context.view_layer.update()
    return target, empties, poses


def baked(obj):
    """(frames, motions (F, 4, 4), quaternion keys (F, 4)) read back from obj's F-curves."""
    from bl_ext.user_default.manifold_bezier.operators import fcurves
    frames, location = fcurves.read_keys(obj, "location", 3)
    rotation_frames, quaternion = fcurves.read_keys(obj, "rotation_quaternion", 4)
    assert np.array_equal(frames, rotation_frames)
    return frames, mf.RigidMotions().from_location_quaternion(location, quaternion), quaternion


def engine_motion(obj):
    """The engine's motion at the baked frames, from the settings stored on obj."""
    settings = obj.manifold_bezier_motion
    key_frames = np.array([c.frame for c in settings.controls])
    location = np.array([c.location[:] for c in settings.controls])
    rotation = np.array([c.rotation[:] for c in settings.controls])
    poses = mf.RigidMotions().from_location_quaternion(location, rotation)
    frames = baked(obj)[0]
    return frames, mf.motions.evaluate_motion(poses, key_frames, frames, settings.geometry, settings.evaluation)


@pytest.mark.parametrize("geometry", GEOMETRIES)
@pytest.mark.parametrize("evaluation", EVALUATIONS)
def test_baked_keys_reproduce_the_engine_and_stay_rigid(scene, geometry, evaluation):
    target, empties, poses = pose_objects()
    scene.frame_start, scene.frame_end = 1, 61
    assert bpy.ops.mbezier.bake_motion(geometry=geometry, evaluation=evaluation) == {'FINISHED'}
    frames, motion, quaternion = baked(target)
    assert np.array_equal(frames, np.arange(1.0, 62.0))              # every frame, one key each
    _, expected = engine_motion(target)
    assert np.abs(motion - expected).max() < FLOAT32
    rotations = motion[:, :3, :3]
    assert np.abs(np.swapaxes(rotations, 1, 2) @ rotations - np.eye(3)).max() < FLOAT32
    assert np.abs(np.linalg.det(rotations) - 1).max() < FLOAT32
    assert np.all(np.sum(quaternion[1:] * quaternion[:-1], axis=1) > 0)   # no sign flip between keys
    key_frames = np.array([c.frame for c in target.manifold_bezier_motion.controls])
    assert np.array_equal(key_frames, [1, 16, 31, 46, 61])
    at_keys = motion[np.searchsorted(frames, key_frames)]
    if evaluation == 'BEZIER':
        assert np.abs(at_keys[[0, -1]] - poses[[0, -1]]).max() < FLOAT32
    else:                                                               # through every key pose at its frame
        assert np.abs(at_keys - poses).max() < FLOAT32
    scene.frame_set(16)
    assert np.abs(np.array(target.matrix_world)[:3, 3] - motion[15, :3, 3]).max() < FLOAT32


def test_keyed_poses_are_hit_at_their_frames_without_flips(scene):
    """An object keyed in Euler rotation at uneven, fractional frames and turning through more than
    a half-turn: the smooth motion through its keys passes each key pose at its frame; the quaternion
    keys never flip sign although w changes sign along the way."""
    bpy.ops.mesh.primitive_cube_add(size=0.3)
    cube = bpy.context.active_object
    cube.rotation_mode = 'XYZ'
    keys = [(1.5, (0, 0, 0), (0, 0, 0)), (9, (1, 0.5, 0), (0.3, 0, 1.6)), (20.5, (2, 1.5, 0.5), (0.2, 0.4, 3.4)),
            (31, (3, 1, 1), (0, 0.6, 5.0))]
    for frame, location, rotation in keys:
        cube.location, cube.rotation_euler = location, rotation
        cube.keyframe_insert("location", frame=frame)
        cube.keyframe_insert("rotation_euler", frame=frame)
    expected = np.array([np.array(mathutils.Matrix.LocRotScale(mathutils.Vector(loc), mathutils.Euler(rot), None))
                         for _, loc, rot in keys])
    for evaluation in ('C1', 'INTERPOLATE'):
        assert bpy.ops.mbezier.bake_motion(source='KEYS', evaluation=evaluation) == {'FINISHED'}
        assert cube.rotation_mode == 'QUATERNION'
        from bl_ext.user_default.manifold_bezier.operators import fcurves
        assert fcurves.find(cube, "rotation_euler", 0) is None
        frames, motion, quaternion = baked(cube)
        assert np.array_equal(frames, np.union1d(np.arange(2.0, 32.0), [1.5, 20.5]))   # range 1–31
        at_keys = motion[np.searchsorted(frames, [k[0] for k in keys])]
        assert np.abs(at_keys - expected).max() < FLOAT32
        assert np.all(np.sum(quaternion[1:] * quaternion[:-1], axis=1) > 0)
        assert np.any(quaternion[:, 0] < 0)                         # past a half-turn: w ≥ 0 would flip
        _, engine = engine_motion(cube)
        assert np.abs(motion - engine).max() < FLOAT32


def test_moving_a_key_pose_rebakes_and_moves_the_trail(scene):
    target, empties, _ = pose_objects()
    assert bpy.ops.mbezier.bake_motion(trail_count=7) == {'FINISHED'}
    settings = target.manifold_bezier_motion
    trail = sorted(settings.trail.objects, key=lambda o: o.name)
    assert len(trail) == 7 and all(member.data == target.data for member in trail)
    frames, motion, _ = baked(target)
    expected_trail = mf.motions.evaluate_motion(*_stored(settings), np.linspace(1, 250, 7), 'SCREW', 'C1')
    assert np.abs(np.array([np.array(m.matrix_world) for m in trail]) - expected_trail).max() < FLOAT32
    empties[2].location.z += 1.0
    bpy.context.view_layer.update()                                  # the depsgraph handler re-bakes
    _, moved, _ = baked(target)
    assert abs(moved[np.searchsorted(frames, settings.controls[2].frame), 2, 3]
               - (motion[np.searchsorted(frames, settings.controls[2].frame), 2, 3] + 1.0)) < FLOAT32
    assert np.abs(moved - engine_motion(target)[1]).max() < FLOAT32
    assert trail[3].matrix_world.translation.z != pytest.approx(expected_trail[3, 2, 3], abs=1e-3)
    settings.trail_count = 3
    assert len(settings.trail.objects) == 3
    settings.geometry = 'CAYLEY'                                     # a setting re-bakes too
    assert np.abs(baked(target)[1] - engine_motion(target)[1]).max() < FLOAT32


def _stored(settings):
    key_frames = np.array([c.frame for c in settings.controls])
    location = np.array([c.location[:] for c in settings.controls])
    rotation = np.array([c.rotation[:] for c in settings.controls])
    return mf.RigidMotions().from_location_quaternion(location, rotation), key_frames


def test_scaled_key_poses_use_their_rotation_and_mirrors_are_refused(scene):
    target, empties, poses = pose_objects(scale=(2.0, 0.5, 1.0))
    assert bpy.ops.mbezier.bake_motion(evaluation='INTERPOLATE') == {'FINISHED'}
    frames, motion, _ = baked(target)
    key_frames = [c.frame for c in target.manifold_bezier_motion.controls]
    assert np.abs(motion[np.searchsorted(frames, key_frames)] - poses).max() < FLOAT32
    empties[1].scale = (-1.0, 1.0, 1.0)
    bpy.context.view_layer.update()
    assert "mirrored transform" in target.manifold_bezier_motion.status
    assert np.abs(baked(target)[1] - motion).max() == 0               # the last good keys stay


def test_errors_are_reported_and_change_nothing(scene):
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.active_object
    with pytest.raises(RuntimeError, match="select two or more objects as key poses"):
        bpy.ops.mbezier.bake_motion()
    with pytest.raises(RuntimeError, match="key it at two frames at least"):
        bpy.ops.mbezier.bake_motion(source='KEYS')
    target, empties, _ = pose_objects()
    with pytest.raises(RuntimeError, match="5 key poses need at least 5 frames"):
        bpy.ops.mbezier.bake_motion(use_frame_range=True, frame_start=1, frame_end=3)
    assert target.animation_data is None and target.manifold_bezier_motion.kind == 'NONE'
    target.parent = cube
    with pytest.raises(RuntimeError, match="has a parent"):
        bpy.ops.mbezier.bake_motion()
    assert cube.manifold_bezier_motion.kind == 'NONE'


def test_undo_redo_and_save_reload(scene, undo, tmp_path):
    target, empties, _ = pose_objects()
    name = target.name
    assert bpy.ops.mbezier.bake_motion('EXEC_DEFAULT', True, trail_count=4) == {'FINISHED'}
    with undo():
        bpy.ops.ed.undo()
        target = bpy.data.objects[name]
        assert target.manifold_bezier_motion.kind == 'NONE' and target.animation_data is None
        assert not any(o.name.startswith(f"{name} Pose") for o in bpy.data.objects)
        bpy.ops.ed.redo()
    target = bpy.data.objects[name]
    assert target.manifold_bezier_motion.kind == 'MOTION'
    before = baked(target)[1]
    path = str(tmp_path / "motion.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    target = bpy.data.objects[name]
    assert np.abs(baked(target)[1] - before).max() == 0
    settings = target.manifold_bezier_motion
    assert len(settings.controls) == 5 and all(c.source is not None for c in settings.controls)
    assert len(settings.trail.objects) == 4
    bpy.data.objects["Key.4"].location.x += 0.5                     # still live after reload
    bpy.context.view_layer.update()
    assert np.abs(baked(target)[1][-1, 0, 3] - before[-1, 0, 3] - 0.5) < FLOAT32


def test_the_motion_panel_draws_its_settings_and_poses(addon, scene):
    from test_plain_words import Layout
    target, empties, _ = pose_objects()
    panel = addon.ui.panels.VIEW3D_PT_manifold_bezier_motion
    assert not panel.poll(bpy.context)                              # not a baked motion yet
    assert bpy.ops.mbezier.bake_motion() == {'FINISHED'}
    target.manifold_bezier_motion.status = "a status to show"
    assert panel.poll(bpy.context)
    fake = type("Panel", (), {"layout": Layout()})()
    panel.draw(fake, bpy.context)
    drawn = fake.layout.drawn
    assert {"geometry", "evaluation", "frame_start", "frame_end", "trail_count"} <= set(drawn)
    assert "mbezier.update_motion" in drawn and "5 key poses, 5 following objects" in drawn
    assert [text for text in drawn if text.startswith("Key.")] == [e.name for e in empties]
    assert "a status to show" in " ".join(text for text in drawn if isinstance(text, str))


def test_a_trail_over_keys_at_fractional_frames(scene):
    """Keyed poses at 2.5 and 14.25: the range is 2–15, the trail spans the keys themselves."""
    bpy.ops.mesh.primitive_cube_add(size=0.3)
    cube = bpy.context.active_object
    cube.rotation_mode = 'QUATERNION'
    for frame, location in ((2.5, (0, 0, 0)), (8, (1, 1, 0)), (14.25, (2, 0, 1))):
        cube.location = location
        cube.keyframe_insert("location", frame=frame)
    assert bpy.ops.mbezier.bake_motion(source='KEYS', trail_count=3) == {'FINISHED'}
    settings = cube.manifold_bezier_motion
    assert (settings.frame_start, settings.frame_end) == (2, 15)
    trail = sorted(settings.trail.objects, key=lambda o: o.name)
    ends = np.array([m.matrix_world.translation[:] for m in (trail[0], trail[-1])])
    assert np.abs(ends - [(0, 0, 0), (2, 0, 1)]).max() < FLOAT32
    assert np.array_equal(baked(cube)[0], np.union1d(np.arange(3.0, 15.0), [2.5, 14.25]))
