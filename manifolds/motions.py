"""Rigid-body motions through key poses, for animation (Fig. 2, Examples 16 and 17).

A motion is a curve in SE(3) sampled at frames. Key poses (K, 4, 4) sit at key frames
k_0 < … < k_{K−1}; four geometries say how the curve goes between poses:

- ``SCREW``: the group's exp and log (screw motions, `RigidMotions()`).
- ``PRODUCT``: SO(3) × R³, rotation and translation apart (`RigidMotions("product")`).
- ``PROJECTION``: Example 16, the Bézier curve (or Lagrange interpolant) of the 4×4 matrices in
  R^{4×4} projected to the closest rigid motion.
- ``CAYLEY``: Example 17's Cayley map for the rotation, the translation on straight lines.

and three evaluations say which curve:

- ``BEZIER``: one Bézier curve with the key poses as control points over [k_0, k_{K−1}]
  (Definition 2); it passes through the first and last pose only.
- ``INTERPOLATE``: Aitken's interpolation, through every key pose at its key frame.
- ``C1``: a chain of cubic segments, one per pair of neighbouring key poses, through every key
  pose at its frame with velocity continuous in frame time. The velocity at a key pose is the
  mean of the one-sided slopes log(p_i, p_{i±1}) / (k_{i±1} − k_i) (Catmull–Rom on the space; the
  product's log for every geometry but the screw one), and
  the handles are placed so that both segments leave and reach the pose at that velocity
  (Theorem 8 c for the symmetric geodesics; for Cayley and the projection the handle's turn is
  rescaled so that the end velocity, not only its direction, matches).
"""

import numpy as np

from .decasteljau import aitken, bezier, validate_knots, validate_parameters
from .errors import ManifoldError, as_float_array, fail_where
from .linalg import hat, vee
from .rigid import RigidMotions, assemble

GEOMETRIES = ("SCREW", "PRODUCT", "PROJECTION", "CAYLEY")
EVALUATIONS = ("BEZIER", "INTERPOLATE", "C1")

_SCREW = RigidMotions()
_PRODUCT = RigidMotions("product")


def _checked(geometry, evaluation=None):
    if geometry not in GEOMETRIES:
        raise ManifoldError(f"geometry: expected one of {', '.join(GEOMETRIES)}, got {geometry!r}")
    if evaluation is not None and evaluation not in EVALUATIONS:
        raise ManifoldError(f"evaluation: expected one of {', '.join(EVALUATIONS)}, got {evaluation!r}")


def space_of(geometry):
    """The space a geometry's tangent vectors belong to (screw motions, or SO(3) × R³)."""
    _checked(geometry)
    return _SCREW if geometry == "SCREW" else _PRODUCT


def basic_function(geometry):
    """Φ of a geometry; None for the projection, which is not a de Casteljau construction."""
    _checked(geometry)
    return {"SCREW": _SCREW.geodesic, "PRODUCT": _PRODUCT.geodesic, "CAYLEY": _PRODUCT.cayley}.get(geometry)


def curve(geometry, controls, t, knots=None):
    """The Bézier curve of `controls` (n+1, 4, 4) at t in [0, 1], or with `knots` the
    interpolant through controls[i] at knots[i] (Aitken; for the projection, Example 16's
    projected Lagrange interpolant). Returns (T, 4, 4)."""
    if geometry == "PROJECTION":
        return _PRODUCT.projected_bezier(controls, t, knots)
    phi = basic_function(geometry)
    return bezier(phi, controls, t) if knots is None else aitken(phi, controls, t, knots)


def _log(geometry, x, y):
    """A tangent vector at x toward y: the screw twist, or for the other geometries the product's
    (the turn's left-trivialised rotation vector, the translation in world coordinates), the
    convention Cayley's f takes too, so that a key pose's velocity is the same physical one."""
    return space_of(geometry).log(x, y)


def key_velocities(geometry, poses, key_frames):
    """Velocities per frame (K, 4, 4) at the key poses: the mean of the one-sided slopes, the
    one-sided slope at the two ends."""
    steps = np.diff(key_frames)[:, None, None]
    forward = _log(geometry, poses[:-1], poses[1:]) / steps            # at p_i, toward p_{i+1}
    backward = -_log(geometry, poses[1:], poses[:-1]) / steps          # at p_{i+1}, from p_i
    velocities = np.empty_like(poses)
    velocities[0], velocities[-1] = forward[0], backward[-1]
    velocities[1:-1] = 0.5 * (forward[1:] + backward[:-1])
    return velocities


def _rescaled_turn(v, rate, name):
    """v with its rotation vector a replaced by the a' of the same direction whose end velocity
    `rate`(|a'|) is |a| (the handle turns a little further to arrive at the right speed)."""
    a = vee(v[..., :3, :3])
    length = np.linalg.norm(a, axis=-1)
    fail_where(length > 1.0, name, "the key poses turn too fast for a C¹ chain with this geometry (a handle "
               "would have to turn by more than its closed form reaches); add key poses in between or use the "
               "screw or product geometry", length)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(length > 1e-12, rate(length) / np.where(length > 0, length, 1.0), 1.0)
    return assemble(hat(a * scale[..., None]), v[..., :3, 3], 0.0)


def _handles(geometry, poses, velocities, arriving, name):
    """Handles at the poses for velocities (already times the segment's duration / 3): the one
    the previous segment arrives by (`arriving`), or the one the next segment leaves by."""
    sign = -1.0 if arriving else 1.0
    if geometry in ("SCREW", "PRODUCT"):
        return space_of(geometry).exp(poses, sign * velocities)
    if geometry == "PROJECTION":
        # dπ at a pose keeps the skew part of q⁻¹ δ: (exp(a) − I) has skew part sin|a|/|a| · a
        return _PRODUCT.exp(poses, sign * _rescaled_turn(velocities, np.arcsin, name))
    # Cayley: Φ_t(h, p) = h cay(t w) arrives with velocity w / (1 + |w|²/4), leaves with g = w
    if arriving:
        velocities = _rescaled_turn(velocities, lambda b: 2.0 * (1.0 - np.sqrt(1.0 - b * b)) / b, name)
    return _PRODUCT.cayley.f(poses, sign * velocities)


def c1_polygons(geometry, poses, key_frames):
    """Cubic control polygons (K−1, 4, 4, 4), segment i from poses[i] at key_frames[i] to
    poses[i+1] at key_frames[i+1], meeting with equal velocity in frame time."""
    velocities = key_velocities(geometry, poses, key_frames)
    steps = np.diff(key_frames)[:, None, None]
    after, before = np.zeros_like(velocities), np.zeros_like(velocities)    # none after the last pose, …
    after[:-1], before[1:] = velocities[:-1] * steps / 3.0, velocities[1:] * steps / 3.0
    leaving = _handles(geometry, poses, after, False, "key poses (leaving)")
    arriving = _handles(geometry, poses, before, True, "key poses (arriving)")
    return np.stack([poses[:-1], leaving[:-1], arriving[1:], poses[1:]], axis=1)


def evaluate_motion(poses, key_frames, frames, geometry="SCREW", evaluation="C1"):
    """The motion through `poses` (K, 4, 4) at `key_frames` (K,), at `frames` (F,) inside
    [key_frames[0], key_frames[-1]]. Returns (F, 4, 4)."""
    _checked(geometry, evaluation)
    poses = space_of(geometry).check(poses, "key poses")
    if poses.ndim != 3 or len(poses) < 2:
        raise ManifoldError(f"key poses: need at least two (K, 4, 4), got shape {poses.shape}")
    key_frames = validate_knots(key_frames, len(poses), "key frames")
    frames = validate_parameters(as_float_array(frames, "frames"), key_frames[0], key_frames[-1], "frames")
    if evaluation == "BEZIER":
        return curve(geometry, poses, (frames - key_frames[0]) / (key_frames[-1] - key_frames[0]))
    if evaluation == "INTERPOLATE":
        return curve(geometry, poses, frames, key_frames)
    polygons = c1_polygons(geometry, poses, key_frames)
    which = np.clip(np.searchsorted(key_frames, frames, side="right") - 1, 0, len(polygons) - 1)
    out = np.empty((len(frames), 4, 4))
    for segment in np.unique(which):
        here = which == segment
        start, end = key_frames[segment], key_frames[segment + 1]
        t = np.clip((frames[here] - start) / (end - start), 0.0, 1.0)
        out[here] = curve(geometry, polygons[segment], t)
    return out
