"""Splines: an ordered list of control points on any space made into one Bézier curve or a chain
of Bézier segments with C⁰ or C¹ joins, open or closed, evaluated by the one de Casteljau engine.

Layouts of N control points p_0 … p_{N−1}:

- ``SINGLE``: one curve of degree N − 1 (Definition 2); closed, p_0 is appended as the last point.
- ``C0``: segments of `degree` d sharing their end points, p_0…p_d, p_d…p_2d, …; N − 1 must be a
  multiple of d (closed: N a multiple of d, the last segment ends at p_0).
- ``C1``: as C0, and the first handle of every later segment is the previous segment's last handle
  mirrored through their junction by exp(−log) (Theorem 8 c); the stored handle is not used. Closed,
  the first segment's first handle is mirrored from the last segment too.
"""

import numpy as np

from .decasteljau import aitken, bezier, reflect_handle, subdivide, trace_by_subdivision
from .errors import ManifoldError

LAYOUTS = ("SINGLE", "C0", "C1")
EVALUATIONS = ("DIRECT", "SUBDIVISION", "INTERPOLATE")


def segment_indices(count, layout, degree=3, cyclic=False):
    """Indices (S, n + 1) into the N control points, one row per Bézier segment."""
    if layout not in LAYOUTS:
        raise ManifoldError(f"layout: expected one of {', '.join(LAYOUTS)}, got {layout!r}")
    if count < 2:
        raise ManifoldError(f"control points: need at least two, got {count}")
    if layout == "SINGLE":
        order = list(range(count)) + ([0] if cyclic else [])
        return np.array([order])
    degree = int(degree)
    if degree < 1:
        raise ManifoldError(f"degree: must be at least 1, got {degree}")
    if layout == "C1" and degree < (3 if cyclic else 2):
        raise ManifoldError(f"degree: C¹ joins need degree ≥ {3 if cyclic else 2}, got {degree}")
    spans = count if cyclic else count - 1
    if spans % degree or spans == 0:
        want = "a multiple of" if cyclic else "one more than a multiple of"
        raise ManifoldError(f"control points: a {'closed ' if cyclic else ''}chain of degree-{degree} segments "
                            f"needs {want} {degree} points, got {count}")
    starts = np.arange(0, spans, degree)
    return (starts[:, None] + np.arange(degree + 1)) % count


def spline_segments(space, controls, layout, degree=3, cyclic=False):
    """The control polygons (S, n + 1, *S) of the segments, with C¹ handles mirrored."""
    controls = space.check(controls, "control points")
    segments = controls[segment_indices(len(controls), layout, degree, cyclic)]
    if layout == "C1":
        for j in range(1, len(segments)):
            segments[j, 1] = reflect_handle(space, segments[j - 1, -2], segments[j, 0])
        if cyclic:
            segments[0, 1] = reflect_handle(space, segments[-1, -2], segments[0, 0])
    return segments


#: Parameters evaluated at once, and subdivision rounds traced at once: a longer evaluation goes in
#: parts, each reported to `progress` (and each a point where the engine can be asked to stop).
CHUNK = 256
ROUNDS_AT_ONCE = 8


def evaluate(phi, segments, evaluation="DIRECT", samples=64, depth=6, progress=None):
    """One polyline (K, *S) through the evaluated segments, junctions not repeated.

    DIRECT: Definition 2 at `samples` parameters per segment; SUBDIVISION: 2^depth + 1 points per
    segment by recursive subdivision; INTERPOLATE: Aitken's variant, through every control point.
    `progress(fraction)`, when given, hears how far the work is after each part."""
    if evaluation not in EVALUATIONS:
        raise ManifoldError(f"evaluation: expected one of {', '.join(EVALUATIONS)}, got {evaluation!r}")
    report = progress or (lambda fraction: None)
    if evaluation == "SUBDIVISION":
        curves = _traced_in_parts(phi, segments, int(depth), report)
    else:
        if int(samples) < 2:
            raise ManifoldError(f"samples: need at least 2 per segment, got {samples}")
        t = np.linspace(0.0, 1.0, int(samples))
        method = aitken if evaluation == "INTERPOLATE" else bezier
        parts = []
        for start in range(0, len(t), CHUNK):
            parts.append(method(phi, segments, t[start:start + CHUNK]))
            report(min(start + CHUNK, len(t)) / len(t))
        curves = np.concatenate(parts, axis=1)
    body = curves[:, :-1].reshape((-1,) + phi.space.point_shape)
    return np.concatenate([body, curves[-1, -1:]], axis=0)


def _traced_in_parts(phi, segments, depth, report):
    """trace_by_subdivision in parts: beyond ROUNDS_AT_ONCE rounds, the first rounds split each
    segment into pieces (in parameter order, the same polygons the rounds make), then each piece
    is traced by the remaining rounds."""
    split = max(0, depth - ROUNDS_AT_ONCE)
    polygons = segments
    for _ in range(split):
        pair = np.stack(subdivide(phi, polygons, 0.5), axis=1)        # (P, 2, n + 1, *S), left first
        polygons = pair.reshape((-1,) + pair.shape[2:])
    if split == 0:
        traced = trace_by_subdivision(phi, polygons, depth)
        report(1.0)
        return traced
    pieces = []
    for index in range(len(polygons)):                  # 2^ROUNDS_AT_ONCE + 1 points each
        pieces.append(trace_by_subdivision(phi, polygons[index:index + 1], depth - split))
        report((index + 1) / len(polygons))
    pieces = np.concatenate(pieces).reshape((len(segments), 2 ** split) + pieces[0].shape[1:])
    body = pieces[:, :, :-1].reshape((len(segments), -1) + pieces.shape[3:])
    return np.concatenate([body, pieces[:, -1, -1:]], axis=1)


def split_segment(phi, controls, layout, degree, index, cyclic=False, t=0.5):
    """Insert control points without changing the layout's rules: in a chain, the segment holding
    control `index` is cut in two at parameter t (its middle by default) by de Casteljau
    subdivision (2n + 1 points for its n + 1); in a single curve, the point Φ_t(p_index,
    p_index+1) is inserted after p_index. Returns the new control points (N', *S).

    In a C⁰ chain the curve stays the same (exactly in R^m). In a C¹ chain each half runs at half
    the speed of the whole, so the rule of equal speeds at joins moves the first half's start
    handle (and the next segment's, mirrored from the second half): those pieces change shape."""
    controls = phi.space.check(controls, "control points")
    count = len(controls)
    if not 0 <= index < count:
        raise ManifoldError(f"index: expected 0 … {count - 1}, got {index}")
    if not 0.0 < t < 1.0:
        raise ManifoldError(f"t: a segment is split inside, 0 < t < 1, got {t}")
    if layout == "SINGLE":
        following = controls[(index + 1) % count]
        middle = phi(controls[index][None], following[None], np.array([float(t)]))[0]
        return np.concatenate([controls[:index + 1], middle[None], controls[index + 1:]])
    rows = segment_indices(count, layout, degree, cyclic)
    j = min(index // int(degree), len(rows) - 1)
    # split the polygon the curve uses (in a C¹ chain, with its mirrored handle)
    left, right = subdivide(phi, spline_segments(phi.space, controls, layout, degree, cyclic)[j], float(t))
    pieces = np.concatenate([left, right[1:]])          # 2n + 1 points, ends unchanged
    head = controls[:rows[j][0]]
    tail = controls[rows[j][0] + int(degree) + 1:] if rows[j][-1] != 0 else controls[:0]
    inner = pieces[:-1] if rows[j][-1] == 0 else pieces
    return np.concatenate([head, inner, tail])


def remove_points(count, layout, degree, index, cyclic=False):
    """Which control points to keep (a boolean mask) when control `index` is deleted: in a single
    curve that point alone; in a chain the d points of the segment after it, so that the chain's
    rules still hold."""
    keep = np.ones(count, dtype=bool)
    if not 0 <= index < count:
        raise ManifoldError(f"index: expected 0 … {count - 1}, got {index}")
    if layout == "SINGLE":
        keep[index] = False
    else:
        degree = int(degree)
        rows = segment_indices(count, layout, degree, cyclic)
        if len(rows) < 2:
            raise ManifoldError("control points: a chain of one segment has nothing to remove; "
                                "delete the curve instead")
        j = min(index // degree, len(rows) - 1)
        # drop the segment's points after its start, except in the last open segment, whose end
        # (the curve's end) stays and its start goes instead
        drop = rows[j][1:] if (cyclic or j < len(rows) - 1) else rows[j][:-1]
        keep[drop] = False
    if keep.sum() < 2:
        raise ManifoldError("control points: a curve keeps at least two")
    return keep


def samples_per_segment(evaluation, samples, depth):
    """How many points `evaluate` gives each segment (the junctions shared)."""
    return 2 ** int(depth) + 1 if evaluation == "SUBDIVISION" else int(samples)


def parameter_of(sample, count, per_segment):
    """The segment and parameter t of the `sample`-th point of a polyline from `evaluate` of
    `count` segments with `per_segment` points each (uniform in t, as both evaluations are)."""
    spans = per_segment - 1
    segment = min(int(sample) // spans, count - 1)
    return segment, (int(sample) - segment * spans) / spans


def insert_at(phi, controls, layout, degree, segment, t, point, cyclic=False):
    """Control points with one more where the curve passes at parameter t of `segment`: a chain's
    segment is split there by de Casteljau subdivision (the curve keeps its shape in a C⁰ chain);
    one curve takes `point` (the curve's point there) between the two control points whose leg of
    the control polygon t falls on. Returns (new control points, index of the inserted point)."""
    controls = phi.space.check(controls, "control points")
    count = len(controls)
    t = min(max(float(t), 1e-6), 1.0 - 1e-6)
    if layout == "SINGLE":
        legs = count if cyclic else count - 1
        after = min(int(t * legs), legs - 1)
        point = phi.space.check(np.asarray(point, dtype=np.float64)[None], "point")
        return np.concatenate([controls[:after + 1], point, controls[after + 1:]]), after + 1
    start = int(segment_indices(count, layout, degree, cyclic)[segment][0])
    return split_segment(phi, controls, layout, degree, start, cyclic, t), start + int(degree)
