"""An object's F-curves in and out as numpy arrays, on every supported Blender: 4.2 keeps them on
the action (action.fcurves), 4.4 and later in the channelbag of the object's action slot (and 5.0
dropped action.fcurves). Keys are written in bulk with foreach_set; no math here."""

import bpy
import numpy as np

LINEAR = 1          # the 'LINEAR' item of Keyframe.interpolation, for foreach_set


def _channelbag(obj):
    """The F-curves collection of the object's action (None when it has none yet)."""
    animation = obj.animation_data
    action = animation.action if animation is not None else None
    if action is None:
        return None
    if not hasattr(animation, "action_slot"):             # before 4.4: F-curves on the action
        return action.fcurves
    from bpy_extras import anim_utils
    slot = animation.action_slot
    bag = anim_utils.action_get_channelbag_for_slot(action, slot) if slot is not None else None
    return bag.fcurves if bag is not None else None


def find(obj, data_path, index):
    """The F-curve animating obj.<data_path>[index], or None."""
    fcurves = _channelbag(obj)
    return fcurves.find(data_path, index=index) if fcurves is not None else None


def key_frames(obj, data_paths):
    """Sorted frames (k,) at which any F-curve of `data_paths` has a keyframe."""
    fcurves = _channelbag(obj)
    frames = []
    for fcurve in fcurves or ():
        if fcurve.data_path in data_paths:
            co = np.empty(2 * len(fcurve.keyframe_points))
            fcurve.keyframe_points.foreach_get("co", co)
            frames.append(co[0::2])
    return np.unique(np.concatenate(frames)) if frames else np.empty(0)


def sample(obj, data_path, size, frames):
    """Values (F, size) of obj.<data_path> at `frames`: animated channels evaluated, the others
    at their current value."""
    current = np.array(getattr(obj, data_path)[:], dtype=np.float64)
    out = np.tile(current, (len(frames), 1))
    for index in range(size):
        fcurve = find(obj, data_path, index)
        if fcurve is not None:
            out[:, index] = [fcurve.evaluate(float(frame)) for frame in frames]
    return out


def remove(obj, data_paths):
    """Remove the F-curves animating any of `data_paths`."""
    fcurves = _channelbag(obj)
    for fcurve in [f for f in fcurves or () if f.data_path in data_paths]:
        fcurves.remove(fcurve)


def _new(obj, data_path, index, group):
    animation = obj.animation_data or obj.animation_data_create()
    if animation.action is None:
        animation.action = bpy.data.actions.new(f"{obj.name}Action")
    action = animation.action
    if hasattr(action, "fcurve_ensure_for_datablock"):        # 4.4+: makes the slot and channelbag
        ensure = action.fcurve_ensure_for_datablock
        if "group_name" in type(action).bl_rna.functions["fcurve_ensure_for_datablock"].parameters:
            return ensure(obj, data_path, index=index, group_name=group)        # 5.0+
        return ensure(obj, data_path, index=index)
    return action.fcurves.new(data_path, index=index, action_group=group)


def write(obj, data_path, frames, values, group):
    """Replace the keys of obj.<data_path>[i] by values[:, i] at `frames` (F,), linear between
    keys, one F-curve per channel filled with foreach_set."""
    frames = np.asarray(frames, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    remove(obj, {data_path})
    co = np.empty((len(frames), 2))
    co[:, 0] = frames
    for index in range(values.shape[1]):
        fcurve = _new(obj, data_path, index, group)
        points = fcurve.keyframe_points
        points.add(len(frames))
        co[:, 1] = values[:, index]
        points.foreach_set("co", co.ravel())
        points.foreach_set("interpolation", np.full(len(frames), LINEAR, dtype=np.int32))
        fcurve.update()


def read_keys(obj, data_path, size):
    """(frames (F,), values (F, size)) of the keys of obj.<data_path>, all channels keyed at the
    same frames (as `write` leaves them)."""
    columns, frames = [], None
    for index in range(size):
        fcurve = find(obj, data_path, index)
        co = np.empty(2 * len(fcurve.keyframe_points))
        fcurve.keyframe_points.foreach_get("co", co)
        frames = co[0::2]
        columns.append(co[1::2])
    return frames, np.stack(columns, axis=1)
