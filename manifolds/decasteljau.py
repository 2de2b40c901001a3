"""The Φ-de Casteljau algorithm (Definition 2) for any basic function, and what is built on it.

Shapes: control points ``(..., n+1, *S)`` where ``...`` is a batch of curves and ``S`` the space's
point shape; parameters ``t`` are a 1-D array of length T; curves come back as ``(..., T, *S)``.
Every level of the triangle is one vectorised call of Φ over all curves and parameters.
"""

from math import comb

import numpy as np

from . import tolerances
from .errors import ManifoldError, as_count, as_float_array, first_index

#: Evaluate at most about this many point coordinates per level at once, to stay in cache.
CHUNK_FLOATS = 1 << 17


def _control_axis(phi, controls):
    """The axis of `controls` that runs over the control points (the one before the point's)."""
    return controls.ndim - phi.space.point_ndim - 1


def validate_controls(phi, points, name="control points"):
    """Control points checked and projected onto Φ's space; at least two along the control axis."""
    array = phi.space.check(points, name)
    if array.ndim == phi.space.point_ndim or array.shape[_control_axis(phi, array)] < 2:
        raise ManifoldError(f"{name}: need at least two control points along axis "
                            f"{-phi.space.point_ndim - 1}, got shape {array.shape}")
    return array


def validate_parameters(t, low=0.0, high=1.0, name="t"):
    """Parameters as a finite 1-D array inside [low, high]."""
    t = as_float_array(t, name)
    if t.ndim > 1:
        raise ManifoldError(f"{name}: expected a scalar or 1-D array, got shape {t.shape}")
    t = np.atleast_1d(t)
    if np.any(t < low) or np.any(t > high):
        raise ManifoldError(f"{name}: parameters must lie in [{low:g}, {high:g}], "
                            f"got range [{t.min():g}, {t.max():g}]")
    return t


def _slice_controls(k, index):
    """Index tuple that applies `index` to the control-point axis of arrays with point ndim k."""
    return (Ellipsis, index) + (slice(None),) * k


def _call(phi, x, y, t, failure):
    """Φ_t(x, y), with its errors (and numpy's linear algebra failing inside it) raised as a
    ManifoldError by `failure(message, index)`, index into the batch of this call when known."""
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
            return phi(x, y, t)
    except ManifoldError as error:
        failure(str(error), error.index)
    except np.linalg.LinAlgError as error:
        failure(f"numpy's linear algebra failed ({error}): the points reaching this level are "
                "beyond what float64 resolves here (overflowed or numerically singular)", None)


def _unrepresentable(space, points):
    """Batch mask: which points are not representable (overflowed to inf or nan, or underflowed
    out of the space)."""
    return ~space.representable(points)


def _triangle(phi, controls, level_parameters, keep_edges=False, check=False, where=None):
    """Run the triangle of Definition 2 on controls ``(..., n+1, *S)``.

    `level_parameters(r)` gives the parameters of level r, broadcastable to ``(..., n+1-r)``.
    Returns the apex ``p_0^n`` and, with `keep_edges`, the lists of first and last points per level
    (the two control polygons of de Casteljau subdivision). With `check`, a level whose points are
    not representable raises; `where(index)` describes an index of a level's batch for messages:
    a text (which curve and parameter) and the parameter t there.
    """
    k = phi.space.point_ndim
    first, last = [], []
    level = controls
    n = controls.shape[_control_axis(phi, controls)] - 1
    for r in range(1, n + 1):
        if keep_edges:
            first.append(level[_slice_controls(k, 0)])
            last.append(level[_slice_controls(k, -1)])
        left, right = level[_slice_controls(k, slice(None, -1))], level[_slice_controls(k, slice(1, None))]
        s = level_parameters(r)

        def failure(message, index, r=r, s=s, shape=left.shape[:left.ndim - k]):
            at = ""
            if index is not None and len(index) == len(shape):
                at, t_value = where(index) if where is not None else ("", None)
                value = float(np.broadcast_to(s, shape)[index])
                if value != t_value:
                    at += f" (Φ's parameter {value:.6g})"
            raise ManifoldError(f"Φ = {phi.name} failed at level {r} of {n} of the de Casteljau "
                                f"triangle{at}: {message}", index) from None

        level = _call(phi, left, right, s, failure)
        if check:
            bad = _unrepresentable(phi.space, level)
            if np.any(bad):
                failure("the result is not representable in float64 (it overflowed: the control "
                        "points are too far apart or too large, or Φ was evaluated too far beyond "
                        "its segment)", first_index(bad))
    apex = level[_slice_controls(k, 0)]
    if keep_edges:
        first.append(apex)
        last.append(apex)
    return apex, first, last


def _evaluate(phi, controls, t, parameters_for_chunk):
    """Evaluate the apex for every parameter in `t`, chunked along t; returns ``(..., T, *S)``."""
    k = phi.space.point_ndim
    axis = _control_axis(phi, controls)
    batch, n_controls = controls.shape[:axis], controls.shape[axis]
    out = np.empty(batch + (len(t),) + phi.space.point_shape)
    if out.size == 0:
        return out
    per_t = max(1, n_controls * phi.space.point_size * int(np.prod(batch, dtype=int)))
    chunk = max(1, CHUNK_FLOATS // per_t)
    expanded = np.expand_dims(controls, axis)
    for start in range(0, len(t), chunk):
        tc = t[start:start + chunk]
        shape = batch + (len(tc), n_controls) + phi.space.point_shape
        level_parameters = parameters_for_chunk(tc)

        def where(index, tc=tc):
            curve = f" of curve {index[:axis]}" if axis else ""
            value = float(tc[index[axis]])
            return f" at t = {value:.6g}{curve}", value

        apex, _, _ = _triangle(phi, np.broadcast_to(expanded, shape), level_parameters, where=where)
        if np.any(_unrepresentable(phi.space, apex)):  # find the level that overflowed, and say so
            _triangle(phi, np.broadcast_to(expanded, shape), level_parameters, check=True, where=where)
        out[_slice_controls(k, slice(start, start + len(tc)))] = apex
    return out


def bezier(phi, points, t):
    """The Bézier curve p(t) = p_0^n(t) of Definition 2, at every parameter of `t` in [0, 1].

    phi: a BasicFunction. points: ``(..., n+1, *S)``. t: scalar or ``(T,)``. Returns ``(..., T, *S)``.
    """
    controls = validate_controls(phi, points)
    t = validate_parameters(t)
    return _evaluate(phi, controls, t, lambda tc: (lambda r: tc[:, None]))


def validate_knots(knots, count, name="knots"):
    """`count` strictly increasing knots, no two closer than KNOT_SPACING of their span."""
    knots = as_float_array(knots, name)
    if knots.shape != (count,):
        raise ManifoldError(f"{name}: expected {count} knots for {count} control points, got shape {knots.shape}")
    steps = np.diff(knots)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise ManifoldError(f"{name}: must be strictly increasing, but {name}[{i}] = {knots[i]:g} "
                            f">= {name}[{i + 1}] = {knots[i + 1]:g}")
    span = knots[-1] - knots[0]
    if not np.isfinite(span):
        raise ManifoldError(f"{name}: the span {knots[0]:g} … {knots[-1]:g} overflows float64")
    close = steps < tolerances.KNOT_SPACING * span
    if np.any(close):
        i = int(np.argmax(close))
        raise ManifoldError(
            f"{name}: {name}[{i}] = {knots[i]:.17g} and {name}[{i + 1}] = {knots[i + 1]:.17g} are "
            f"{steps[i]:.3g} apart, under {tolerances.KNOT_SPACING:g} of the span {span:.3g}: "
            "interpolation would evaluate Φ at parameters up to span / gap, where every rounding "
            "error is multiplied as much")
    return knots


def aitken(phi, points, t, knots=None):
    """Aitken's interpolating variant of Definition 2: p(t_i) = p_i for knots t_0 < … < t_n.

    Level r uses Φ at (t − t_i) / (t_{i+r} − t_i), which leaves [0, 1]: Φ must extend beyond the
    segment (true for every dynamical Φ whose f is defined on the vectors reached).
    knots default to i / n (no two closer than tolerances.KNOT_SPACING of their span); t must lie
    in [t_0, t_n].
    """
    controls = validate_controls(phi, points)
    n = controls.shape[_control_axis(phi, controls)] - 1
    knots = np.linspace(0.0, 1.0, n + 1) if knots is None else validate_knots(knots, n + 1)
    steps = np.diff(knots)
    t = validate_parameters(t, knots[0], knots[-1])

    def parameters_for_chunk(tc):
        def level(r):
            return (tc[:, None] - knots[:n + 1 - r]) / (knots[r:] - knots[:n + 1 - r])
        return level

    try:
        return _evaluate(phi, controls, t, parameters_for_chunk)
    except ManifoldError as error:
        reach = max(abs(knots[-1] - knots[0]) / step for step in steps)
        raise ManifoldError(f"Aitken's algorithm evaluates Φ beyond its segment (parameters up to "
                            f"±{reach:.3g}), which {phi.name} does not allow here: {error}",
                            error.index) from None


def polygon(phi, points, samples=16):
    """The control polygon L(p_0, …, p_n) of Definition 3: each segment sampled at `samples`
    parameters. Returns ``(..., n, samples, *S)``."""
    controls = validate_controls(phi, points)
    samples = as_count(samples, "samples", 2)
    k = phi.space.point_ndim
    axis = _control_axis(phi, controls)
    t = np.linspace(0.0, 1.0, samples)
    shape = controls.shape[:axis] + (controls.shape[axis] - 1, len(t)) + phi.space.point_shape
    if int(np.prod(shape, dtype=int)) == 0:
        return np.empty(shape)
    x, y = (np.broadcast_to(np.expand_dims(controls[_slice_controls(k, part)], axis + 1), shape)
            for part in (slice(None, -1), slice(1, None)))

    def failure(message, index):
        raise ManifoldError(f"Φ = {phi.name} failed on the control polygon: {message}", index) from None

    return _call(phi, x, y, t, failure)


def _subdivide(phi, controls, s):
    axis = _control_axis(phi, controls)
    if controls.size == 0:
        return controls.copy(), controls.copy()
    _, first, last = _triangle(phi, controls, lambda r: s, keep_edges=True)
    left, right = np.stack(first, axis=axis), np.stack(last[::-1], axis=axis)
    if np.any(_unrepresentable(phi.space, left)) or np.any(_unrepresentable(phi.space, right)):
        _triangle(phi, controls, lambda r: s, check=True)
    return left, right


def subdivide(phi, points, s=0.5):
    """De Casteljau subdivision at `s`: the left polygon (p_0^0(s), …, p_0^n(s)) and the right
    polygon (p_0^n(s), p_1^{n-1}(s), …, p_n^0(s)), each ``(..., n+1, *S)``."""
    controls = validate_controls(phi, points)
    return _subdivide(phi, controls, float(validate_parameters(s, name="s")[0]))


def trace_by_subdivision(phi, points, depth):
    """Trace the curve by `depth` rounds of subdivision at 1/2, all polygons of a round at once.

    Returns the 2**depth + 1 junction points ``(..., 2**depth + 1, *S)``: they stay fixed under
    further subdivision, so they lie on the limit curve; for the Euclidean Φ they are p(j / 2**depth).
    Each round works on polygons half as large, which keeps Φ near the diagonal even when the
    original control polygon is large.
    """
    controls = validate_controls(phi, points)
    depth = as_count(depth, "depth", 0, 24)
    k = phi.space.point_ndim
    axis = _control_axis(phi, controls)
    polygons = np.expand_dims(controls, axis)  # (..., K=1, n+1, *S)
    for _ in range(depth):
        pair = np.stack(_subdivide(phi, polygons, 0.5), axis=axis + 1)  # (..., K, 2, n+1, *S)
        polygons = pair.reshape(pair.shape[:axis] + (-1,) + pair.shape[axis + 2:])
    starts = polygons[_slice_controls(k, 0)]  # (..., K, *S)
    end = polygons[_slice_controls(k, -1)][_slice_controls(k, slice(-1, None))]
    return np.concatenate([starts, end], axis=axis)


def bernstein_basis(n, t):
    """The Bernstein polynomials B_0 … B_n of degree n at `t`: ``(T, n+1)``."""
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))[:, None]
    i = np.arange(n + 1)
    binomial = np.array([comb(n, j) for j in range(n + 1)], dtype=np.float64)
    return binomial * t ** i * (1.0 - t) ** (n - i)


def lagrange_basis(knots, t):
    """The Lagrange polynomials L_0 … L_n of `knots` at `t`: ``(T, n+1)``, L_i(t_j) = δ_ij."""
    knots = np.asarray(knots, dtype=np.float64)
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    out = np.ones((len(t), len(knots)))
    for i in range(len(knots)):
        for j in range(len(knots)):
            if j != i:
                out[:, i] *= (t - knots[j]) / (knots[i] - knots[j])
    return out


def ambient_curve(space, points, t, knots=None):
    """Σ w_i(t) p_i of control points of a matrix space taken as plain arrays: the Bernstein
    weights (the ambient Bézier curve of Example 16) or, with `knots`, the Lagrange weights (the
    ambient interpolant, through p_i at t_i). points ``(..., n+1, *S)``; returns ``(..., T, *S)``;
    a closest-point projection makes it a curve on the space."""
    controls = validate_controls(space.geodesic, points)
    count = controls.shape[_control_axis(space.geodesic, controls)]
    if knots is None:
        t = validate_parameters(t)
        weights = bernstein_basis(count - 1, t)
    else:
        knots = validate_knots(knots, count)
        t = validate_parameters(t, knots[0], knots[-1])
        weights = lagrange_basis(knots, t)
    flat = controls.reshape(controls.shape[:controls.ndim - space.point_ndim] + (-1,))
    curve = np.einsum("ti,...id->...td", weights, flat)
    return curve.reshape(curve.shape[:-1] + space.point_shape)


def _segments(phi, segments):
    controls = validate_controls(phi, segments, "segments")
    axis = _control_axis(phi, controls)
    if axis < 1:
        raise ManifoldError(f"segments: expected shape (S, n+1, *{phi.space.point_shape}), got {controls.shape}")
    return controls, axis


def reflect_handle(space, handle, junction):
    """exp(junction, −log(junction, handle)) (space.reflect): the handle mirrored through the
    junction, which makes two geodesic Bézier segments of equal degree meet with equal velocity
    (Theorem 8 c)."""
    return space.reflect(junction, handle)


def c1_segments(phi, segments):
    """A copy of `segments` ``(S, n+1, *S)`` in which the first handle of every segment after the
    first is the reflection of the previous segment's last handle through their junction.

    Needs degree ≥ 2 and segments that share end points (checked)."""
    controls, axis = _segments(phi, segments)
    k = phi.space.point_ndim
    if controls.shape[axis] < 3:
        raise ManifoldError("segments: a C¹ join needs degree ≥ 2 (three or more control points each)")
    _check_chained(phi, controls)
    out = controls.copy()
    for j in range(1, controls.shape[0]):
        out[j][_slice_controls(k, 1)] = reflect_handle(
            phi.space, out[j - 1][_slice_controls(k, -2)], out[j][_slice_controls(k, 0)])
    return out


def _check_chained(phi, controls):
    k = phi.space.point_ndim
    ends = controls[:-1][_slice_controls(k, -1)]
    starts = controls[1:][_slice_controls(k, 0)]
    gap = phi.space.dist(ends, starts)
    scale = 1.0 + np.abs(controls).max()
    if np.any(gap > tolerances.MEMBERSHIP * scale):
        j = int(np.argmax(gap))
        raise ManifoldError(f"segments: segment {j} ends {gap[j]:.3g} away from where segment {j + 1} starts; "
                            "consecutive segments must share their end point")


def composite(phi, segments, samples):
    """Evaluate a chain of Bézier segments ``(S, n+1, *S)`` sharing end points, `samples` per
    segment, as one polyline ``(S * (samples − 1) + 1, *S)`` without repeated junctions."""
    controls, _ = _segments(phi, segments)
    _check_chained(phi, controls)
    samples = as_count(samples, "samples", 2)
    curves = bezier(phi, controls, np.linspace(0.0, 1.0, samples))  # (S, T, *S)
    body = curves[:, :-1].reshape((-1,) + phi.space.point_shape)
    return np.concatenate([body, curves[-1, -1:]], axis=0)
