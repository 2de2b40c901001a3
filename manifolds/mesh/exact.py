"""Exact shortest geodesic distances on triangle meshes, by window propagation.

A *window* is an interval of an edge that a family of straight geodesics from one *pseudo-source*
crosses: the source itself, or a vertex that shortest paths may bend at (a saddle, whose angle sum
exceeds 2π, or a boundary vertex). Laid out across the edge, the pseudo-source sits at S, and a
point X seen through the window is σ + |S − X| from the source along those geodesics, σ being the
pseudo-source's own distance. Windows cross one triangle at a time; where the triangle's third
vertex lies inside the window, it splits in two (Chen and Han 1990). A child window is dropped
when all of it is farther through the window than through one end of its edge by a path already
known (Xin and Wang's filter, ICH 2009); a bending vertex sends windows only into its *shadow*,
the directions at least π from the one it was reached from on both sides, where alone a shortest
path may leave it.

Windows are taken in order of a lower bound of the length of every path through them to the
target: σ plus the least |S − X| + |X − b| over the window, |X − b| the straight distance in space
(A*). They are taken in batches of nearly equal bounds, each batch one set of numpy operations (as
in the buckets of fast wavefront propagation), and many searches run in the same batches (the
paths of one level of a de Casteljau evaluation), so that numpy's cost per call is shared. A search
ends when every window it has left has a bound at least the best length it found, so no path is
shorter: exact by construction, up to rounding. The work covers only the surface inside the
ellipsoid of paths no longer than the answer, |x − a| + |x − b| ≤ L, not the whole mesh.

Every length here is that of a real path on the surface, and a window or vertex is dropped only
where a path at least as short is known. The path itself is traced back through the windows as a
sleeve of triangles, in which the funnel algorithm gives its points.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ManifoldError

TWO_PI = 2.0 * math.pi
#: Relative margin by which one path must be longer than another before a window is dropped for
#: it, so that rounding never drops the window of a shortest path.
MARGIN = 1e-12
#: The width of a batch of windows, as a fraction of the straight distance between the ends.
BATCH = 0.02
#: A vertex counts as a saddle when its angle sum exceeds 2π by more than this.
FLAT = 1e-12
#: Angular slack (radians) with which a direction counts as inside a vertex's shadow: sending a
#: window too wide costs time, one too narrow would lose paths.
SHADOW_SLACK = 1e-9
#: The parent of an item reached straight from its source; other parents are a window's index,
#: or −1 − e for vertex event e.
FROM_SOURCE = -(1 << 62)
#: A denominator this small stands for zero (a degenerate triangle or a grazing ray).
_TINY = 1e-300
#: The next and previous corner of a triangle, by corner.
_NEXT, _PREV = np.array([1, 2, 0]), np.array([2, 0, 1])

# columns of the window arrays: floats, then integers
LO, HI, SX, SY, SIGMA, BORN, KEY = range(7)
HALF, VERTEX, PARENT, QUERY = range(4)
# columns of the vertex event arrays
E_DIST, E_BACK, E_KEY = range(3)
E_VERTEX, E_CORNER, E_PARENT, E_QUERY = range(4)


@dataclass
class Certificate:
    """The result of an exact search: the shortest distance; the triangles of a sleeve that holds
    a shortest path (the first holds the source, the last the target); the source and target in
    barycentrics of those end triangles; how many windows were propagated."""
    length: float
    sleeve: list
    source: np.ndarray
    target: np.ndarray
    windows: int


class ExactGeodesics:
    """Exact shortest distances and sleeves between surface points of a MeshSurface: one per mesh,
    its tables made on the first query."""

    def __init__(self, mesh):
        self.mesh = mesh
        self.topo = mesh.topology
        self.vertices = mesh.vertices
        self.triangles = mesh.triangles
        self.corner_vertex = mesh.triangles.reshape(-1)
        self.twin = mesh.topology.twin
        self.edge_length = mesh.edge_length
        self.corner_angle = mesh.corner_angle.reshape(-1)
        self.angle_sum = mesh.angle_sum
        self.boundary = mesh.topology.is_boundary_vertex
        self.bends = self.boundary | (self.angle_sum > TWO_PI + FLAT)
        self._tables = None

    def tables(self):
        """(frames, fan offsets, fan corners, corner start angles), made once: per half-edge its
        length and its triangle's third corner in its frame (origin at its start, x along it, the
        triangle at y > 0); per vertex its corners counter-clockwise (offsets (V + 1,) into one
        array); per corner the angle at which it starts round its vertex."""
        if self._tables is None:
            self._tables = self.mesh.frames, *self._fans()
            # per search, reset after it: the columns of its distance table its vertices have (0:
            # none yet), and the triangles holding its targets
            self.column = np.zeros(len(self.vertices), dtype=np.int64)
            self.target_mark = np.zeros(len(self.triangles), dtype=bool)
        return self._tables

    def _fans(self):
        """Every vertex's fan at once, by rotating all its start corners in step."""
        topo = self.topo
        count = len(self.vertices)
        degree = np.bincount(topo.origin, minlength=count)
        offsets = np.concatenate([[0], np.cumsum(degree)])
        corners = np.full(offsets[-1], -1, dtype=np.int64)
        starts = np.zeros(offsets[-1])
        active = np.flatnonzero(degree > 0)
        current = topo.vertex_corner[active]
        angle = np.zeros(len(active))
        step = 0
        while len(active):
            corners[offsets[active] + step], starts[current] = current, angle
            angle = angle + self.corner_angle[current]
            current = topo.rotate(current)
            step += 1
            going = (current >= 0) & (step < degree[active])
            active, current, angle = active[going], current[going], angle[going]
        return offsets, corners, starts

    def solve(self, source, target):
        """The exact distance between surface points `source` and `target` (4,), with a sleeve
        holding a shortest path (a Certificate)."""
        return self.solve_many(np.asarray(source)[None], np.asarray(target)[None])[0]

    def solve_many(self, sources, targets):
        """Certificates for many pairs of surface points (n, 4) at once, searched in the same
        batches."""
        self.tables()
        # coordinates a rounding below 0 are 0 (points computed on the surface, not given)
        sources, targets = (self.mesh.project(np.asarray(p, dtype=np.float64)) for p in (sources, targets))
        search = _Search(self, sources, targets)
        try:
            return search.run()
        finally:
            self.column[search.columned] = 0
            self.target_mark[search.marked] = False


class _Search:
    """Exact searches for many pairs at once: the pending windows and vertex events with their
    lower bounds, each search's best length, its vertices' distances (a table with a row per
    search and a column per vertex met), and every item propagated (for tracing paths back)."""

    def __init__(self, solver, sources, targets):
        self.solver = solver
        self.frames, self.fan_offsets, self.fan_corners, self.corner_start = solver.tables()
        self.sources, self.targets = sources, targets
        count = len(sources)
        self.goal = solver.mesh.positions(targets)
        chord = np.linalg.norm(solver.mesh.positions(sources) - self.goal, axis=1)
        self.scale = 1.0 / np.maximum(chord, _TINY)   # bounds are compared as fractions of the chord
        self.best = np.full(count, np.inf)
        self.best_item = [None] * count              # ("window", id), ("vertex", corner, parent), ("direct", triangle)
        self.windows, self.window_count = [], 0     # propagated (floats, ints) blocks
        self.events, self.event_count = [], 0       # emitted vertex events (ints blocks)
        self.windows_of = np.zeros(count, dtype=np.int64)
        self.pending = {"w": [], "e": []}            # blocks pushed since the last round
        self.pools = {"w": None, "e": None}
        self.columned = np.zeros(0, dtype=np.int64)  # vertices given a column, in column order from 1
        self.dist = np.full((count, 64), np.inf)     # column 0 stays infinite: vertices not met
        self.target_triangles = [_containing(solver, t) for t in targets]
        # the searches whose targets each marked triangle holds, with the target's barycentrics there
        self.targets_in = {}
        for q, found in enumerate(self.target_triangles):
            for triangle, bary in found:
                self.targets_in.setdefault(triangle, []).append((q, bary))
        self.marked = np.fromiter(self.targets_in, dtype=np.int64, count=len(self.targets_in))
        solver.target_mark[self.marked] = True
        self.target_vertex = np.array([_vertex_of(solver, t) for t in targets], dtype=np.int64)

    def run(self):
        self._start()
        while True:
            lowest = np.full(len(self.best), np.inf)
            for kind, key, query in (("w", KEY, QUERY), ("e", E_KEY, E_QUERY)):
                pool = self._pool(kind, key, query)
                if pool is not None:
                    np.minimum.at(lowest, pool[1][:, query], pool[2])
            if not np.isfinite(lowest).any():
                break                                 # every search has nothing left shorter: certified
            limit = lowest + BATCH                    # each search takes its own batch
            events = self._take("e", E_QUERY, limit)
            if events is not None:
                self._emit(*events)
            windows = self._take("w", QUERY, limit)
            if windows is not None:
                self._propagate(*windows)
        unreached = np.flatnonzero(~np.isfinite(self.best))
        if len(unreached):
            raise ManifoldError(f"geodesic: the points of pair {int(unreached[0])} lie on different connected "
                                "components")
        self.windows = [_joined(self.windows)] if self.windows else []
        self.events = [np.concatenate(self.events)] if self.events else []
        return [Certificate(float(self.best[q]), *self._trace(q), int(self.windows_of[q]))
                for q in range(len(self.best))]

    # -- the queue -------------------------------------------------------------------------------
    def _push(self, kind, floats, ints):
        self.pending[kind].append((floats, ints))

    def _pool(self, kind, key, query):
        """(floats, ints, bounds as fractions of their chords) of the pending items of a kind, with
        those pushed since the last round joined in, and those no shorter than their search's best
        dropped (so a search with nothing left has finished)."""
        blocks = self.pending[kind]
        if blocks:
            if self.pools[kind] is not None:
                blocks.insert(0, self.pools[kind][:2])
            floats, ints = _joined(blocks)
            self.pending[kind] = []
            q = ints[:, query]
            alive = floats[:, key] < self.best[q] * (1.0 - MARGIN)
            if not alive.all():
                floats, ints, q = floats[alive], ints[alive], q[alive]
            self.pools[kind] = (floats, ints, floats[:, key] * self.scale[q]) if len(q) else None
        elif self.pools[kind] is not None:
            floats, ints, fraction = self.pools[kind]
            alive = floats[:, key] < self.best[ints[:, query]] * (1.0 - MARGIN)
            if not alive.all():
                self.pools[kind] = (floats[alive], ints[alive], fraction[alive]) if alive.any() else None
        return self.pools[kind]

    def _take(self, kind, query, limit):
        """The pending items of a kind whose bounds are at most their search's `limit` (fractions
        of their chords), taken off the pool."""
        pool = self.pools[kind]
        if pool is None:
            return None
        floats, ints, fraction = pool
        now = fraction <= limit[ints[:, query]]
        if not now.any():
            return None
        later = ~now
        self.pools[kind] = (floats[later], ints[later], fraction[later]) if later.any() else None
        return floats[now], ints[now]

    # -- vertex distances ---------------------------------------------------------------------------
    def _distance(self, query, vertex):
        """The best distances known of `vertex` in searches `query` (infinite where none)."""
        return self.dist[query, self.solver.column[vertex]]

    def _columns(self, vertex):
        """Columns of the distance table for `vertex`, given to those without one."""
        column = self.solver.column
        found = column[vertex]
        new = found == 0
        if new.any():
            fresh = np.unique(vertex[new])
            first = len(self.columned) + 1
            column[fresh] = np.arange(first, first + len(fresh))
            self.columned = np.concatenate([self.columned, fresh])
            needed = first + len(fresh)
            if needed > self.dist.shape[1]:
                grown = np.full((self.dist.shape[0], max(needed, 2 * self.dist.shape[1])), np.inf)
                grown[:, :self.dist.shape[1]] = self.dist
                self.dist = grown
            found = column[vertex]
        return found

    # -- the sources -------------------------------------------------------------------------------
    def _start(self):
        """For each search: windows across the edges of its source's triangles that do not hold
        it, the corners of those triangles reached straight, and its target where it shares one
        of those triangles."""
        solver = self.solver
        inside = np.count_nonzero(self.sources[:, 1:] > 0, axis=1) == 3
        queries = [np.flatnonzero(inside)]
        starts = [(self.sources[inside, 0].astype(np.int64), self.sources[inside, 1:])]
        for q in np.flatnonzero(~inside).tolist():   # on an edge or at a vertex: in each triangle holding it
            for triangle, bary in _containing(solver, self.sources[q]):
                queries.append(np.array([q]))
                starts.append((np.array([triangle]), bary[None]))
        query = np.concatenate(queries)
        triangle = np.concatenate([t for t, _ in starts])
        bary = np.concatenate([b for _, b in starts])
        for i, (q, t) in enumerate(zip(query.tolist(), triangle.tolist())):
            for other, other_bary in self.target_triangles[q]:
                if other == t:
                    gap = float(np.linalg.norm((other_bary - bary[i]) @ solver.vertices[solver.triangles[t]]))
                    self._offer(q, gap, ("direct", t))
        # corner k of each triangle, reached straight at `distance`; the direction back to the
        # source measured from its first edge (to corner k + 1)
        corners = solver.triangles[triangle]                          # (n, 3)
        points = solver.vertices[corners]                             # (n, 3, 3)
        here = np.einsum("ni,nij->nj", bary, points)
        to_source = here[:, None, :] - points
        distance = np.linalg.norm(to_source, axis=2)
        first = np.roll(points, -1, axis=1) - points
        twice_area = np.linalg.norm(np.cross(first, to_source), axis=2)
        back = np.arctan2(twice_area, np.einsum("nkj,nkj->nk", first, to_source))
        corner = 3 * triangle[:, None] + np.arange(3)
        at_source = distance == 0.0
        for i, k in zip(*np.nonzero(at_source)):
            self._reach_source(int(query[i]), int(corners[i, k]), int(corner[i, k]))
        reached = ~at_source
        self._reach(np.repeat(query, 3)[reached.ravel()], corners[reached], distance[reached], corner[reached],
                    np.minimum(back, solver.corner_angle[corner])[reached], np.full(reached.sum(), FROM_SOURCE))
        # windows across the edges k → k + 1 that do not hold the source (its weight at k + 2 is
        # not 0), from the source at (px, py) in each edge's frame
        half = corner                                                  # half-edges share corner indices
        frame = self.frames[half]
        following, opposite = bary[:, [1, 2, 0]], bary[:, [2, 0, 1]]
        px = following * frame[..., 0] + opposite * frame[..., 1]
        py = opposite * frame[..., 2]
        away = opposite > 0
        count = int(away.sum())
        self._across(half[away], frame[..., 0][away], px[away], py[away], np.zeros(count), np.full(count, -1),
                     np.zeros(count), np.full(count, FROM_SOURCE), np.repeat(query, 3)[away.ravel()])

    def _reach_source(self, q, vertex, corner):
        column = self._columns(np.array([vertex]))[0]
        self.dist[q, column] = 0.0
        if vertex == self.target_vertex[q]:
            self._offer(q, 0.0, ("vertex", corner, FROM_SOURCE))

    def _across(self, halves, length, px, py, sigma, vertex, born, parent, query, lo=None, hi=None):
        """Windows from pseudo-sources at (px, py) in the frames of `halves`, looking into the
        triangles beyond them (on the twins, whose frames turn these by π about the edge's middle),
        over [lo, hi] of the twin (the whole edge by default). Boundary edges send none."""
        lo = np.zeros(len(halves)) if lo is None else lo
        hi = length if hi is None else hi
        twins = self.solver.twin[halves]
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
        corner_vertex = self.solver.corner_vertex
        start, end = corner_vertex[twins], corner_vertex[twins - twins % 3 + _NEXT[twins % 3]]
        floats[:, KEY] = self._bound(query, start, end, length, floats)
        ints = np.empty((len(twins), 4), dtype=np.int64)
        ints[:, HALF], ints[:, VERTEX], ints[:, PARENT], ints[:, QUERY] = twins, vertex, parent, query
        self._push("w", floats, ints)

    def _bound(self, query, start, end, length, floats):
        """σ + min over X of the interval of |S − X| + |X − b|, for windows on edges from vertex
        `start` to `end` (of `length`), b the target of each window's search. Both distances are
        convex along the edge; laid out on either side of its line, their sum is least where the
        straight segment between them crosses it (clamped to the interval)."""
        vertices, goal = self.solver.vertices, self.goal[query]
        near = vertices[start] - goal
        far = vertices[end] - goal
        near2 = (near * near).sum(axis=1)
        along = (near2 - (far * far).sum(axis=1) + length * length) * (0.5 / np.maximum(length, _TINY))
        off = np.sqrt(np.maximum(near2 - along * along, 0.0))
        sx, height = floats[:, SX], np.abs(floats[:, SY])
        t = sx + (along - sx) * height / np.maximum(height + off, _TINY)
        t = np.minimum(np.maximum(t, floats[:, LO]), floats[:, HI])
        return floats[:, SIGMA] + np.hypot(t - sx, height) + np.hypot(t - along, off)

    # -- offers and vertices ----------------------------------------------------------------------
    def _offer(self, q, length, item):
        if length < self.best[q]:
            self.best[q], self.best_item[q] = length, item

    def _reach(self, query, vertex, distance, corner, back, parent):
        """Vertices reached in searches `query` at `distance` (arrays), arriving inside `corner`'s
        triangle with the direction back to the source at angle `back` in that corner: keep the
        improvements, and queue an event for each improved vertex where shortest paths may bend."""
        column = self._columns(vertex)
        better = distance < self.dist[query, column]
        if not better.any():
            return
        query, vertex, column, distance, corner, back, parent = (
            a[better] for a in (query, vertex, column, distance, corner, back, parent))
        if len(vertex) > 1:
            # the smallest offer per search and vertex
            order = np.lexsort((distance, column, query))
            first = np.ones(len(order), dtype=bool)
            first[1:] = (column[order[1:]] != column[order[:-1]]) | (query[order[1:]] != query[order[:-1]])
            pick = order[first]
            query, vertex, column, distance, corner, back, parent = (
                a[pick] for a in (query, vertex, column, distance, corner, back, parent))
        self.dist[query, column] = distance
        hit = np.flatnonzero(vertex == self.target_vertex[query])
        for i in hit.tolist():
            self._offer(int(query[i]), float(distance[i]), ("vertex", int(corner[i]), int(parent[i])))
        bends = self.solver.bends[vertex]
        if bends.any():
            query, vertex, distance, corner, back, parent = (
                a[bends] for a in (query, vertex, distance, corner, back, parent))
            floats = np.empty((len(vertex), 3))
            floats[:, E_DIST], floats[:, E_BACK] = distance, back
            floats[:, E_KEY] = distance + np.linalg.norm(self.solver.vertices[vertex] - self.goal[query], axis=1)
            ints = np.empty((len(vertex), 4), dtype=np.int64)
            ints[:, E_VERTEX], ints[:, E_CORNER], ints[:, E_PARENT], ints[:, E_QUERY] = vertex, corner, parent, query
            self._push("e", floats, ints)

    def _emit(self, floats, ints):
        """Each event's vertex, while its distance is still the one it was reached at, sends
        windows across the far edges of its fan triangles, each over the part of the edge that
        its shadow reaches, and reaches its neighbours along the fan's edges in the shadow."""
        solver = self.solver
        vertex, query = ints[:, E_VERTEX], ints[:, E_QUERY]
        current = floats[:, E_DIST] <= self._distance(query, vertex)
        if not current.all():
            floats, ints, vertex, query = floats[current], ints[current], vertex[current], query[current]
        if not len(vertex):
            return
        ids = np.arange(self.event_count, self.event_count + len(vertex))
        self.events.append(ints)
        self.event_count += len(vertex)
        low, high = self.fan_offsets[vertex], self.fan_offsets[vertex + 1]
        counts = high - low
        owner = np.repeat(np.arange(len(vertex)), counts)
        fan = self.fan_corners[np.repeat(low - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())]
        # a target in one of the vertex's triangles is reached straight from it there
        for i in np.flatnonzero(solver.target_mark[fan // 3]).tolist():
            e = int(owner[i])
            for q, _ in self.targets_in[int(fan[i]) // 3]:
                if q == query[e]:
                    gap = float(np.linalg.norm(solver.vertices[vertex[e]] - self.goal[q]))
                    self._offer(q, float(floats[e, E_DIST]) + gap, ("vertex", int(fan[i]), int(-1 - ids[e])))
        start = self.corner_start[fan]
        angle = solver.corner_angle[fan]
        back = (self.corner_start[ints[:, E_CORNER]] + floats[:, E_BACK])[owner] - start
        total = solver.angle_sum[vertex][owner]
        first, last = _shadow(back, total, angle, solver.boundary[vertex][owner])
        take = np.flatnonzero(first <= last)
        if not len(take):
            return
        fan, owner, first, last, angle = fan[take], owner[take], first[take], last[take], angle[take]
        sigma, source, search = floats[owner, E_DIST], vertex[owner], query[owner]
        parent = -1 - ids[owner]
        base = fan - fan % 3
        # the far edge runs from corner k + 1 to k + 2 (the vertex, at corner k, is its third corner);
        # a ray from the vertex at angle φ from its first edge meets it |k, k + 1| sin φ / sin(φ + β)
        # from corner k + 1, β that corner's angle: the window (on the twin, from corner k + 2) is
        # the part the shadow's rays [first, last] meet
        far = base + _NEXT[fan % 3]
        before = base + _PREV[fan % 3]
        frame = self.frames[far]
        length, side = frame[:, 0], solver.edge_length[fan]
        corner_next = solver.corner_angle[far]
        near_cut = side * np.sin(first) / np.maximum(np.sin(first + corner_next), _TINY)
        far_cut = side * np.sin(last) / np.maximum(np.sin(last + corner_next), _TINY)
        lo = np.maximum(length - np.minimum(far_cut, length), 0.0)
        hi = length - np.maximum(np.minimum(near_cut, length), 0.0)
        self._across(far, length, frame[:, 1], frame[:, 2], sigma, source, sigma, parent, search, lo, hi)
        # the neighbours along the edges k → k + 1 and k + 2 → k, where the shadow holds them
        along_first, along_last = first <= SHADOW_SLACK, last >= angle - SHADOW_SLACK
        if along_first.any():
            at = np.flatnonzero(along_first)
            self._reach(search[at], solver.corner_vertex[far[at]], sigma[at] + side[at], far[at], corner_next[at],
                        parent[at])
        if along_last.any():
            at = np.flatnonzero(along_last)
            self._reach(search[at], solver.corner_vertex[before[at]], sigma[at] + solver.edge_length[before[at]],
                        before[at], np.zeros(len(at)), parent[at])

    # -- windows: one triangle further ------------------------------------------------------------
    def _propagate(self, floats, ints):
        """Each window across its triangle (u, v along its edge, w the third corner): the target
        where it sees it, w where it sees it, and the children on the edges u → w and w → v."""
        solver = self.solver
        corner_vertex = solver.corner_vertex
        half, query = ints[:, HALF], ints[:, QUERY]
        k = half % 3
        base = half - k
        nxt, prv = base + _NEXT[k], base + _PREV[k]
        u, v = corner_vertex[half], corner_vertex[nxt]
        frame = self.frames[half]
        length = frame[:, 0]
        lo, hi, sx, sy, sigma = floats[:, LO], floats[:, HI], floats[:, SX], floats[:, SY], floats[:, SIGMA]
        du, dv = self._distance(query, u), self._distance(query, v)
        source = ints[:, VERTEX]
        # stale (its vertex's distance improved since), or farther at either end than through the
        # edge's end beyond it
        keep = (floats[:, BORN] <= self._distance(query, source)) | (source < 0)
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
        ids = np.arange(self.window_count, self.window_count + count)
        self.windows.append((floats, ints))
        self.window_count += count
        self.windows_of += np.bincount(query, minlength=len(self.windows_of))
        marked = solver.target_mark[half // 3]
        if marked.any():
            self._sees_target(np.flatnonzero(marked), half, query, frame, floats, ids)
        w = corner_vertex[prv]
        wx, wy = frame[:, 1], frame[:, 2]
        # where the ray from S through w crosses the edge (a degenerate triangle hides w)
        xw = sx + (wx - sx) * sy / np.minimum(sy - wy, -_TINY)
        sees = np.flatnonzero((xw >= lo) & (xw <= hi))
        if len(sees):
            qx, qy = sx[sees] - wx[sees], sy[sees] - wy[sees]
            # the direction back to S, as an angle from w's first edge (w → u)
            back = np.arctan2(np.abs(wy[sees] * qx - wx[sees] * qy), -wx[sees] * qx - wy[sees] * qy)
            corner = prv[sees]
            self._reach(query[sees], w[sees], sigma[sees] + np.hypot(qx, qy), corner,
                        np.minimum(back, solver.corner_angle[corner]), ids[sees])
        dw = self._distance(query, w)
        # both children at once: the first half of each array for the edge u → w (the twin of
        # prv, which runs w → u), the second for w → v (the twin of nxt); the edge from P along
        # (ex, ey), in this window's frame
        zero = np.zeros(count)
        px, py = np.concatenate([zero, wx]), np.concatenate([zero, wy])
        ex, ey = np.concatenate([wx, length - wx]), np.concatenate([wy, -wy])
        edge = solver.edge_length[np.concatenate([prv, nxt])]
        x, y = np.concatenate([sx, sx]), np.concatenate([sy, sy])
        rx, ry = x - px, y - py                       # S − P
        inverse = 1.0 / np.maximum(edge, _TINY)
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
        children[:, KEY] = self._bound(query[rows], start, end, edge[index], children)
        links = np.empty((len(index), 4), dtype=np.int64)
        links[:, HALF], links[:, VERTEX], links[:, PARENT], links[:, QUERY] = (
            twins[index], ints[rows, VERTEX], ids[rows], query[rows])
        self._push("w", children, links)

    def _sees_target(self, rows, half, query, frame, floats, ids):
        """Offer each search's target through every window (of `rows`, in marked triangles) of its
        triangles whose interval it lies behind."""
        for i in rows.tolist():
            triangle, k = int(half[i]) // 3, int(half[i]) % 3
            for q, bary in self.targets_in[triangle]:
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
                    self._offer(q, sigma + math.hypot(px - sx, py - sy), ("window", int(ids[i])))

    # -- the path back ---------------------------------------------------------------------------
    def _trace(self, q):
        """(sleeve, source, target) of search q's best path: the triangles of its windows back to
        the source, with the fan round each vertex it bends at (the narrower way round, between
        the triangle it arrives in and the one it leaves by), and its ends in its end triangles."""
        solver = self.solver
        item = self.best_item[q]
        triangles = []
        if item[0] == "direct":
            triangles, parent = [item[1]], FROM_SOURCE
        elif item[0] == "window":
            parent = item[1]
        else:                                       # reached straight from a vertex (or the target is one)
            triangles, parent = [item[1] // 3], item[2]
        while parent != FROM_SOURCE:
            if parent >= 0:
                ints = _row(self.windows, parent)
                half = ints[HALF]
                triangles.append(half // 3)
                parent = ints[PARENT]
                if parent < 0:                      # it left the source's triangle or a vertex's fan
                    triangles.append(solver.twin.item(half) // 3)
            else:
                ints = _row(self.events, -1 - parent)
                triangles.append(ints[E_CORNER] // 3)
                parent = ints[E_PARENT]
        triangles = triangles[::-1]
        sleeve = [triangles[0]]
        for triangle in triangles[1:]:
            if triangle == sleeve[-1]:
                continue
            if not _adjacent(solver, sleeve[-1], triangle):
                shared = set(solver.triangles[sleeve[-1]].tolist()) & set(solver.triangles[triangle].tolist())
                sleeve.extend(solver.mesh.shortest_paths.graph.fan(shared.pop(), sleeve[-1], triangle)[1:-1])
            sleeve.append(triangle)
        return sleeve, _express(solver, self.sources[q], sleeve[0]), _express(solver, self.targets[q], sleeve[-1])


def _shadow(back, total, angle, boundary):
    """The angles [first, last] (first > last: none) within fan corners of `angle` of their
    vertices' shadows, `back` being the direction to the source measured from each corner's first
    edge. An interior vertex of angle sum Θ: [back + π, back + Θ − π], modulo Θ (narrower than Θ,
    so at most its start and its wrapped end meet the corner); a boundary vertex (its fan running
    from one boundary edge to the other): every direction at least π from back (the hull of the
    two parts a corner may hold). Widened by the slack."""
    width = total - 2.0 * math.pi + 2.0 * SHADOW_SLACK
    low = np.mod(back + math.pi - SHADOW_SLACK, total)
    wrapped = low + width - total                     # ≥ 0: the shadow wraps past the fan's start
    meets = low <= angle
    first = np.where(wrapped >= 0.0, 0.0, np.where(meets, low, np.inf))
    last = np.minimum(np.where(meets, low + width, np.where(wrapped >= 0.0, wrapped, -np.inf)), angle)
    if boundary.any():
        below = back - math.pi + SHADOW_SLACK >= 0.0
        above = back + math.pi - SHADOW_SLACK <= angle
        first = np.where(boundary, np.where(below, 0.0, np.where(above, np.maximum(back + math.pi - SHADOW_SLACK, 0.0),
                                                                  np.inf)), first)
        last = np.where(boundary, np.where(above, angle, np.where(below, np.minimum(back - math.pi + SHADOW_SLACK, angle),
                                                                   -np.inf)), last)
    return first, last


def _joined(blocks):
    if len(blocks) == 1:
        return blocks[0]
    return np.concatenate([f for f, _ in blocks]), np.concatenate([i for _, i in blocks])


def _row(blocks, index):
    """Row `index` of the integer columns of blocks kept in order: windows' (floats, ints) or
    events' ints."""
    for block in blocks:
        ints = block[1] if isinstance(block, tuple) else block
        if index < len(ints):
            return ints[index].tolist()
        index -= len(ints)
    raise IndexError(index)


def _containing(solver, point):
    """[(triangle, barycentric (3,))] of every triangle that holds the surface point."""
    triangle = int(point[0])
    bary = [float(b) for b in point[1:]]
    support = [k for k in range(3) if bary[k] > 0]
    if len(support) == 3:
        return [(triangle, np.array(bary))]
    if len(support) == 1:
        out = []
        for corner in solver.topo.fan(solver.triangles.item(3 * triangle + support[0])):
            weights = np.zeros(3)
            weights[corner % 3] = 1.0
            out.append((corner // 3, weights))
        return out
    k = next(k for k in range(3) if bary[k] <= 0)    # the corner opposite the edge
    out = [(triangle, np.array(bary))]
    twin = solver.twin.item(3 * triangle + (k + 1) % 3)
    if twin >= 0:
        j = twin % 3                                  # the twin runs from corner k + 2 to corner k + 1
        weights = np.zeros(3)
        weights[j], weights[(j + 1) % 3] = bary[(k + 2) % 3], bary[(k + 1) % 3]
        out.append((twin // 3, weights))
    return out


def _adjacent(solver, first, second):
    twin = solver.twin.item
    return any(twin(3 * first + k) >= 0 and twin(3 * first + k) // 3 == second for k in range(3))


def _express(solver, point, triangle):
    """The surface point in barycentrics of `triangle`, which holds it."""
    for other, bary in _containing(solver, point):
        if other == triangle:
            return np.concatenate([[float(triangle)], bary])
    raise ManifoldError(f"geodesic: triangle {triangle} does not hold the surface point in triangle {int(point[0])}")


def _vertex_of(solver, point):
    """The vertex a surface point sits at, or −1."""
    bary = point[1:]
    if np.count_nonzero(bary > 0) != 1:
        return -1
    return int(solver.triangles[int(point[0]), int(np.argmax(bary))])
