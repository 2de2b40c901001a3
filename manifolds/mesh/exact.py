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
from . import bends, strips, windows
from .bends import E_CORNER, E_KEY, E_PARENT, E_QUERY
from .windows import FROM_SOURCE, HALF, KEY, MARGIN, PARENT, QUERY, TINY

TWO_PI = 2.0 * math.pi
#: The width of a batch of windows and events: bounds within this fraction of the chord between
#: the ends of a search are taken in one round.
BATCH = 0.02
#: A vertex counts as a saddle when its angle sum exceeds 2π by more than this.
FLAT = 1e-12
#: The width of a batch of a distance field, as a fraction of its radius: wider than a search's
#: (which ends at its target, not at a radius), as fewer rounds of numpy calls save more there than
#: the windows taken early cost.
FIELD_BATCH = 0.05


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

    def distance_field(self, sources, radius, pieces=None):
        """The exact distance from the nearest of the surface points `sources` (n, 4), and of the
        straight `pieces` (triangles (m,), start and end barycentrics (m, 3) each; strips.py) if
        given, to every vertex closer than `radius`: (vertices (k,), distances (k,)). The same
        windows, with no target: each is taken in order of the least distance through it, and the
        search stops at the radius, so it covers only the surface within it (a band, not the
        whole mesh)."""
        self.tables()
        sources = self.mesh.project(np.asarray(sources, dtype=np.float64).reshape(-1, 4))
        if not len(sources):
            raise ManifoldError("distance field: no sources")
        if not radius > 0:
            raise ManifoldError(f"distance field: the radius must be positive (got {radius})")
        search = _Search(self, sources, None, radius=float(radius))
        search.pieces = pieces
        try:
            search.propagate()
            vertices = search.columned.copy()
            distance = search.dist[0, 1:len(vertices) + 1].copy()
        finally:
            self.column[search.columned] = 0
        inside = distance < radius
        return vertices[inside], distance[inside]


class _Search:
    """Exact searches for many pairs at once: the pending windows and vertex events with their
    lower bounds, each search's best length, its vertices' distances (a table with a row per
    search and a column per vertex met), and every item propagated (for tracing paths back)."""

    def __init__(self, solver, sources, targets, radius=None):
        """Searches from sources (n, 4) to targets (n, 4); or with targets None, one search from
        all the sources at once with no target, out to `radius` (a distance field)."""
        self.solver = solver
        self.frames, self.fan_offsets, self.fan_corners, self.corner_start = solver.tables()
        self.sources, self.targets = sources, targets
        self.pieces = None                           # straight sources of a distance field (strips.py)
        if targets is None:
            self._field(solver, sources, radius)
            return
        count = len(sources)
        self.source_query = np.arange(count)
        self.goal = solver.mesh.positions(targets)
        chord = np.linalg.norm(solver.mesh.positions(sources) - self.goal, axis=1)
        self.scale = 1.0 / np.maximum(chord, TINY)   # bounds are compared as fractions of the chord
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

    def _field(self, solver, sources, radius):
        """One search from every source, no target: the bounds are distances through the items
        alone (goal None), and nothing at the radius or beyond is taken."""
        self.source_query = np.zeros(len(sources), dtype=np.int64)
        self.goal = None
        self.scale = np.array([BATCH / (FIELD_BATCH * radius)])
        self.best = np.array([radius])
        self.best_item = [None]
        self.windows, self.window_count, self.events, self.event_count = [], 0, [], 0
        self.windows_of = np.zeros(1, dtype=np.int64)
        self.pending, self.pools = {"w": [], "e": []}, {"w": None, "e": None}
        self.columned = np.zeros(0, dtype=np.int64)
        self.dist = np.full((1, 64), np.inf)
        self.target_triangles, self.targets_in = [[]], {}
        self.marked = np.zeros(0, dtype=np.int64)
        self.target_vertex = np.array([-1])

    def run(self):
        self.propagate()
        unreached = np.flatnonzero(~np.isfinite(self.best))
        if len(unreached):
            raise ManifoldError(f"geodesic: the points of pair {int(unreached[0])} lie on different connected "
                                "components")
        self.windows = [_joined(self.windows)] if self.windows else []
        self.events = [np.concatenate(self.events)] if self.events else []
        return [Certificate(float(self.best[q]), *self._trace(q), int(self.windows_of[q]))
                for q in range(len(self.best))]

    def propagate(self):
        """Take windows and vertex events in batches of their bounds until none is left below
        its search's best."""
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
            taken = self._take("e", E_QUERY, limit)
            if taken is not None:
                bends.emit(self, *taken)
            taken = self._take("w", QUERY, limit)
            if taken is not None:
                windows.propagate(self, *taken)

    # -- the queue -------------------------------------------------------------------------------
    def push(self, kind, floats, ints):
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
    def distance(self, query, vertex):
        """The best distances known of `vertex` in searches `query` (infinite where none)."""
        return self.dist[query, self.solver.column[vertex]]

    def columns(self, vertex):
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
        queries = [self.source_query[inside]]
        starts = [(self.sources[inside, 0].astype(np.int64), self.sources[inside, 1:])]
        for i in np.flatnonzero(~inside).tolist():   # on an edge or at a vertex: in each triangle holding it
            for triangle, bary in _containing(solver, self.sources[i]):
                queries.append(self.source_query[[i]])
                starts.append((np.array([triangle]), bary[None]))
        query = np.concatenate(queries)
        triangle = np.concatenate([t for t, _ in starts])
        bary = np.concatenate([b for _, b in starts])
        for i, (q, t) in enumerate(zip(query.tolist(), triangle.tolist())):
            for other, other_bary in self.target_triangles[q]:
                if other == t:
                    gap = float(np.linalg.norm((other_bary - bary[i]) @ solver.vertices[solver.triangles[t]]))
                    self.offer(q, gap, ("direct", t))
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
        bends.reach(self, np.repeat(query, 3)[reached.ravel()], corners[reached], distance[reached], corner[reached],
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
        windows.across(self, half[away], frame[..., 0][away], px[away], py[away], np.zeros(count), np.full(count, -1),
                     np.zeros(count), np.full(count, FROM_SOURCE), np.repeat(query, 3)[away.ravel()])
        if self.pieces is not None:
            strips.start(self, *self.pieces)

    def _reach_source(self, q, vertex, corner):
        column = self.columns(np.array([vertex]))[0]
        self.dist[q, column] = 0.0
        if vertex == self.target_vertex[q]:
            self.offer(q, 0.0, ("vertex", corner, FROM_SOURCE))

    def offer(self, q, length, item):
        if length < self.best[q]:
            self.best[q], self.best_item[q] = length, item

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
