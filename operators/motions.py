"""Rigid-body motion through key poses baked onto an object (Fig. 2, Examples 16 and 17).

Control poses are the selected objects in name order (their world location and rotation, live:
moving one re-bakes), or an object's own keyed poses (read once, at their frames). The motion is
evaluated by manifolds.motions and written as location and quaternion keys at every frame of the
range, plus an optional pose trail: linked duplicates of the object at N evenly spaced frames."""

import bpy
import mathutils
import numpy as np
from bpy.props import BoolProperty, EnumProperty, IntProperty

from .. import manifolds
from ..manifolds import motions
from . import fcurves
from .blender_io import follower

SE3 = manifolds.RigidMotions()

SOURCE_ITEMS = (
    ('OBJECTS', "Selected Objects", "The other selected objects, in the order of their names, are the key poses; "
                                    "moving one updates the motion"),
    ('KEYS', "Keyed Poses", "The active object's own location and rotation keys are the key poses, at their "
                            "frames (read once; the bake replaces those keys)"),
)
GEOMETRY_ITEMS = (
    ('SCREW', "Screw", "The group's exp and log: each step turns and slides together along a screw motion"),
    ('PRODUCT', "Rotation × Translation", "SO(3) × R³: the rotation by the shortest turn, the position on "
                                          "straight lines, apart"),
    ('PROJECTION', "Closest Point", "Example 16: the curve of the 4×4 matrices projected to the closest "
                                    "rigid motion"),
    ('CAYLEY', "Cayley", "Example 17: Cayley's rational map for the rotation, straight lines for the position"),
)
EVALUATION_ITEMS = (
    ('C1', "Smooth Through Keys", "A chain of cubic segments through every key pose at its frame, with "
                                  "continuous velocity"),
    ('INTERPOLATE', "Interpolate", "One curve through every key pose at its frame (Aitken's algorithm); "
                                   "swings more with many keys"),
    ('BEZIER', "Bézier", "One Bézier curve with the key poses as control points: through the first and "
                         "last only"),
)
KEYED_PATHS = {"location", "rotation_quaternion", "rotation_euler", "rotation_axis_angle"}
TRAIL_COLOR = (0.3, 0.6, 1.0, 1.0)


# -- reading poses ------------------------------------------------------------------------------
def world_motions(objects):
    """(k, 4, 4) rigid motions of objects' world matrices: their scale and shear are split off
    (RigidMotions.split_affine; a mirrored object is refused)."""
    matrices = np.array([np.array(obj.matrix_world) for obj in objects], dtype=np.float64).reshape(-1, 4, 4)
    return SE3.split_affine(matrices, "key poses (" + ", ".join(obj.name for obj in objects) + ")")[0]


def _rotations(obj, frames):
    """(F, 3, 3) rotation matrices of obj's keyed rotation channel at frames, by its rotation mode."""
    mode = obj.rotation_mode
    if mode == 'QUATERNION':
        return manifolds.from_quaternions(fcurves.sample(obj, "rotation_quaternion", 4, frames))
    if mode == 'AXIS_ANGLE':
        values = fcurves.sample(obj, "rotation_axis_angle", 4, frames)
        return np.array([np.array(mathutils.Matrix.Rotation(a, 3, mathutils.Vector(axis))) for a, *axis in values])
    values = fcurves.sample(obj, "rotation_euler", 3, frames)
    return np.array([np.array(mathutils.Euler(angles, mode).to_matrix()) for angles in values])


def keyed_poses(obj):
    """(key frames (k,), poses (k, 4, 4)) of obj's location and rotation keys, in its own
    (parent) space: the channels as they stand at each frame any of them is keyed."""
    frames = fcurves.key_frames(obj, KEYED_PATHS)
    if len(frames) < 2:
        raise manifolds.ManifoldError(f"{obj.name} has {len(frames)} frame(s) with location or rotation keys: "
                                      "key it at two frames at least")
    poses = np.zeros((len(frames), 4, 4))
    poses[:, 3, 3] = 1.0
    poses[:, :3, :3] = _rotations(obj, frames)
    poses[:, :3, 3] = fcurves.sample(obj, "location", 3, frames)
    return frames, SE3.check(poses, f"keyed poses of {obj.name}")


def store_poses(settings, poses, frames, sources=None):
    """Fill the settings' control poses (location, quaternion, frame, followed object)."""
    location, quaternion = SE3.to_location_quaternion(poses)
    settings.controls.clear()
    for i in range(len(poses)):
        control = settings.controls.add()
        control.location, control.rotation, control.frame = location[i], quaternion[i], frames[i]
        control.source = sources[i] if sources else None


def stored_poses(settings):
    """(frames (k,), poses (k, 4, 4)) from the settings, refreshed from followed objects."""
    followed = [c for c in settings.controls if c.source is not None]
    if followed:
        moved = world_motions([c.source for c in followed])
        location, quaternion = SE3.to_location_quaternion(moved, continuous=False)
        for control, loc, rot in zip(followed, location, quaternion):
            control.location, control.rotation = loc, rot
    location = np.array([c.location[:] for c in settings.controls], dtype=np.float64).reshape(-1, 3)
    rotation = np.array([c.rotation[:] for c in settings.controls], dtype=np.float64).reshape(-1, 4)
    frames = np.array([c.frame for c in settings.controls], dtype=np.float64)
    return frames, SE3.from_location_quaternion(location, rotation)


def spread_frames(count, start, end):
    """Key frames of `count` selected objects: whole frames spread evenly over [start, end]."""
    if end - start < count - 1:
        raise manifolds.ManifoldError(f"frame range {start}–{end}: {count} key poses need at least {count} frames")
    return np.round(np.linspace(start, end, count))


# -- baking -------------------------------------------------------------------------------------
def bake_frames(settings, key_frames):
    """The frames keyed by the bake: every whole frame of the range that the key poses span, and
    the key frames in the range (fractional ones too, so every key pose is keyed)."""
    start, end = settings.frame_start, settings.frame_end
    if not (np.floor(key_frames[0]) <= start < end <= np.ceil(key_frames[-1])):
        raise manifolds.ManifoldError(f"frame range {start}–{end}: must lie within the key poses' frames "
                                      f"{key_frames[0]:g}–{key_frames[-1]:g} and hold two frames at least")
    whole = np.arange(max(start, np.ceil(key_frames[0])), min(end, np.floor(key_frames[-1])) + 1.0)
    return np.union1d(whole, key_frames[(key_frames >= start) & (key_frames <= end)])


def evaluate(settings):
    """(frames (F,), motions (F, 4, 4)) of the baked motion, from the stored settings."""
    if settings.source == 'OBJECTS':
        for control, frame in zip(settings.controls, spread_frames(len(settings.controls), settings.frame_start,
                                                                  settings.frame_end)):
            control.frame = frame
    key_frames, poses = stored_poses(settings)
    frames = bake_frames(settings, key_frames)
    return frames, motions.evaluate_motion(poses, key_frames, frames, settings.geometry, settings.evaluation)


def rebake(obj):
    """Re-evaluate and re-write the motion and pose trail of `obj` from its settings; returns an
    error text (kept in settings.status) or "". On failure the last good keys stay."""
    settings = obj.manifold_bezier_motion
    if settings.kind == 'NONE' or settings.building:
        return ""
    settings.building = True
    try:
        frames, baked = evaluate(settings)
        trail = trail_motions(settings) if settings.trail_count else np.zeros((0, 4, 4))
    except manifolds.ManifoldError as error:
        settings.status = str(error)
        return settings.status
    finally:
        settings.building = False
    write_motion(obj, frames, baked)
    write_trail(obj, trail)
    settings.status = ""
    return ""


def write_motion(obj, frames, baked):
    """Location and quaternion keys at `frames`, signs continuous (no flips between keys)."""
    location, quaternion = SE3.to_location_quaternion(baked)
    obj.rotation_mode = 'QUATERNION'
    fcurves.remove(obj, KEYED_PATHS - {"location", "rotation_quaternion"})
    fcurves.write(obj, "location", frames, location, "Object Transforms")
    fcurves.write(obj, "rotation_quaternion", frames, quaternion, "Object Transforms")


def trail_motions(settings):
    """The motion at trail_count frames spread evenly over the baked range, ends included."""
    key_frames, poses = stored_poses(settings)
    bake_frames(settings, key_frames)                      # the same range checks
    frames = np.linspace(max(settings.frame_start, key_frames[0]), min(settings.frame_end, key_frames[-1]),
                         settings.trail_count)
    return motions.evaluate_motion(poses, key_frames, frames, settings.geometry, settings.evaluation)


def write_trail(obj, trail):
    """Linked duplicates of obj at the trail's motions (with obj's scale), in a collection of
    their own; extra ones removed, none left when the trail is empty."""
    settings = obj.manifold_bezier_motion
    collection = settings.trail
    if collection is None and not len(trail):
        return
    if collection is None:
        collection = bpy.data.collections.new(f"{obj.name} Pose Trail")
        (obj.users_collection[0] if obj.users_collection else bpy.context.scene.collection).children.link(collection)
        settings.trail = collection
    members = sorted(collection.objects, key=lambda member: member.name)
    for extra in members[len(trail):]:
        bpy.data.objects.remove(extra)
    members = members[:len(trail)]
    while len(members) < len(trail):
        member = bpy.data.objects.new(f"{obj.name} Pose {len(members):03d}", obj.data)
        collection.objects.link(member)
        member.hide_select = True
        members.append(member)
    stretch = np.diag(list(obj.scale) + [1.0])
    for member, motion in zip(members, trail):
        if obj.type == 'EMPTY':
            member.empty_display_type, member.empty_display_size = obj.empty_display_type, obj.empty_display_size
        member.matrix_world = mathutils.Matrix((motion @ stretch).tolist())


# -- operators ----------------------------------------------------------------------------------
class MBEZIER_OT_bake_motion(bpy.types.Operator):
    bl_idname = "mbezier.bake_motion"
    bl_label = "Bake Rigid Motion"
    bl_description = ("Animate the active object through key poses along a rigid-body motion in SE(3): the other "
                      "selected objects (name order) or its own keyed poses, as location and quaternion keys at "
                      "every frame")
    bl_options = {'REGISTER', 'UNDO'}

    source: EnumProperty(name="Key Poses", items=SOURCE_ITEMS, default='OBJECTS',
                         description="Where the key poses come from")
    geometry: EnumProperty(name="Geometry", items=GEOMETRY_ITEMS, default='SCREW',
                           description="How the motion goes from pose to pose")
    evaluation: EnumProperty(name="Curve", items=EVALUATION_ITEMS, default='C1',
                             description="Which curve through the key poses")
    use_frame_range: BoolProperty(name="Custom Frame Range", default=False,
                                  description="Bake over the frames below instead of the scene's frame range "
                                              "(selected objects) or the keys' span (keyed poses)")
    frame_start: IntProperty(name="Start", default=1, description="First frame keyed")
    frame_end: IntProperty(name="End", default=250, description="Last frame keyed")
    trail_count: IntProperty(name="Pose Trail", default=0, min=0, soft_max=64, max=1000,
                             description="Copies of the object along the motion (0: none)")

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and context.active_object is not None

    def execute(self, context):
        target = context.active_object
        if target.parent is not None:
            self.report({'ERROR'}, f"{target.name} has a parent: bake onto an object without one (Clear Parent "
                                   "and Keep Transform)")
            return {'CANCELLED'}
        try:
            if self.source == 'OBJECTS':
                sources = sorted((o for o in context.selected_objects if o != target), key=lambda o: o.name)
                if len(sources) < 2:
                    raise manifolds.ManifoldError("select two or more objects as key poses, and make the object to "
                                                  "animate active")
                poses, key_frames = world_motions(sources), None
                start, end = context.scene.frame_start, context.scene.frame_end
            else:
                sources = None
                key_frames, poses = keyed_poses(target)
                start, end = int(np.floor(key_frames[0])), int(np.ceil(key_frames[-1]))
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        if self.use_frame_range:
            start, end = self.frame_start, self.frame_end
        settings = target.manifold_bezier_motion
        settings.building = True
        try:
            for option in ("source", "geometry", "evaluation", "trail_count"):
                setattr(settings, option, getattr(self, option))
            settings.frame_start, settings.frame_end = start, end
            store_poses(settings, poses, key_frames if key_frames is not None else np.zeros(len(poses)), sources)
            settings.kind = 'MOTION'
        finally:
            settings.building = False
        error = rebake(target)
        if error:
            settings.kind = 'NONE'
            self.report({'ERROR'}, error)
            return {'CANCELLED'}
        return {'FINISHED'}


class MBEZIER_OT_update_motion(bpy.types.Operator):
    bl_idname = "mbezier.update_motion"
    bl_label = "Update Motion"
    bl_description = "Bake the active object's motion again from its key poses and settings"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.manifold_bezier_motion.kind != 'NONE'

    def execute(self, context):
        error = rebake(context.active_object)
        if error:
            self.report({'ERROR'}, error)
            return {'CANCELLED'}
        return {'FINISHED'}


classes = (MBEZIER_OT_bake_motion, MBEZIER_OT_update_motion)


#: Re-bake the motions whose key-pose objects moved (a depsgraph handler).
follow_poses = follower("manifold_bezier_motion", rebake)
