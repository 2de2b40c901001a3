"""The straight pieces of a curve as sources of the exact distance field (exact.py): what makes a
geodesic band the distance to the continuous curve, not to its points.

A point X whose nearest point Y on a piece AB (straight, inside one triangle) lies between A and B
is reached by a geodesic leaving AB at a right angle, and the geodesics leaving one side of AB at
right angles are parallel rays in the unfolding. Parallel rays are the limit of rays from a point
far behind the piece, and the window search is made of rays from points: so each side of a piece
is given to it as a pseudo-source S at R = FAR·|AB| behind AB's middle, with σ = −R. A point X seen
through AB is then σ + |S − X| = |X − Y| + (|Y − S| − R) from the curve along a real ray, which
exceeds the distance to AB by at most |AB|²/(8R) = |AB| / (8·FAR) (and by rounding of about R·ε).
The sides' rays fan out by |AB|/R, so points just beside the strip are reached by them too, at no
less than their distance to the piece. Points whose nearest point is an end of a piece are the
distance field's point sources (the track's nodes).

Each side sends windows across the parts of its triangle's edges that its rays reach beyond AB
(across the edge AB lies on, for a piece along an edge), and reaches the corners in its strip.
"""

import numpy as np

from . import bends, windows
from .windows import FROM_SOURCE

#: The pseudo-source of a side sits this many piece lengths behind it: far enough that its rays
#: are parallel to a few parts in 10⁹ of the piece, near enough that rounding of its distance is
#: too (R·ε with R = FAR·|AB|).
FAR = 1e7
#: A point this far (relative to the piece) outside a side's strip still counts as in it: a piece
#: along an edge of its triangle lies on that edge up to rounding.
SLACK = 1e-12
#: The cosine below which an edge counts as parallel to a bounding line of a strip.
PARALLEL = 1e-9


def start(search, triangles, starts, ends):
    """Both sides of every piece: piece i runs in triangle `triangles[i]` from barycentric
    `starts[i]` to `ends[i]` ((m, 3) each). Pieces of no length are left to the point sources."""
    triangles = np.asarray(triangles, dtype=np.int64)
    frame = search.frames[3 * triangles]
    corners = np.zeros((len(triangles), 3, 2))        # in the frame of each triangle's first half-edge
    corners[:, 1, 0] = frame[:, 0]
    corners[:, 2] = frame[:, 1:3]
    a = np.einsum("ni,nij->nj", starts, corners)
    b = np.einsum("ni,nij->nj", ends, corners)
    length = np.linalg.norm(b - a, axis=1)
    some = length > 0
    triangles, corners, a, b, length = triangles[some], corners[some], a[some], b[some], length[some]
    if not len(triangles):
        return
    unit = (b - a) / length[:, None]
    normal = np.stack([-unit[:, 1], unit[:, 0]], axis=1)
    for side in (1.0, -1.0):
        source = 0.5 * (a + b) - (side * FAR * length)[:, None] * normal
        _send(search, triangles, corners, source, FAR * length, _strip(a, b, source, side * normal),
              SLACK * length)


def _strip(a, b, source, ahead):
    """The strip of one side as three linear functions g(X) = X·w + c ≥ 0 ((m, 3, 2) w, (m, 3) c),
    each a signed distance: beyond AB (towards `ahead`), and inside the fan of rays from the
    source through A and through B."""
    toward_a, toward_b = a - source, b - source
    turn = np.sign(_cross(toward_a, toward_b))[:, None]
    # cross(P, X − S) ≥ 0 puts X left of the ray along P from S; w = (−P_y, P_x)
    left_of_a = turn * np.stack([-toward_a[:, 1], toward_a[:, 0]], axis=1)
    right_of_b = -turn * np.stack([-toward_b[:, 1], toward_b[:, 0]], axis=1)
    left_of_a /= np.linalg.norm(left_of_a, axis=1)[:, None]
    right_of_b /= np.linalg.norm(right_of_b, axis=1)[:, None]
    w = np.stack([ahead, left_of_a, right_of_b], axis=1)
    c = -np.einsum("nkj,nkj->nk", np.stack([a, source, source], axis=1), w)
    return w, c


def _send(search, triangles, corners, source, far, strip, slack):
    """Windows across the edges of each triangle over the parts its side's strip reaches (those
    the rays leave the triangle by), and the triangle's corners in the strip."""
    w, c = strip
    for k in range(3):
        start, end = corners[:, k], corners[:, (k + 1) % 3]
        half = 3 * triangles + k
        edge = search.frames[half, 0]
        direction = (end - start) / np.linalg.norm(end - start, axis=1)[:, None]
        lo, hi = np.zeros(len(half)), edge.copy()
        value = np.einsum("nj,nkj->nk", start, w) + c + slack[:, None]    # g + slack at the edge's start
        rate = np.einsum("nj,nkj->nk", direction, w)                      # its change along the edge
        for j in range(3):
            parallel = np.abs(rate[:, j]) < PARALLEL
            root = -value[:, j] / np.where(parallel, 1.0, rate[:, j])
            lo = np.where(~parallel & (rate[:, j] > 0), np.maximum(lo, root), lo)
            hi = np.where(~parallel & (rate[:, j] < 0), np.minimum(hi, root), hi)
            hi = np.where(parallel & (value[:, j] < 0), -np.inf, hi)
        offset = source - start
        px = np.einsum("nj,nj->n", offset, direction)
        py = _cross(direction, offset)
        open_ = (py > 0) & (hi > lo)                  # rays that leave the triangle by this edge
        count = int(open_.sum())
        if count:
            windows.across(search, half[open_], edge[open_], px[open_], py[open_], -far[open_],
                           np.full(count, -1), np.zeros(count), np.full(count, FROM_SOURCE),
                           np.zeros(count, dtype=np.int64), edge[open_] - hi[open_], edge[open_] - lo[open_])
        _reach_corners(search, triangles, corners, k, source, far, value)


def _reach_corners(search, triangles, corners, k, source, far, value):
    """Corner k of each triangle, where it lies in the strip: σ + |S − corner| from the curve, the
    direction back to the source measured from the corner's first edge."""
    inside = np.flatnonzero((value >= 0).all(axis=1))
    if not len(inside):
        return
    point = corners[inside, k]
    back_to = source[inside] - point
    first = corners[inside, (k + 1) % 3] - point
    corner = 3 * triangles[inside] + k
    back = np.arctan2(np.abs(_cross(first, back_to)), np.einsum("nj,nj->n", first, back_to))
    distance = np.maximum(np.linalg.norm(back_to, axis=1) - far[inside], 0.0)
    bends.reach(search, np.zeros(len(inside), dtype=np.int64), search.solver.triangles[triangles[inside], k],
                distance, corner, np.minimum(back, search.solver.corner_angle[corner]),
                np.full(len(inside), FROM_SOURCE))


def _cross(p, q):
    return p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]
