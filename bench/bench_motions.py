"""Baking a rigid-body motion: 10,000 frames of a C¹ motion through 20 key poses, the engine and the
F-curve writing timed apart, in CPU time, best of several rounds.

    python bench/bench_motions.py [--frames 10000] [--keys 20] [--rounds 5]
    (with the bpy wheel's Python)

Engine: manifolds.motions.evaluate_motion (the C¹ chain, each geometry) and the quaternion channels
with continuous signs, against two anchors on the same frames: scipy's Slerp with np.interp for the
location (the piecewise-geodesic C⁰ motion through the same keys, vectorised) and a plain Python
loop of mathutils' Quaternion.slerp and Vector.lerp, one frame at a time. F-curves: the
extension's writer (7 F-curves filled with foreach_set) against keyframe_insert once per channel
path and frame. One thread: BLAS and OpenMP are pinned to 1 before numpy loads.
"""

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path[:0] = [REPO, os.path.join(REPO, "dev")]
import sandbox  # noqa: E402  (before bpy)

import bpy  # noqa: E402
import mathutils  # noqa: E402
import numpy as np  # noqa: E402

import manifolds as mf  # noqa: E402
import report  # noqa: E402


def cpu_time(function, rounds):
    """Best CPU time of `rounds` calls after one untimed call (imports, caches), and the last result;
    CPU time, so other jobs on the machine do not count."""
    best, result = np.inf, function()
    for _ in range(rounds):
        start = time.process_time()
        result = function()
        best = min(best, time.process_time() - start)
    return best, result


def key_poses(count, seed=20):
    se3 = mf.RigidMotions()
    rng = np.random.default_rng(seed)
    base = np.broadcast_to(np.eye(4), (count, 4, 4))
    return se3.exp(base, se3.random_tangent(rng, base, 0.5))


def scipy_anchor(poses, key_frames, frames):
    from scipy.spatial.transform import Rotation, Slerp
    slerp = Slerp(key_frames, Rotation.from_matrix(poses[:, :3, :3]))
    quaternion = slerp(frames).as_quat()
    location = np.stack([np.interp(frames, key_frames, poses[:, i, 3]) for i in range(3)], axis=1)
    return location, quaternion


def loop_anchor(poses, key_frames, frames):
    quaternions = [mathutils.Matrix(p[:3, :3].tolist()).to_quaternion() for p in poses]
    locations = [mathutils.Vector(p[:3, 3]) for p in poses]
    out = []
    for frame in frames:
        i = min(int(np.searchsorted(key_frames, frame, side="right")) - 1, len(poses) - 2)
        t = (frame - key_frames[i]) / (key_frames[i + 1] - key_frames[i])
        out.append((locations[i].lerp(locations[i + 1], t), quaternions[i].slerp(quaternions[i + 1], t)))
    return out


def engine(poses, key_frames, frames, geometry):
    motion = mf.motions.evaluate_motion(poses, key_frames, frames, geometry, "C1")
    return mf.RigidMotions().to_location_quaternion(motion)


def fresh_object():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for action in list(bpy.data.actions):
        bpy.data.actions.remove(action)
    obj = bpy.data.objects.new("Body", None)
    bpy.context.collection.objects.link(obj)
    obj.rotation_mode = 'QUATERNION'
    return obj


def write_with_foreach_set(frames, location, quaternion):
    fcurves = sys.modules[f"{sandbox.MODULE}.operators.fcurves"]
    obj = fresh_object()
    fcurves.write(obj, "location", frames, location, "Object Transforms")
    fcurves.write(obj, "rotation_quaternion", frames, quaternion, "Object Transforms")
    return obj


def write_with_keyframe_insert(frames, location, quaternion):
    obj = fresh_object()
    for frame, loc, rot in zip(frames, location, quaternion):
        obj.location, obj.rotation_quaternion = loc, rot
        obj.keyframe_insert("location", frame=frame)
        obj.keyframe_insert("rotation_quaternion", frame=frame)
    return obj


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10_000)
    parser.add_argument("--keys", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--anchor-rounds", type=int, default=2, help="rounds of the slow per-frame anchors")
    args = parser.parse_args(argv)
    sandbox.enable()
    poses = key_poses(args.keys)
    key_frames = np.linspace(1.0, float(args.frames), args.keys)
    frames = np.arange(1.0, args.frames + 1.0)
    count = len(frames)
    rows = []

    def row(step, method, seconds, anchor=None):
        ratio = "anchor" if anchor is None else f"{anchor / seconds:,.1f}× faster" if seconds < anchor else \
            f"{seconds / anchor:,.1f}× slower"
        rows.append(f"| {step} | {method} | {seconds * 1e3:,.1f} | {count / seconds:,.0f} | {ratio} |")
        print(rows[-1], flush=True)

    print(f"{count} frames, {args.keys} key poses\n")
    header = ["| step | method | CPU ms | frames/s | against the anchor |", "|---|---|---:|---:|---|"]
    print("\n".join(header))
    slerp, _ = cpu_time(lambda: scipy_anchor(poses, key_frames, frames), args.rounds)
    row("engine", "anchor: scipy Slerp + np.interp (C⁰, vectorised)", slerp)
    loop, _ = cpu_time(lambda: loop_anchor(poses, key_frames, frames), args.anchor_rounds)
    row("engine", "plain loop: mathutils slerp + lerp per frame (C⁰)", loop, slerp)
    channels = None
    for geometry in mf.motions.GEOMETRIES:
        seconds, result = cpu_time(lambda: engine(poses, key_frames, frames, geometry), args.rounds)
        channels = channels or result
        row("engine", f"C¹ motion, {geometry.lower()} geometry, with quaternion channels", seconds, slerp)
    location, quaternion = channels
    insert, _ = cpu_time(lambda: write_with_keyframe_insert(frames, location, quaternion), args.anchor_rounds)
    row("F-curves", "anchor: keyframe_insert per path and frame", insert)
    bulk, obj = cpu_time(lambda: write_with_foreach_set(frames, location, quaternion), args.rounds)
    row("F-curves", "extension: 7 F-curves by foreach_set", bulk, insert)
    intro = (f"{count} frames of a C¹ motion through {args.keys} key poses (the Bake Rigid Motion tool's work), the "
             f"engine and the F-curve writing apart, best CPU time of {args.rounds} rounds ({args.anchor_rounds} for "
             "the per-frame anchors). Each row's ratio is against the anchor of its step, measured in the same run.")
    print("wrote", report.write_page("motions", "Baking a rigid-body motion", __file__, intro, header + rows,
                                     f"Blender {bpy.app.version_string} (bpy module), one thread"))


if __name__ == "__main__":
    main()
