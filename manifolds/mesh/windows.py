"""Windows across triangles, for the exact search (exact.py).

A window lies on a half-edge and looks into its triangle: an interval [lo, hi] of the edge
(measured from its start), crossed by straight geodesics from a pseudo-source at (sx, sy) in the
half-edge's frame (origin at its start, x along it, its triangle at y > 0; the source below, at
y < 0), σ from the source. Each window crossing its triangle offers the target where it sees it,
reaches the third vertex where it sees it (bends.py), and leaves children on the two far edges,
dropped by Xin and Wang's filter where a known path through an end of the edge is shorter.
"""

import math

import numpy as np

from . import bends

#: Relative margin by which one path must be longer than another before a window is dropped for
#: it, so that rounding never drops the window of a shortest path.
MARGIN = 1e-12
#: The parent of an item reached straight from its source; other parents are a window's index,
#: or −1 − e for vertex event e.
FROM_SOURCE = -(1 << 62)
#: A denominator this small stands for zero (a degenerate triangle or a grazing ray).
TINY = 1e-300
#: A window sees its triangle's third vertex where the ray to it crosses the edge this close to
#: the window's interval (relative to the edge): the intervals of neighbouring windows meet there
#: up to rounding, and a vertex seen by neither would keep no distance.
SEES = 1e-9
#: The next and previous corner of a triangle, by corner.
NEXT, PREV = np.array([1, 2, 0]), np.array([2, 0, 1])

# columns of the window arrays: floats (interval, pseudo-source, its distance σ, the distance of
# its vertex when it sent the window, the lower bound), then integers (half-edge, the vertex it
# comes from or −1, parent item, search)
LO, HI, SX, SY, SIGMA, BORN, KEY = range(7)
HALF, VERTEX, PARENT, QUERY = range(4)


def across(search, halves, length, px, py, sigma, vertex, born, parent, query, lo=None, hi=None):
    """Windows from pseudo-sources at (px, py) in the frames of `halves`, looking into the
    triangles beyond them (on the twins, whose frames turn these by π about the edge's middle),
    over [lo, hi] of the twin (the whole edge by default). Boundary edges send none."""
    lo = np.zeros(len(halves)) if lo is None else lo
    hi = length if hi is None else hi
    twins = search.solver.twin[halves]
    open_ = (twins >= 0) & (hi > lo)
    if not open_.all():
        twins, length, px, py, sigma, vertex, born, parent, query, lo, hi = (
            a[open_] for a in (twins, length, px, py, sigma, vertex, born, parent, query, lo, hi))
    if not len(twins):
        return
    floats = np.empty((len(twins), 7))
    floats[:, LO], floats[:, HI] = lo, hi
    floats[:, SX], floats[:, SY] = length - px, -py
    floats[:, SIGMA], floats[:, BORN] = sigma, born
    corner_vertex = search.solver.corner_vertex
    start, end = corner_vertex[twins], corner_vertex[twins - twins % 3 + NEXT[twins % 3]]
    floats[:, KEY] = bound(search, query, start, end, length, floats)
    ints = np.empty((len(twins), 4), dtype=np.int64)
    ints[:, HALF], ints[:, VERTEX], ints[:, PARENT], ints[:, QUERY] = twins, vertex, parent, query
    search.push("w", floats, ints)


def bound(search, query, start, end, length, floats):
    """σ + min over X of the interval of |S − X| + |X − b|, for windows on edges from vertex
    `start` to `end` (of `length`), b the target of each window's search. Both distances are
    convex along the edge; laid out on either side of its line, their sum is least where the
    straight segment between them crosses it (clamped to the interval). With no target (a
    distance field, goal None): σ + min over X of |S − X| alone."""
    sx, height = floats[:, SX], np.abs(floats[:, SY])
    if search.goal is None:
        t = np.minimum(np.maximum(sx, floats[:, LO]), floats[:, HI])
        return floats[:, SIGMA] + np.hypot(t - sx, height)
    vertices, goal = search.solver.vertices, search.goal[query]
    near = vertices[start] - goal
    far = vertices[end] - goal
    near2 = (near * near).sum(axis=1)
    along = (near2 - (far * far).sum(axis=1) + length * length) * (0.5 / np.maximum(length, TINY))
    off = np.sqrt(np.maximum(near2 - along * along, 0.0))
    t = sx + (along - sx) * height / np.maximum(height + off, TINY)
    t = np.minimum(np.maximum(t, floats[:, LO]), floats[:, HI])
    return floats[:, SIGMA] + np.hypot(t - sx, height) + np.hypot(t - along, off)


def propagate(search, floats, ints):
    """Each window across its triangle (u, v along its edge, w the third corner): the target
    where it sees it, w where it sees it, and the children on the edges u → w and w → v."""
    solver = search.solver
    corner_vertex = solver.corner_vertex
    half, query = ints[:, HALF], ints[:, QUERY]
    k = half % 3
    base = half - k
    nxt, prv = base + NEXT[k], base + PREV[k]
    u, v = corner_vertex[half], corner_vertex[nxt]
    frame = search.frames[half]
    length = frame[:, 0]
    lo, hi, sx, sy, sigma = floats[:, LO], floats[:, HI], floats[:, SX], floats[:, SY], floats[:, SIGMA]
    du, dv = search.distance(query, u), search.distance(query, v)
    source = ints[:, VERTEX]
    # stale (its vertex's distance improved since), or farther at either end than through the
    # edge's end beyond it
    keep = (floats[:, BORN] <= search.distance(query, source)) | (source < 0)
    keep &= sigma + np.hypot(hi - sx, sy) <= (du + hi) * (1.0 + MARGIN)
    keep &= sigma + np.hypot(lo - sx, sy) <= (dv + length - lo) * (1.0 + MARGIN)
    if not keep.all():
        floats, ints = floats[keep], ints[keep]
        half, query, nxt, prv, u, v, frame, du, dv = (
            a[keep] for a in (half, query, nxt, prv, u, v, frame, du, dv))
        length = frame[:, 0]
        lo, hi, sx, sy, sigma = floats[:, LO], floats[:, HI], floats[:, SX], floats[:, SY], floats[:, SIGMA]
    count = len(half)
    if not count:
        return
    ids = np.arange(search.window_count, search.window_count + count)
    search.windows.append((floats, ints))
    search.window_count += count
    search.windows_of += np.bincount(query, minlength=len(search.windows_of))
    marked = solver.target_mark[half // 3]
    if marked.any():
        sees_target(search, np.flatnonzero(marked), half, query, frame, floats, ids)
    w = corner_vertex[prv]
    wx, wy = frame[:, 1], frame[:, 2]
    # where the ray from S through w crosses the edge (a degenerate triangle hides w)
    xw = sx + (wx - sx) * sy / np.minimum(sy - wy, -TINY)
    slack = SEES * length                          # rounding between neighbouring windows: none may miss w
    sees = np.flatnonzero((xw >= lo - slack) & (xw <= hi + slack))
    if len(sees):
        qx, qy = sx[sees] - wx[sees], sy[sees] - wy[sees]
        # the direction back to S, as an angle from w's first edge (w → u)
        back = np.arctan2(np.abs(wy[sees] * qx - wx[sees] * qy), -wx[sees] * qx - wy[sees] * qy)
        corner = prv[sees]
        bends.reach(search, query[sees], w[sees], sigma[sees] + np.hypot(qx, qy), corner,
                    np.minimum(back, solver.corner_angle[corner]), ids[sees])
    dw = search.distance(query, w)
    # both children at once: the first half of each array for the edge u → w (the twin of
    # prv, which runs w → u), the second for w → v (the twin of nxt); the edge from P along
    # (ex, ey), in this window's frame
    zero = np.zeros(count)
    px, py = np.concatenate([zero, wx]), np.concatenate([zero, wy])
    ex, ey = np.concatenate([wx, length - wx]), np.concatenate([wy, -wy])
    edge = solver.edge_length[np.concatenate([prv, nxt])]
    x, y = np.concatenate([sx, sx]), np.concatenate([sy, sy])
    rx, ry = x - px, y - py                       # S − P
    inverse = 1.0 / np.maximum(edge, TINY)
    dx, dy = ex * inverse, ey * inverse
    ahead = -ex * y

    def cut(p):
        """Where the ray from S through (p, 0) meets the line of the edge, from P."""
        turn = ahead - ey * (p - x)
        return (-rx * y - ry * (p - x)) * edge / np.where(turn != 0.0, turn, np.nan)

    new_lo, new_hi = cut(np.concatenate([lo, lo])), cut(np.concatenate([hi, hi]))
    before_w = np.concatenate([hi >= xw, np.zeros(count, dtype=bool)])
    after_w = np.concatenate([np.zeros(count, dtype=bool), lo <= xw])
    new_lo[after_w], new_hi[before_w] = 0.0, edge[before_w]
    new_lo = np.minimum(np.maximum(new_lo, 0.0), edge)
    new_hi = np.minimum(np.maximum(new_hi, 0.0), edge)
    nsx, nsy = dx * rx + dy * ry, dx * ry - dy * rx
    near, far = np.concatenate([du, dw]), np.concatenate([dw, dv])
    both_sigma = np.concatenate([sigma, sigma])
    twins = solver.twin[np.concatenate([prv, nxt])]
    # kept where the side is crossed, the edge is open, the interval not empty, and no point of
    # it farther through the window than through an end of the edge (checked where the
    # difference is least: at the point farthest from that end)
    keep = np.concatenate([lo < xw, hi > xw]) & (twins >= 0) & (new_hi > new_lo)
    keep &= both_sigma + np.hypot(new_hi - nsx, nsy) <= (near + new_hi) * (1.0 + MARGIN)
    keep &= both_sigma + np.hypot(new_lo - nsx, nsy) <= (far + edge - new_lo) * (1.0 + MARGIN)
    index = np.flatnonzero(keep)
    if not len(index):
        return
    rows = index % count
    children = np.empty((len(index), 7))
    children[:, LO], children[:, HI] = new_lo[index], new_hi[index]
    children[:, SX], children[:, SY] = nsx[index], nsy[index]
    children[:, SIGMA], children[:, BORN] = sigma[rows], floats[rows, BORN]
    start = np.concatenate([u, w])[index]
    end = np.concatenate([w, v])[index]
    children[:, KEY] = bound(search, query[rows], start, end, edge[index], children)
    links = np.empty((len(index), 4), dtype=np.int64)
    links[:, HALF], links[:, VERTEX], links[:, PARENT], links[:, QUERY] = (
        twins[index], ints[rows, VERTEX], ids[rows], query[rows])
    search.push("w", children, links)


def sees_target(search, rows, half, query, frame, floats, ids):
    """Offer each search's target through every window (of `rows`, in marked triangles) of its
    triangles whose interval it lies behind."""
    for i in rows.tolist():
        triangle, k = int(half[i]) // 3, int(half[i]) % 3
        for q, bary in search.targets_in[triangle]:
            if q != query[i]:
                continue
            length, wx, wy = frame[i]
            px = bary[(k + 1) % 3] * length + bary[(k + 2) % 3] * wx
            py = bary[(k + 2) % 3] * wy
            lo, hi, sx, sy, sigma = floats[i, [LO, HI, SX, SY, SIGMA]].tolist()
            if py - sy <= 0.0:
                continue
            crossing = sx + (px - sx) * (-sy) / (py - sy)
            slack = 1e-12 * length
            if lo - slack <= crossing <= hi + slack:
                search.offer(q, sigma + math.hypot(px - sx, py - sy), ("window", int(ids[i])))
