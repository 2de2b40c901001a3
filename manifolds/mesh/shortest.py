"""Exact shortest geodesics between surface points of a triangle mesh (Fig. 5 of the paper).

The path lives in a *sleeve*: a sequence of triangles, each sharing an edge with the next. A sleeve
unfolds isometrically into the plane, where the shortest path inside it is found by the funnel
algorithm; it is straight across every edge and bends only at sleeve vertices. Where it bends at
an interior vertex whose angle on the other side of the path is below π, the path is not locally
shortest: the sleeve is rerouted around that vertex the other way and the funnel runs again.
Every reroute shortens the path, so the loop ends with a locally shortest geodesic that passes a
vertex only where both its angles are at least π. The first sleeve follows an A* path over edges
and diagonals, and two more searches round the middle of that path, with tries of the other side
of nearby vertices, look for the globally shortest path among the routes they find.
"""

import heapq
import math
import operator
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import ManifoldError
from .topology import stable_sort

#: Angles (radians) within this of π count as π when deciding whether a bend is locally shortest.
ANGLE_SLACK = 1e-9
#: How many triangles a walk that ran past its target may pass beside it and be walked again.
REJOIN_REACH = 8


@dataclass
class GeodesicPath:
    """A shortest path as pieces inside single triangles: piece k runs from barycentric
    `start[k]` to `end[k]` in triangle `triangles[k]`, with length `lengths[k]`."""
    triangles: np.ndarray
    start: np.ndarray
    end: np.ndarray
    lengths: np.ndarray
    first_direction: np.ndarray   # unit 3D direction of the first piece (in its triangle's plane)
    bends: int = 0                # how many vertices the path passes through
    # its sleeve laid out as the search left it (see ShortestPaths.unfold), until a stretch
    # takes it to warm-start a nearby path
    layout: tuple = field(default=None, repr=False, compare=False)

    @property
    def length(self):
        return float(self.lengths.sum())

    def points(self):
        """The path as a polyline of surface points (k + 1, 4): where it enters each triangle,
        then its end."""
        starts = np.concatenate([self.triangles[:, None].astype(float), self.start], axis=1)
        last = np.concatenate([[float(self.triangles[-1])], self.end[-1]])
        return np.concatenate([starts, last[None]], axis=0)

    def point_at(self, fraction):
        """The surface point (4,) at arc-length `fraction` ∈ [0, 1] of the path."""
        k, s = self._piece_at(fraction)
        bary = (1.0 - s) * self.start[k] + s * self.end[k]
        return np.concatenate([[self.triangles[k]], bary])

    def stretch(self, low, high):
        """The part between arc-length fractions low ≤ high, as a guide for a nearby path:
        (its first surface point, its triangles, its last surface point, whether the whole path
        is straight in its unfolding: it passes no vertex, and the path's layout or None). The
        layout is handed over, not kept: along a curve each path guides the next one once, and
        the many paths a surface remembers would otherwise each hold one."""
        first, last = self._piece_at(low)[0], self._piece_at(high)[0]
        layout, self.layout = self.layout, None
        return (self.point_at(low), self.triangles[first:last + 1].tolist(), self.point_at(high),
                self.bends == 0, layout)

    @cached_property
    def _cumulative(self):
        return np.cumsum(self.lengths)           # read by every point taken off the path

    def _piece_at(self, fraction):
        """(piece index, fraction of that piece) at arc-length `fraction` of the path."""
        if fraction >= 1.0:
            return len(self.lengths) - 1, 1.0      # the last piece, past any of zero length
        cumulative = self._cumulative
        total = cumulative[-1] if len(cumulative) else 0.0
        if total <= 0.0:
            return 0, 0.0
        goal = min(max(fraction, 0.0), 1.0) * total
        k = int(min(np.searchsorted(cumulative, goal), len(cumulative) - 1))
        before = cumulative[k] - self.lengths[k]
        return k, 0.0 if self.lengths[k] <= 0 else (goal - before) / self.lengths[k]


def unreached(ends, lengths, region):
    """Which shortest paths, given by their end points (P, 2, 3) and lengths (P,), a change of the
    surface confined to `region` cannot have changed.

    Every point y of a path of length L from a to b has |a − y| + |y − b| ≤ L, and so has every
    path as short. `region` is (points (M, 3), reach): each changed triangle lies within reach of
    one of the points, so it is out of the way of every such path when |a − x| + |x − b| − 2·reach
    > L at that point x. The points are gathered into cells first, a cell's centre standing for
    every point within its half-diagonal."""
    points, reach = region
    low = points.min(axis=0)
    extent = float(np.max(points.max(axis=0) - low))
    cell = max(extent / 32.0, 1e-9 * max(extent, reach), 1e-300)
    index = np.floor((points - low) / cell).astype(np.int64)
    shape = index.max(axis=0) + 1
    key = np.unique((index[:, 0] * shape[1] + index[:, 1]) * shape[2] + index[:, 2])
    cells = np.stack([key // (shape[1] * shape[2]), (key // shape[2]) % shape[1], key % shape[2]], axis=1)
    centres = low + (cells + 0.5) * cell
    slack = 2.0 * (reach + 0.5 * math.sqrt(3.0) * cell)
    keep = np.empty(len(lengths), dtype=bool)
    for first in range(0, len(lengths), 64):
        a, b = ends[first:first + 64, 0, None], ends[first:first + 64, 1, None]
        detour = np.linalg.norm(centres - a, axis=2) + np.linalg.norm(centres - b, axis=2)
        keep[first:first + 64] = np.all(detour - slack > lengths[first:first + 64, None], axis=1)
    return keep


class ShortestPaths:
    """Shortest-geodesic queries on a MeshSurface (build once per mesh, query many times)."""

    def __init__(self, mesh):
        self.mesh = mesh
        topo = mesh.topology
        self.topo = topo
        vertex_count = len(mesh.vertices)
        order, _ = stable_sort(topo.origin, vertex_count)
        self.vertex_halves = order                       # each vertex's corners, in one block
        self.vertex_offsets = np.concatenate([[0], np.cumsum(np.bincount(topo.origin, minlength=vertex_count))])
        # the search graph: from each corner a step along its edge to the next corner, and one
        # across the diagonal of the pair of triangles beyond the opposite edge; a boundary
        # edge is also walked backwards from its end
        beyond = _rolled(topo.twin, 1)                   # the twin of the edge opposite each corner
        self.diagonal_end = np.where(beyond >= 0, mesh.triangles.ravel()[beyond + _step_back(beyond)], -1)
        open_halves = np.flatnonzero(topo.twin < 0)
        self._boundary_in = {}
        for half, end in zip(open_halves.tolist(), topo.target[open_halves].tolist()):
            self._boundary_in.setdefault(end, []).append(half)
        self._measure_graph()

    def _measure_graph(self):
        """The length of each corner's diagonal step on this surface, in the two triangles
        unfolded, or infinity where they are not convex at the edge between them (the straight
        line between their far corners would leave them) or at the boundary.

        For half-edge u → v of a triangle u v p, p sits at (x, y) from u along u → v, y > 0;
        the twin's far corner q sits at (|uv| − x', −y') with the twin's own (x', y')."""
        frames = self.mesh.frames
        edge, x, y = frames[:, 0], frames[:, 1], frames[:, 2]
        twin = self.topo.twin
        inner = twin >= 0
        far = (x + 1j * y)[np.where(inner, twin, 0)]                    # one gather for both
        qx, height = edge - far.real, y + far.imag
        # p q crosses the open edge where the crossing's distance from u lies in (0, |uv|)
        crossing = x * height + (qx - x) * y
        convex = inner & (height > 0) & (crossing > 0) & (crossing < edge * height)
        qx -= x
        qx *= qx
        height *= height
        qx += height
        across = np.where(convex, np.sqrt(qx), np.inf)                   # per half-edge
        self.diagonal_length = _rolled(across, 1)                        # per corner

    def on(self, mesh):
        """These queries on another surface of the same connectivity (moved vertices): the graph
        is shared; its lengths are measured on the new surface by its first graph search (a
        sculpt stroke whose remembered paths all stay needs none)."""
        other = object.__new__(ShortestPaths)
        other.__dict__.update(self.__dict__)
        other.mesh, other.diagonal_length = mesh, None
        return other

    # -- the first sleeve ------------------------------------------------------------------------
    def _ends(self, point):
        """The vertices a surface point reaches straight inside its triangle, with their
        distances: the vertex itself for a point at a vertex, else its triangle's corners."""
        triangle, bary = int(point[0]), point[1:]
        corners = self.mesh.triangles[triangle]
        if np.count_nonzero(bary > 0) == 1:
            return {int(corners[np.argmax(bary)]): 0.0}
        distance = np.linalg.norm(self.mesh.vertices[corners] - self.mesh.positions(point), axis=1)
        return dict(zip(corners.tolist(), distance.tolist()))

    def _graph_path(self, source, target):
        """A* over the search graph (edges and diagonals) from the source's triangle corners to
        the target's, with the straight-line distance to the target as its bound. Returns the
        vertices and, per step, a half-edge holding its edge (in an open triangle), or −1 − h for
        the diagonal across half-edge h from the corner opposite it.

        Pure Python on purpose: a path between nearby points expands a few hundred vertices,
        where a heap beats vectorised rounds. The diagonals bring the graph's distances closer
        to the surface's, so the sleeve starts round the right side of bumps more often."""
        mesh, origin = self.mesh, self.topo.origin
        vertices, offsets, halves = mesh.vertices, self.vertex_offsets, self.vertex_halves
        if self.diagonal_length is None:
            self._measure_graph()
        # scalar reads (item), not fancy indexing: that lets go of the interpreter lock and takes
        # it back in every call, and another thread waiting for the lock (Blender's main thread)
        # can lose that race for a whole search
        edge_end_at, diagonal_end_at = self.topo.target.item, self.diagonal_end.item
        edge_length_at, diagonal_length_at = mesh.edge_length.item, self.diagonal_length.item
        incoming = self._boundary_in
        tx, ty, tz = mesh.positions(target).tolist()
        start, finish = self._ends(source), self._ends(target)
        cost, parent, via = {}, {}, {}
        heap = []
        for vertex, distance in start.items():
            x, y, z = vertices[vertex].tolist()
            cost[vertex], parent[vertex], via[vertex] = distance, -1, int(source[0])
            heap.append((distance + math.sqrt((x - tx) ** 2 + (y - ty) ** 2 + (z - tz) ** 2), distance, vertex))
        heapq.heapify(heap)
        upper, answer = math.inf, -1
        for vertex, distance in finish.items():
            if vertex in cost and cost[vertex] + distance < upper:
                upper, answer = cost[vertex] + distance, vertex
        pop, push = heapq.heappop, heapq.heappush
        while heap:
            bound, reached, vertex = pop(heap)
            if bound >= upper:
                break
            if reached > cost[vertex]:
                continue                                   # a stale entry
            low, high = offsets.item(vertex), offsets.item(vertex + 1)
            corners = halves[low:high].tolist()
            steps = [(edge_end_at(h), h, edge_length_at(h)) for h in corners]           # edges, then diagonals
            steps += [(diagonal_end_at(h), -1 - 3 * (h // 3) - (h + 1) % 3, diagonal_length_at(h)) for h in corners]
            steps += [(origin.item(h), h, edge_length_at(h)) for h in incoming.get(vertex, ())]
            for end, step, length in steps:
                through = reached + length
                if through >= cost.get(end, math.inf):
                    continue
                cost[end], parent[end], via[end] = through, vertex, step
                if end in finish and through + finish[end] < upper:
                    upper, answer = through + finish[end], end
                x, y, z = vertices.item(3 * end) - tx, vertices.item(3 * end + 1) - ty, vertices.item(3 * end + 2) - tz
                push(heap, (through + math.sqrt(x * x + y * y + z * z), through, end))
        if answer < 0:
            raise ManifoldError("geodesic: the two points lie on different connected components")
        nodes, crossings = [answer], []
        while parent[nodes[-1]] != -1:
            crossings.append(via[nodes[-1]])
            nodes.append(parent[nodes[-1]])
        return nodes[::-1], crossings[::-1]

    def _walk(self, vertex, from_triangle, to_triangle, clockwise):
        """Triangles around `vertex` from one triangle to another (inclusive) in one rotational
        direction and the sum of their angles at `vertex`, or (None, that sum so far) where the
        boundary is in the way."""
        angles = self.mesh.corner_angle
        start = self._corner(from_triangle, vertex)
        run, corner, angle = [from_triangle], start, angles.item(start)
        while run[-1] != to_triangle:
            corner = self._turn(corner, clockwise)
            if corner < 0 or corner == start:
                return None, angle
            run.append(corner // 3)
            angle += angles.item(corner)
        return run, angle

    def _turn(self, corner, clockwise):
        """The corner at the same vertex in the next triangle round it (counter-clockwise, or
        clockwise), or −1 at the boundary: `Topology.rotate` and `rotate_back` for one corner,
        without numpy's per-call cost."""
        twin = self.topo.twin
        if not clockwise:
            return twin.item(3 * (corner // 3) + (corner + 2) % 3)
        opposite = twin.item(corner)
        return 3 * (opposite // 3) + (opposite + 1) % 3 if opposite >= 0 else -1

    def _fan(self, vertex, from_triangle, to_triangle):
        """The narrower of the two ways around `vertex` between two of its triangles (both hold
        the end triangles, so one way's angle is the vertex's angle sum less the other's plus
        the two ends', at an interior vertex)."""
        way, angle = self._walk(vertex, from_triangle, to_triangle, clockwise=False)
        if way is not None and not self.topo.is_boundary_vertex[vertex]:
            ends = self.mesh.corner_angle.item(self._corner(from_triangle, vertex)) + \
                self.mesh.corner_angle.item(self._corner(to_triangle, vertex))
            if angle <= self.mesh.angle_sum[vertex] - angle + ends:
                return way
        other, other_angle = self._walk(vertex, from_triangle, to_triangle, clockwise=True)
        if way is None and other is None:
            raise ManifoldError(f"geodesic: triangles {from_triangle} and {to_triangle} do not share vertex {vertex}")
        if way is None or (other is not None and other_angle < angle):
            return other
        return way

    def _corner(self, triangle, vertex):
        triangles = self.mesh.triangles
        for k in range(3):
            if triangles.item(3 * triangle + k) == vertex:
                return 3 * triangle + k
        raise ManifoldError(f"geodesic: triangle {triangle} has no vertex {vertex}")

    def initial_sleeve(self, source, target):
        """Triangles along the graph search's path: round each vertex of it by the narrower fan,
        from the triangle the path arrived in to the one holding its next step (both triangles
        of a diagonal)."""
        s_tri, t_tri = int(source[0]), int(target[0])
        if s_tri == t_tri:
            return [s_tri]
        nodes, steps = self._graph_path(source, target)
        twin = self.topo.twin
        sleeve = [s_tri]
        for node, step in zip(nodes, steps + [None]):
            if step is None:
                towards, across = t_tri, None
            elif step >= 0:
                towards, across = step // 3, None
            else:
                towards, across = (-1 - step) // 3, twin.item(-1 - step) // 3
            if towards != sleeve[-1]:
                sleeve.extend(t for t in self._fan(node, sleeve[-1], towards)[1:] if t != sleeve[-1])
            if across is not None:
                sleeve.append(across)
        return _without_backtracking(sleeve)

    def _nearby_sleeve(self, source, target, reach=64, search=True):
        """A sleeve between nearby points: the fewest triangles across edges (breadth first,
        at most `reach` deep), or when they are farther apart the graph search's sleeve (None
        without `search`)."""
        start, goal = int(source[0]), int(target[0])
        if start == goal:
            return [start]
        twin = self.topo.twin
        parent = {start: -1}
        frontier = [start]
        for _ in range(reach):
            following = []
            for triangle in frontier:
                for k in range(3):
                    other = int(twin[3 * triangle + k])
                    if other < 0:
                        continue
                    neighbour = other // 3
                    if neighbour in parent:
                        continue
                    parent[neighbour] = triangle
                    if neighbour == goal:
                        walk = [goal]
                        while parent[walk[-1]] != -1:
                            walk.append(parent[walk[-1]])
                        return walk[::-1]
                    following.append(neighbour)
            frontier = following
            if not frontier:
                break
        return self.initial_sleeve(source, target) if search else None

    # -- unfolding and the funnel ----------------------------------------------------------------
    def unfold(self, sleeve, like=None):
        """The sleeve laid out in the plane: per triangle its three corners as complex numbers,
        in mesh corner order (a list of lists), and the portals between consecutive triangles
        (see `Portals`). The first triangle is placed from its edge lengths (`_placed_alone`)
        and each next one across the edge it shares with the one before (`_laid_beyond`), so
        the two keep the same coordinates for that edge's ends (the funnel compares points for
        equality along a run of triangles round a vertex).

        `like`, a sleeve unfolded before (sleeve, corners, portals), lends its layout: to the
        triangles the two have in common at the start (or else to their longest common run),
        as it is, and to those they have in common at the end, moved rigidly to where the new
        layout meets them. A reroute or a trial changes a sleeve round a few bends, and a warm
        start joins a few triangles to the ends of a path found before: only those triangles
        are laid out again. Plain Python: the sleeves are a few dozen to a few hundred
        triangles, where numpy's per-call cost is most of the work."""
        sleeve = [int(t) for t in sleeve]
        start, corners, gates = self._lent_run(sleeve, like)
        vertex_at = self.mesh.triangles.item
        if start:
            # lay out the triangles before the lent run backwards from it
            before, before_gates, row = [], [], corners[0]
            for j in range(start - 1, -1, -1):
                later = sleeve[j + 1]
                placed, k = self._laid_beyond(row, later, sleeve[j])
                base = 3 * later
                before_gates.append((vertex_at(base + k), vertex_at(base + (k + 1) % 3),
                                     (row[k].real, row[k].imag), (row[(k + 1) % 3].real, row[(k + 1) % 3].imag)))
                before.append(placed)
                row = placed
            corners, gates = before[::-1] + corners, before_gates[::-1] + gates
        tail, old_at = self._lent_tail(sleeve, like, len(corners))
        row, triangle = corners[-1], sleeve[len(corners) - 1]
        for following in sleeve[len(corners):len(sleeve) - tail]:
            placed, k = self._laid_beyond(row, triangle, following)
            base = 3 * triangle
            left, right = row[(k + 1) % 3], row[k]
            gates.append((vertex_at(base + (k + 1) % 3), vertex_at(base + k), (left.real, left.imag), (right.real, right.imag)))
            corners.append(placed)
            row, triangle = placed, following
        if tail:
            self._moved_tail(sleeve, corners, gates, like, old_at, tail)
        return corners, Portals(len(gates), gates=gates)

    def _laid_beyond(self, row, triangle, other):
        """`other`, a neighbour of `triangle` (laid out at `row`), laid out across the edge they
        share: (its corners, the corner of `triangle` where that edge starts)."""
        twin_at, base = self.topo.twin.item, 3 * triangle
        k = 0
        while twin_at(base + k) // 3 != other:
            k += 1
            if k == 3:
                raise ManifoldError(f"geodesic: triangles {triangle} and {other} are not adjacent")
        right, left = row[k], row[(k + 1) % 3]
        crossed = self._across(base + k, right, left)
        if crossed is None:
            # an edge whose length underflowed to zero gives no direction to place the next
            # corner by: carry on straight from the third corner through it
            entry = twin_at(base + k) % 3
            away = right - row[(k + 2) % 3]
            away = away / abs(away) if away else 1.0
            third = right + self.mesh.edge_length.item(3 * other + (entry + 2) % 3) * away
        else:
            _, entry, third = crossed
        placed = [0j, 0j, 0j]
        placed[entry], placed[(entry + 1) % 3], placed[(entry + 2) % 3] = left, right, third
        return placed, k

    def _lent_run(self, sleeve, like):
        """(where it starts in `sleeve`, corners, gates) of the run of `sleeve` that `like` (see
        `unfold`) holds in the same order: the one at its start, else the longest; or the first
        triangle placed alone."""
        if like is not None:
            old, old_corners, old_portals = like
            # the start's run when there is one, else the longest (a dict only then: a warm start)
            where = {sleeve[0]: old.index(sleeve[0])} if sleeve[0] in old else \
                {triangle: i for i, triangle in enumerate(old)}
            best = (0, 0, 0)                                     # length, start, start in old
            j = 0
            while j < len(sleeve):
                at = where.get(sleeve[j])
                if at is None:
                    j += 1
                    continue
                common, limit = 1, min(len(sleeve) - j, len(old) - at)
                while common < limit and sleeve[j + common] == old[at + common]:
                    common += 1
                if common > best[0]:
                    best = (common, j, at)
                if j == 0:
                    break                                        # the start's run is taken
                j += common
            common, start, at = best
            if common:
                return start, old_corners[at:at + common], old_portals.gates[at:at + common - 1]
        return 0, [self._placed_alone([sleeve[0]])[0].tolist()], []

    @staticmethod
    def _lent_tail(sleeve, like, head):
        """How many triangles at the end of `sleeve`, after its first `head`, `like` holds in the
        same order and past a triangle of its own (that one is laid out, the rest moved), and
        where the last of them sits in `like`."""
        if like is None:
            return 0, -1
        old = like[0]
        if sleeve[-1] not in old:
            return 0, -1
        at = len(old) - 1 - old[::-1].index(sleeve[-1])
        common, limit = 0, min(len(sleeve) - head, at + 1)
        while common < limit and sleeve[-1 - common] == old[at - common]:
            common += 1
        return max(common - 1, 0), at

    def _moved_tail(self, sleeve, corners, gates, like, at, count):
        """Append the corners and gates of the last `count` triangles of `sleeve`, the last of
        them at index `at` in `like`, moved rigidly from there onto `corners` (whose last
        triangle, the one before them, was laid out again). A vertex keeps one position along
        a run of triangles round it, across the join as everywhere: the funnel compares the
        gates' points, and a later layout that borrows these continues from the corners."""
        _, old_corners, old_portals = like
        old_row, row = old_corners[at - count], corners[-1]
        spans = [abs(old_row[i] - old_row[i - 1]) for i in range(3)]
        i = spans.index(max(spans))
        turn = (row[i] - row[i - 1]) / (old_row[i] - old_row[i - 1]) if spans[i] > 0 else 1.0
        turn = turn / abs(turn) if turn else 1.0
        shift = row[i] - turn * old_row[i]
        vertex_at, first = self.mesh.triangles.item, len(corners)
        # the joined triangle's vertices, while their runs last into the moved triangles
        kept = {vertex_at(3 * sleeve[first - 1] + j): row[j] for j in range(3)}
        old_rows, old_gates = old_corners[at - count + 1:at + 1], old_portals.gates[at - count:at]
        m = 0
        while kept and m < count:
            a, b, c = old_rows[m]
            moved = [turn * a + shift, turn * b + shift, turn * c + shift]
            ids = [vertex_at(3 * sleeve[first + m] + j) for j in range(3)]
            moved = [kept.get(v, z) for v, z in zip(ids, moved)]
            kept = {v: z for v, z in zip(ids, moved) if v in kept}
            left_vertex, right_vertex, _, _ = old_gates[m]
            left, right = moved[ids.index(left_vertex)], moved[ids.index(right_vertex)]
            gates.append((left_vertex, right_vertex, (left.real, left.imag), (right.real, right.imag)))
            corners.append(moved)
            m += 1
        # the rest as they were, moved: the gates' points by the same arithmetic as complex
        # numbers (so they equal the corners bit for bit), written out on the tuples
        corners.extend([turn * a + shift, turn * b + shift, turn * c + shift] for a, b, c in old_rows[m:])
        cos, sin, x, y = turn.real, turn.imag, shift.real, shift.imag
        gates.extend((left_vertex, right_vertex, (cos * lx - sin * ly + x, cos * ly + sin * lx + y),
                      (cos * rx - sin * ry + x, cos * ry + sin * rx + y))
                     for left_vertex, right_vertex, (lx, ly), (rx, ry) in old_gates[m:])

    def _placed_alone(self, triangles):
        """Each triangle's corners placed in its own plane (`MeshSurface.frames`), as complex
        numbers (n, 3): corner 0 at 0, corner 1 on the positive real axis, corner 2 above it
        (triangles are counter-clockwise about their normals)."""
        length, x, y = self.mesh.frames[3 * np.asarray(triangles, dtype=np.int64)].T
        local = np.zeros((len(length), 3), dtype=np.complex128)
        local[:, 1] = length
        local[:, 2] = x + 1j * y
        return local

    def funnel(self, start, end, portals):
        """Shortest path through the portals (the 'simple stupid funnel') from `start` to `end`
        (complex): a list of (2D point (x, y), vertex id or −1, portal index). The turn tests
        are written out: this loop runs once per portal of every sleeve tried."""
        start, end = (start.real, start.imag), (end.real, end.imag)
        gates = [(-1, -1, start, start)] + portals.gates + [(-1, -1, end, end)]
        last_gate = len(gates) - 1
        path = [(start, -1, -1)]
        apex = left = right = start
        apex_i = left_i = right_i = 0
        left_v = right_v = -1
        i = 1
        while i < len(gates):
            new_left_v, new_right_v, new_left, new_right = gates[i]
            ax, ay = apex
            # tighten the right side: new_right not to the right of the apex→right ray
            nx, ny = new_right[0] - ax, new_right[1] - ay
            if (right[0] - ax) * ny - (right[1] - ay) * nx >= 0:
                if right == apex or (left[0] - ax) * ny - (left[1] - ay) * nx < 0:
                    right, right_i, right_v = new_right, i, new_right_v
                else:
                    if left_i == last_gate:
                        break
                    if left != apex:
                        path.append((left, left_v, left_i - 1))
                    apex, apex_i = left, left_i
                    right, right_i, right_v = apex, apex_i, left_v
                    i = apex_i + 1
                    continue
            # tighten the left side: new_left not to the left of the apex→left ray
            nx, ny = new_left[0] - ax, new_left[1] - ay
            if (left[0] - ax) * ny - (left[1] - ay) * nx <= 0:
                if left == apex or (right[0] - ax) * ny - (right[1] - ay) * nx > 0:
                    left, left_i, left_v = new_left, i, new_left_v
                else:
                    if right_i == last_gate:
                        break
                    if right != apex:
                        path.append((right, right_v, right_i - 1))
                    apex, apex_i = right, right_i
                    left, left_i, left_v = apex, apex_i, right_v
                    i = apex_i + 1
                    continue
            i += 1
        path.append((end, -1, len(portals)))
        return path

    # -- locally shortest -------------------------------------------------------------------------
    def _way_round(self, sleeve, first, last, vertex):
        """The triangles from sleeve[first] to sleeve[last] around `vertex` the other way from
        the sleeve's own run between them, or None if the boundary blocks it."""
        forward = self._turn(self._corner(sleeve[first], vertex), clockwise=False) // 3
        return self._walk(vertex, sleeve[first], sleeve[last], clockwise=forward == sleeve[first + 1])[0]

    @staticmethod
    def _replaced(sleeve, changes):
        """The sleeve with each non-overlapping run sleeve[first..last] replaced by its way."""
        for first, last, way in sorted(changes, reverse=True):
            sleeve = sleeve[:first] + way + sleeve[last + 1:]
        return _without_backtracking(sleeve)

    def _view(self, sleeve, corners):
        return self.mesh.triangles[sleeve].tolist(), corners, self.mesh.corner_angle[sleeve].tolist()

    def _far_side_angle(self, view, path, k):
        """At bend k of the path (a vertex), the surface angle on the side away from the sleeve,
        and the sleeve run around that vertex. `view` is the sleeve as Python lists (this runs at
        every bend of every reroute): its triangles' vertices, 2D corners and corner angles."""
        rows, _, angles = view
        vertex = path[k][1]
        first, last = _run_at(rows, vertex, path[k][2])
        inward = _wedge_offset(view, first, vertex, path[k - 1][0], first_side=True)
        outward = _wedge_offset(view, last, vertex, path[k + 1][0], first_side=False)
        around = 0.0
        for j in range(first, last + 1):
            around += angles[j][rows[j].index(vertex)]
        return self.mesh.angle_sum.item(vertex) - (around - inward - outward), first, last

    def _locally_shortest(self, sleeve, source, target, max_reroutes=10000, walk=False, walk_first=False, like=None):
        """Reroute until every bend is locally shortest. Returns (length, sleeve, corners, portals,
        path, source, target). With `walk`, the straight line between the ends in the first
        unfolding is walked when the first path needs rerouting, or at once with `walk_first`
        (`_straight_sleeve`): where it reaches the target straight and shorter, that is the path;
        where it can be walked but bends, its sleeve replaces the first one. `like`, a sleeve
        unfolded before, lends its layout to the first unfolding (see `unfold`); each later one
        borrows the one before.

        Every reroute must shorten the path. One that does not (a far-side angle misread where
        bends crowd together) is undone and its vertices are left as they are, so the loop
        cannot cycle."""
        mesh = self.mesh
        kept, settled, changes, walked = None, set(), [], None
        for reroutes in range(max_reroutes):
            sleeve, source, target = self._trim_ends(sleeve, source, target)
            corners, portals = self.unfold(sleeve, like)
            if walk and walk_first:
                walk, (walked, line) = False, self._walked(sleeve, corners, source, target)
                if line is not None:
                    return line                    # straight in its sleeve: locally shortest
            path = self.funnel(_in_plane(source, corners[0]), _in_plane(target, corners[-1]), portals)
            length = sum(math.dist(a[0], b[0]) for a, b in zip(path[:-1], path[1:]))
            if kept is not None and length >= kept[0] * (1 - 1e-15):
                settled.update(vertex for _, _, _, vertex in changes)
                length, sleeve, corners, portals, path, source, target = kept
            kept = (length, sleeve, corners, portals, path, source, target)
            # reroute round every bend that is not locally shortest at once (their runs do not
            # overlap), then unfold again
            changes, reach = [], -1
            view = self._view(sleeve, corners)
            for k in range(1, len(path) - 1):
                vertex = path[k][1]
                if vertex < 0 or vertex in settled or mesh.topology.is_boundary_vertex.item(vertex):
                    continue
                far, first, last = self._far_side_angle(view, path, k)
                if far < math.pi - ANGLE_SLACK and first > reach:
                    way = self._way_round(sleeve, first, last, vertex)
                    if way is not None:
                        changes.append((first, last, way, vertex))
                        reach = last
            if not changes:
                return kept
            like = (sleeve, corners, portals)
            if walk:
                walk, (walked, line) = False, self._walked(sleeve, corners, source, target, shorter_than=length)
                if line is not None:
                    return line
            if walked is not None:
                # tighten the walked sleeve next; if its path is not shorter, the loop comes back
                # to this one and reroutes it (with nothing settled)
                sleeve, changes, walked = walked, [], None
                continue
            sleeve = self._replaced(sleeve, [change[:3] for change in changes])
        raise ManifoldError("geodesic: no locally shortest path found within the reroute limit")

    def path(self, source, target, guide=None, exact=True):
        """The shortest geodesic from surface point `source` (4,) to `target` (4,).

        `exact`: the shortest of all paths, certified by the exact search (`exact_paths`).
        Otherwise a locally shortest one: `guide`, a stretch of a path found before that this one
        runs close to (see GeodesicPath.stretch), warm-starts it (its sleeve, joined to the new
        end points by the fewest triangles); without a guide it starts from the graph search's
        sleeve."""
        mesh = self.mesh
        source, target = np.asarray(source, dtype=np.float64), np.asarray(target, dtype=np.float64)
        if mesh.component[int(source[0])] != mesh.component[int(target[0])]:
            raise ManifoldError("geodesic: the two points lie on different connected components")
        if exact:
            return self.exact_paths(source[None], target[None])[0]
        if guide is not None:
            start, triangles, end, straight, layout = guide
            head, tail = self._nearby_sleeve(source, start), self._nearby_sleeve(end, target)
            sleeve = head + triangles[1:] + tail[1:]
            # a straight guide whose ends moved may walk the new line (a guide between the same
            # points, a part of a path, holds its line already); it walks at once when an end
            # left the guide's end triangle, where the line mostly leaves the joined sleeve
            walk = straight and not (self._same_point(source, start) and self._same_point(target, end))
            best = self._locally_shortest(_without_loops(sleeve), source, target, walk=walk,
                                          walk_first=len(head) > 1 or len(tail) > 1, like=layout)
        else:
            best = self._locally_shortest(self.initial_sleeve(source, target), source, target, walk=True,
                                          walk_first=True)
        _, sleeve, corners, portals, path, source, target = best
        found = self._pieces(sleeve, portals, path, source, target)
        found.layout = (sleeve, corners, portals)
        return found

    def exact_paths(self, sources, targets):
        """The shortest paths between many pairs of surface points (n, 4), found together by the
        exact search (`exact.ExactGeodesics`): each in the sleeve its windows crossed, by the
        funnel. A pair and its reverse give one path, walked both ways: the search runs from the
        end whose coordinates sort first."""
        sources, targets = np.asarray(sources, dtype=np.float64), np.asarray(targets, dtype=np.float64)
        flip = np.array([tuple(b.tolist()) < tuple(a.tolist()) for a, b in zip(sources, targets)], dtype=bool)
        starts, ends = np.where(flip[:, None], targets, sources), np.where(flip[:, None], sources, targets)
        found = []
        for certificate, reverse in zip(self.mesh.exact_geodesics.solve_many(starts, ends), flip.tolist()):
            path = self._certified(certificate)
            found.append(self.reversed(path) if reverse else path)
        return found

    def reversed(self, path):
        """The same path walked from its end to its start."""
        triangles, starts, ends, lengths = path.triangles[::-1], path.end[::-1], path.start[::-1], path.lengths[::-1]
        return GeodesicPath(triangles.copy(), starts.copy(), ends.copy(), lengths.copy(),
                            self._first_direction(triangles, starts, ends, lengths), bends=path.bends)

    def _certified(self, certificate):
        """The GeodesicPath of an exact search's certificate: the funnel's path through its sleeve
        (no longer than the search's path, which lies in that sleeve, and no shorter than the
        shortest: the same length)."""
        sleeve = certificate.sleeve
        corners, portals = self.unfold(sleeve)
        path = self.funnel(_in_plane(certificate.source, corners[0]), _in_plane(certificate.target, corners[-1]),
                           portals)
        found = self._pieces(sleeve, portals, path, certificate.source, certificate.target)
        found.layout = (sleeve, corners, portals)
        return found

    def _trim_ends(self, sleeve, source, target):
        """Start in the last sleeve triangle that still contains the source point (it may sit on a
        vertex or edge shared by the first few) and end in the first that contains the target."""
        while len(sleeve) > 1:
            moved = _express_in(self.mesh, source, sleeve[1])
            if moved is None:
                break
            sleeve, source = sleeve[1:], moved
        while len(sleeve) > 1:
            moved = _express_in(self.mesh, target, sleeve[-2])
            if moved is None:
                break
            sleeve, target = sleeve[:-1], moved
        return sleeve, source, target

    def _pieces(self, sleeve, portals, path, source, target):
        """Cut the 2D path into one straight piece per sleeve triangle, in its barycentrics. The
        path bends only at vertices, which sit on portals, so inside a triangle it is straight;
        it meets each portal (an edge the two triangles share) a fraction of the way from the
        edge's left end to its right, which gives its barycentrics in both triangles."""
        mesh = self.mesh
        n = len(sleeve)
        points = np.array([point for point, _, _ in path])
        starts, ends = np.zeros((n, 3)), np.zeros((n, 3))
        starts[0], ends[-1] = source[1:], target[1:]
        stations = np.empty((n + 1, 2))
        stations[0], stations[-1] = points[0], points[-1]
        if n > 1:
            left_vertex, right_vertex = portals.vertices.T
            left, right = portals.ends[:, 0], portals.ends[:, 1]
            bends = np.array([index for _, _, index in path[1:-1]], dtype=np.int64)
            j = np.arange(n - 1)
            segment = np.searchsorted(bends, j, side="right")        # the path's segment across portal j
            fraction = _crossing_fractions(points[segment], points[segment + 1], left, right)
            if len(bends):
                # where the path bends at an end of this portal (path[segment] is then that bend)
                at_bend = (segment > 0) & (bends[np.maximum(segment - 1, 0)] == j)
                bend_vertex = np.array([vertex for _, vertex, _ in path])[segment]
                fraction = np.where(at_bend, (bend_vertex == right_vertex).astype(np.float64), fraction)
            stations[1:-1] = left + fraction[:, None] * (right - left)
            rows = mesh.triangles[np.asarray(sleeve, dtype=np.int64)]
            for weights, corners in ((ends[:-1], rows[:-1]), (starts[1:], rows[1:])):
                weights[j, np.argmax(corners == left_vertex[:, None], axis=1)] = 1.0 - fraction
                weights[j, np.argmax(corners == right_vertex[:, None], axis=1)] = fraction
        lengths = np.linalg.norm(np.diff(stations, axis=0), axis=1)
        sleeve = np.array(sleeve)
        return GeodesicPath(sleeve, starts, ends, lengths, self._first_direction(sleeve, starts, ends, lengths),
                            bends=len(path) - 2)

    def _first_direction(self, triangles, starts, ends, lengths):
        """The unit 3D direction of a path's first piece of nonzero length (see GeodesicPath)."""
        nonzero = np.flatnonzero(lengths > 0)
        k = int(nonzero[0]) if len(nonzero) else 0
        direction = (ends[k] - starts[k]) @ self.mesh.vertices[self.mesh.triangles[triangles[k]]]
        norm = np.linalg.norm(direction)
        return direction / norm if norm > 0 else direction

    def part(self, path, low, high):
        """The part of `path` (a GeodesicPath) between arc-length fractions low ≤ high, as a path
        of its own: a part of a shortest path is the shortest path between its points."""
        first, at_first = path._piece_at(low)
        last, at_last = path._piece_at(high)
        pieces = slice(first, last + 1)
        triangles, starts, ends = path.triangles[pieces].copy(), path.start[pieces].copy(), path.end[pieces].copy()
        lengths = path.lengths[pieces].copy()
        starts[0] = (1.0 - at_first) * path.start[first] + at_first * path.end[first]
        ends[-1] = (1.0 - at_last) * path.start[last] + at_last * path.end[last]
        if first == last:
            lengths[0] *= at_last - at_first
        else:
            lengths[0] *= 1.0 - at_first
            lengths[-1] *= at_last
        # it passes a vertex where pieces end at one (a run of them, round the vertex's fan)
        at_vertex = np.max(ends[:-1], axis=1) >= 1.0
        bends = int(np.count_nonzero(at_vertex[1:] & ~at_vertex[:-1])) + int(at_vertex[:1].sum())
        return GeodesicPath(triangles, starts, ends, lengths, self._first_direction(triangles, starts, ends, lengths),
                            bends=bends)

    # -- many straight paths at once -------------------------------------------------------------
    def shoot(self, sources, targets, retries=2):
        """Straight paths for many pairs of surface points at once (sources, targets: (n, 4), each
        inside a triangle; a source in one of zero area has no plane to aim in and gives None):
        the line from each source along the 3D chord to its target, projected into the source's
        triangle, is walked across the triangles, all pairs in step with numpy; where it reaches
        the target's triangle but the segment between the ends, in the walk's own unfolding,
        misses an edge it crossed, it is aimed along that segment and walked again, up to
        `retries` times (shooting, as `_straight_sleeve` does for one pair). Returns per pair a
        GeodesicPath where the segment passes strictly inside every edge it crosses, a straight
        geodesic through no vertex (locally shortest); else None (the line met a vertex or the
        boundary, or ran past the target)."""
        sources, targets = np.asarray(sources, dtype=np.float64), np.asarray(targets, dtype=np.float64)
        first, goal = sources[:, 0].astype(np.int64), targets[:, 0].astype(np.int64)
        placed = self._placed_alone(first)
        start = np.sum(sources[:, 1:] * placed, axis=1)
        line = self._chord_in_frame(sources, targets)
        found = [None] * len(sources)
        todo = np.arange(len(sources))
        for _ in range(retries + 1):
            reached, crossings = self._walk_lanes(first[todo], placed[todo], start[todo], line[todo], goal[todo])
            own, straight = self._own_segments(targets[todo], start[todo], placed[todo], reached, crossings)
            sure = straight
            paths = self._lane_paths(sources[todo], targets[todo], start[todo], own, sure, crossings)
            for lane, path in zip(todo[sure].tolist(), paths):
                found[lane] = path
            again = reached & ~straight
            line[todo[again]] = own[again]
            todo = todo[again]
            if not len(todo):
                break
        return found

    def _frames(self, triangles):
        """The 3D axes (each (n, 3)) of the triangles' frames in `_placed_alone`: along the edge
        from corner 0 to corner 1, and the normal's turn of it towards corner 2."""
        corners = self.mesh.vertices[self.mesh.triangles[triangles]]
        along = corners[:, 1] - corners[:, 0]
        along /= np.linalg.norm(along, axis=1, keepdims=True)
        return along, np.cross(self.mesh.normal[triangles], along)

    def _chord_in_frame(self, sources, targets):
        """The 3D chord from each source to its target projected into the source triangle's plane,
        as a complex number in the frame of `_placed_alone`."""
        along, across = self._frames(sources[:, 0].astype(np.int64))
        chord = self.mesh.positions(targets) - self.mesh.positions(sources)
        return np.sum(chord * along, axis=1) + 1j * np.sum(chord * across, axis=1)

    def _walk_lanes(self, first, placed, start, line, goal):
        """Walk the lines from `start` along `line` (complex, in the first triangles' frames
        `placed`) across the triangles, one step for every lane at a time, until each reaches its
        `goal` triangle or fails as `_straight_sleeve` does (a vertex on the line, the boundary,
        half as far again as the target). Returns (which lanes reached their goal, the crossings:
        lane, entered triangle, the twin's corner index there, the edge's 2D ends left and right
        of the line and the triangle's third corner, each an array over every step of every
        lane, in lane order and each lane's in walking order)."""
        twin, edge_length, frames = self.topo.twin, self.mesh.edge_length, self.mesh.frames
        back = np.conj(line)
        reach2 = (line * back).real
        slack, beyond = 1e-12 * reach2, 1.5 * reach2
        side = (back[:, None] * (placed - start[:, None])).imag
        exits = (side < 0) & (np.roll(side, -1, axis=1) > 0)             # out across corner k → k + 1
        k = np.argmax(exits, axis=1)
        lanes = np.arange(len(first))
        right, left = placed[lanes, k], placed[lanes, (k + 1) % 3]
        reached = first == goal
        lane = np.flatnonzero(exits.any(axis=1) & (np.abs(side).min(axis=1) > slack) & ~reached)
        triangle, k, right, left = first[lane], k[lane], right[lane], left[lane]
        steps = []
        bound = 8 * int(math.sqrt(float(reach2.max(initial=0.0))) / self.mesh.typical_edge) + 64
        for _ in range(bound):
            if not len(lane):
                break
            half = 3 * triangle + k
            other, base = twin[half], edge_length[half]
            open_edge = (other >= 0) & (base > 0)
            other = np.where(open_edge, other, 0)
            entry = other % 3
            base = np.where(open_edge, base, 1.0)
            frame = frames[other]
            third = left + (right - left) * (frame[:, 1] + 1j * frame[:, 2]) / base
            triangle = other // 3
            steps.append((lane, triangle, entry, left, right, third))
            seen = back[lane] * (third - start[lane])               # along the line, and to its left
            arrived = open_edge & (triangle == goal[lane])
            failed = ~open_edge | (np.abs(seen.imag) <= slack[lane]) | (seen.real > beyond[lane])
            reached[lane[arrived]] = True
            turn_left = seen.imag > 0
            k = np.where(turn_left, (entry + 1) % 3, (entry + 2) % 3)
            left, right = np.where(turn_left, third, left), np.where(turn_left, right, third)
            going = ~(arrived | failed)
            lane, triangle, k, left, right = lane[going], triangle[going], k[going], left[going], right[going]
        if not steps:
            return reached, tuple(np.zeros(0, dtype) for dtype in (np.int64,) * 3 + (np.complex128,) * 3)
        columns = [np.concatenate(column) for column in zip(*steps)]
        order = np.argsort(columns[0], kind="stable")
        return reached, tuple(column[order] for column in columns)

    def _own_segments(self, targets, start, placed, reached, crossings):
        """Per lane, the segment from the start to the target in the walk's own unfolding (complex)
        and whether it passes strictly inside every edge crossed (for lanes that reached the goal)."""
        lane, _, entry, left, right, third = crossings
        counts = np.bincount(lane, minlength=len(start))
        last = np.cumsum(counts) - 1
        corners = placed.copy()                               # the goal triangle's, in that unfolding
        walked = np.flatnonzero(counts)
        at = last[walked]
        corners[walked[:, None], (entry[at, None] + np.arange(3)) % 3] = np.stack([left[at], right[at], third[at]], axis=1)
        own = np.sum(targets[:, 1:] * corners, axis=1) - start
        back = np.conj(own)
        slack = 1e-12 * (own * back).real
        outside = ((back[lane] * (left - start[lane])).imag <= slack[lane]) | \
            ((back[lane] * (right - start[lane])).imag >= -slack[lane])
        misses = np.bincount(lane, weights=outside, minlength=len(start))
        return own, reached & (misses == 0) & (np.abs(own) > 0)

    def _lane_paths(self, sources, targets, start, own, straight, crossings):
        """GeodesicPaths of the straight lanes: one piece per triangle, meeting each crossed edge
        where the segment does, a fraction of the way from its left end to its right (those two
        weights are its barycentrics in both triangles)."""
        lane, triangle, entry, left, right, _ = crossings
        keep = straight[lane]
        lane, triangle, entry, left, right = lane[keep], triangle[keep], entry[keep], left[keep], right[keep]
        chosen = np.flatnonzero(straight)
        position = np.full(len(straight), -1)
        position[chosen] = np.arange(len(chosen))
        count = np.bincount(position[lane], minlength=len(chosen))     # crossings per chosen lane
        head = np.cumsum(count + 1) - (count + 1)                       # each lane's first piece
        owner = position[lane]
        step = np.arange(len(lane)) - np.repeat(np.cumsum(count) - count, count)
        entered = head[owner] + step + 1                                # the piece after each crossing
        back = np.conj(own[chosen])[owner]
        left_side = (back * (left - start[lane])).imag
        fraction = left_side / (left_side - (back * (right - start[lane])).imag)
        pieces = int(np.sum(count + 1))
        triangles = np.empty(pieces, dtype=np.int64)
        triangles[head], triangles[entered] = sources[chosen, 0].astype(np.int64), triangle
        begin, finish = np.zeros((pieces, 3)), np.zeros((pieces, 3))
        begin[head], finish[head + count] = sources[chosen, 1:], targets[chosen, 1:]
        begin[entered, entry], begin[entered, (entry + 1) % 3] = 1.0 - fraction, fraction
        exit_corner = self.topo.twin[3 * triangle + entry] % 3                # the crossed edge in the triangle before
        finish[entered - 1, (exit_corner + 1) % 3], finish[entered - 1, exit_corner] = 1.0 - fraction, fraction
        stations = np.empty(pieces + len(chosen), dtype=np.complex128)       # each lane's ends and crossings
        stations[head + np.arange(len(chosen))] = start[chosen]
        stations[entered + owner] = left + fraction * (right - left)
        stations[head + count + 1 + np.arange(len(chosen))] = start[chosen] + own[chosen]
        index = np.arange(pieces) + np.repeat(np.arange(len(chosen)), count + 1)
        lengths = np.abs(stations[index + 1] - stations[index])
        unit = own[chosen] / np.abs(own[chosen])
        along, across = self._frames(triangles[head])
        direction = unit.real[:, None] * along + unit.imag[:, None] * across
        return [GeodesicPath(triangles[h:h + c + 1].copy(), begin[h:h + c + 1].copy(), finish[h:h + c + 1].copy(),
                             lengths[h:h + c + 1].copy(), direction[j])
                for j, (h, c) in enumerate(zip(head.tolist(), count.tolist()))]

    def _same_point(self, p, q):
        """Whether two surface points are one position (to 1e-12 of the mesh's size)."""
        return float(self.mesh._gap(p, q)) <= 1e-12 * self.mesh.scale

    def _straight_sleeve(self, sleeve, corners, source, target, retries=2):
        """The triangles that the straight line from `source` towards `target` crosses, when it
        reaches the target: the sleeve of a path with no bends, found in one walk rather than by
        rerouting round one vertex at a time. The line's direction is read off `sleeve` unfolded
        (its `corners`), a sleeve close to it. An end at a vertex is joined by the narrower fan
        round it. None where the walk meets another vertex or the boundary, runs past the
        target, or an end lies inside an edge.

        Returns (the triangles, the straight path), the second a result of `_locally_shortest`
        when both ends lie inside triangles and the segment between them, in the walk's own
        unfolding, passes every edge it crosses strictly inside (else None): the path in that
        sleeve is then straight, with no funnel to run. A walk that reaches the target's
        triangle but whose segment misses a crossed edge (its direction came from a nearby
        sleeve) walks again, up to `retries` times, along the direction in its own unfolding:
        shooting, which settles in one or two walks where the path is straight. One that runs
        past the target beside it (or into the boundary beyond it) walks again from its own
        triangles joined to the target (`_rejoined`)."""
        inside_source, inside_target = np.count_nonzero(source[1:] > 0), np.count_nonzero(target[1:] > 0)
        if 2 in (inside_source, inside_target):
            return None
        # 2D points as complex numbers: the line runs from `start` along `line`, in the sleeve's
        # unfolding
        start = _in_plane(source, corners[0])
        line = _in_plane(target, corners[-1]) - start
        reach2 = line.real * line.real + line.imag * line.imag
        if reach2 == 0.0:
            return None
        left = self._leave_source(int(sleeve[0]), corners[0], source, start, line)
        if left is None:
            return None
        walked, (triangle, k, a, b) = left
        # the walk's own unfolding, kept while it starts inside its first triangle: per crossing
        # the twin's corner index and the 2D points of its edge's ends and its third corner
        placed = inside_source == 3
        crossings = []
        goal = int(target[0])
        goal_vertex = int(self.mesh.triangles[goal, int(np.argmax(target[1:]))]) if inside_target == 1 else -1
        vertex_at, back = self.mesh.triangles.item, line.conjugate()
        slack, beyond, passed = 1e-12 * reach2, 1.5 * reach2, None
        for _ in range(4 * len(sleeve) + 16):
            if triangle == goal:
                if not placed or inside_target != 3:
                    return walked, None
                unfolded, portals = self._walk_unfolding(walked, corners[0], crossings)
                straight = self._straight_line(walked, unfolded, portals, source, target)
                if straight is None and retries:
                    return self._straight_sleeve(walked, unfolded, source, target, retries - 1)
                return walked, straight
            crossed = self._across(3 * triangle + k, a, b)
            if crossed is None:                               # the boundary, maybe past the target
                return self._rejoined(walked, passed, source, target, retries if placed else 0)
            triangle, entry, c = crossed
            walked.append(triangle)
            crossings.extend((entry, b, a, c))
            if goal_vertex >= 0 and vertex_at(3 * triangle + (entry + 2) % 3) == goal_vertex:
                return walked + self._fan(goal_vertex, triangle, goal)[1:], None   # round it to its triangle
            seen = back * (c - start)                         # along the line, and to its left, times |d|
            turn, ahead = seen.imag, seen.real
            if passed is None and ahead > reach2:
                passed = len(walked)                          # as far as the target
            if triangle != goal and abs(turn) <= slack:
                return None                                   # through a vertex
            if triangle != goal and ahead > beyond:
                return self._rejoined(walked, passed, source, target, retries if placed else 0)
            if turn > 0:
                k, b = (entry + 1) % 3, c                     # out across a → c
            else:
                k, a = (entry + 2) % 3, c                     # out across c → b
        return None

    def _walk_unfolding(self, walked, first, crossings):
        """A walk's sleeve unfolded from what it recorded: corners and portals as `unfold` gives
        them. `first` is the first triangle's corners; per crossing, `crossings` holds the
        entered triangle's corner index of the edge's twin and the 2D points b, a of that edge
        (b left of the line) and the triangle's third corner c, flat (points as complex
        numbers)."""
        steps = np.array(crossings, dtype=np.complex128).reshape(-1, 4)
        entry = steps[:, 0].real.astype(np.int64)
        corners = np.empty((len(walked), 3), dtype=np.complex128)
        corners[0] = first
        corners[np.arange(1, len(walked))[:, None], (entry[:, None] + np.arange(3)) % 3] = steps[:, 1:]   # b, a, c
        halves = 3 * np.asarray(walked[1:], dtype=np.int64)
        triangles = self.mesh.triangles.ravel()
        vertices = np.stack([triangles[halves + entry], triangles[halves + (entry + 1) % 3]], axis=1)
        ends = np.ascontiguousarray(steps[:, 1:3]).view(np.float64).reshape(-1, 2, 2)
        return corners.tolist(), Portals(len(vertices), lambda: (vertices, ends))

    def _rejoined(self, walked, passed, source, target, retries):
        """For a walk that ran past the target beside it (`passed`: how many of its triangles
        reach the target's distance, or None if it did not get that far), `_straight_sleeve`
        again, with `retries` − 1, from those triangles joined to the target by the fewest
        triangles: a sleeve along the line that missed, so unfolded it aims much closer (the
        missing turn came from the curvature between the first sleeve and the line). None when
        no retries are left, or the walk passed the target more than a few triangles away: its
        line went elsewhere, round another side of something."""
        if passed is None or not retries:
            return None
        walked = walked[:passed]
        last = [walked[-1], 1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0]
        rest = self._nearby_sleeve(last, target, reach=REJOIN_REACH, search=False)
        if rest is None:
            return None
        joined = _without_loops(walked + rest[1:])
        return self._straight_sleeve(joined, self.unfold(joined)[0], source, target, retries - 1)

    def _walked(self, sleeve, corners, source, target, shorter_than=math.inf):
        """`_straight_sleeve` as (walked triangles or None, its straight path or None), the path
        kept only when shorter than `shorter_than`."""
        walked = self._straight_sleeve(sleeve, corners, source, target)
        if walked is None:
            return None, None
        triangles, line = walked
        return triangles, line if line is not None and line[0] < shorter_than else None

    def _straight_line(self, sleeve, corners, portals, source, target):
        """The straight path from `source` to `target` through a walked sleeve (its 2D corners and
        portals, see `_walk_unfolding`), as `_locally_shortest` returns it, or None when the
        segment does not pass strictly inside every portal."""
        start, end = _in_plane(source, corners[0]), _in_plane(target, corners[-1])
        if len(portals):
            direction = end - start
            ends = portals.ends - (start.real, start.imag)
            side = direction.real * ends[:, :, 1] - direction.imag * ends[:, :, 0]
            slack = 1e-12 * (direction.real * direction.real + direction.imag * direction.imag)
            if not (np.all(side[:, 0] > slack) and np.all(side[:, 1] < -slack)):
                return None
        start, end = (start.real, start.imag), (end.real, end.imag)
        path = [(start, -1, -1), (end, -1, len(portals))]
        return math.dist(start, end), sleeve, corners, portals, path, source, target

    def _across(self, half, a, b):
        """Cross half-edge `half`, placed in 2D from a to b (complex numbers), into its twin's
        triangle: (that triangle, the twin's corner index, the 2D position of the third corner,
        left of b → a, placed from the twin's frame), or None at the boundary or a zero-length
        edge."""
        other = self.topo.twin.item(half)
        if other < 0:
            return None
        frame = self.mesh.frames
        base = frame.item(3 * other)
        if base == 0.0:
            return None
        triangle, entry = divmod(other, 3)
        return triangle, entry, b + (a - b) * complex(frame.item(3 * other + 1), frame.item(3 * other + 2)) / base

    def _leave_source(self, triangle, corners, source, start, line):
        """Where the line from the source (2D, complex: from `start` along `line`) leaves its
        first triangle (its `corners`, complex): (the triangles so far, the state of the walk:
        triangle, exit half-edge's corner k, its 2D end points a right of the line and b left of
        it). From a vertex the line may leave through another triangle of its fan, found by
        turning round the vertex."""
        back = line.conjugate()
        slack = 1e-12 * (line.real * line.real + line.imag * line.imag)
        side = [(back * (p - start)).imag for p in corners]              # > 0: left of the line
        bary = source[1:]
        if np.count_nonzero(bary > 0) == 3:
            if min(abs(c) for c in side) <= slack:
                return None
            exits = [k for k in range(3) if side[k] < 0 < side[(k + 1) % 3]]
            if not exits:
                return None
            k = exits[0]
            return [triangle], (triangle, k, corners[k], corners[(k + 1) % 3])
        j = int(np.argmax(bary))                             # the source vertex's corner
        walked = [triangle]
        a, b = corners[(j + 1) % 3], corners[(j + 2) % 3]
        side_a, side_b = side[(j + 1) % 3], side[(j + 2) % 3]
        vertex = self.mesh.triangles.item(3 * triangle + j)
        for _ in range(int(self.vertex_offsets[vertex + 1] - self.vertex_offsets[vertex])):
            if min(abs(side_a), abs(side_b)) <= slack:
                return None                                   # along an edge from the vertex
            if side_a < 0 < side_b:                           # inside this triangle's corner
                return walked, (triangle, (j + 1) % 3, a, b)
            # a left of the line: turn clockwise across s → a; else counter-clockwise across b → s
            if side_a > 0:
                crossed = self._across(3 * triangle + j, start, a)
                if crossed is None:
                    return None
                triangle, entry, c = crossed
                j = (entry + 1) % 3
                a, b = c, a
            else:
                crossed = self._across(3 * triangle + (j + 2) % 3, b, start)
                if crossed is None:
                    return None
                triangle, entry, c = crossed
                j = entry
                a, b = b, c
            walked.append(triangle)
            side_a, side_b = (back * (a - start)).imag, (back * (b - start)).imag
        return None


class Portals:
    """A sleeve's portals, the edges between consecutive triangles, left and right as the sleeve
    is walked: `vertices` (k, 2) and their 2D `ends` (k, 2, 2), left then right, and `gates`,
    the same as the funnel reads them: (left vertex, right vertex, left 2D, right 2D) tuples.
    Given either `build`, which gives the vertices and ends when they are first read (a walk
    records its crossings in arrays), or the `gates` (an unfolding lays them out one by one)."""

    def __init__(self, count, build=None, gates=None):
        self.count, self._build = count, build
        if gates is not None:
            self.gates = gates                         # the cached property's value

    def __len__(self):
        return self.count

    @cached_property
    def _arrays(self):
        if self._build is not None:
            return self._build()
        # one array of (left vertex, right vertex, left x, y, right x, y) rows (vertex numbers
        # are exact in floats)
        rows = np.array([(lv, rv, lx, ly, rx, ry) for lv, rv, (lx, ly), (rx, ry) in self.gates], dtype=np.float64)
        rows = rows.reshape(-1, 6)
        return rows[:, :2].astype(np.int64), rows[:, 2:].reshape(-1, 2, 2)

    @property
    def vertices(self):
        return self._arrays[0]

    @property
    def ends(self):
        return self._arrays[1]

    @cached_property
    def gates(self):
        vertices, ends = self._arrays
        return list(zip(vertices[:, 0].tolist(), vertices[:, 1].tolist(), map(tuple, ends[:, 0].tolist()),
                        map(tuple, ends[:, 1].tolist())))


def _rolled(values, shift):
    """Per half-edge values moved `shift` places round each triangle: entry 3 t + k becomes
    the value of 3 t + (k + shift) % 3 (shift 1: the next half-edge, for a corner the edge
    opposite it)."""
    return np.roll(values.reshape(-1, 3), -shift, axis=1).ravel()


def _step_back(halves):
    """For half-edges h ≥ 0, the offset to the previous half-edge of the triangle (whose origin
    is the corner opposite h): −1, or +2 for the first of a triangle."""
    return np.where(halves % 3 == 0, 2, -1)


def _crossing_fractions(a, b, left, right):
    """How far along the portals left → right (k, 2) the segments a → b (k, 2) cross them, as a
    fraction of the portal clamped to [0, 1]; for a segment parallel to its portal, where a
    projects onto it."""
    edge, direction = right - left, b - a
    denominator = direction[:, 0] * edge[:, 1] - direction[:, 1] * edge[:, 0]
    offset = a - left
    numerator = direction[:, 0] * offset[:, 1] - direction[:, 1] * offset[:, 0]
    parallel = np.abs(denominator) < 1e-300
    length2 = np.sum(edge * edge, axis=1)
    along = np.sum(offset * edge, axis=1) / np.where(length2 > 0, length2, 1.0)
    return np.clip(np.where(parallel, along, numerator / np.where(parallel, 1.0, denominator)), 0.0, 1.0)


def _without_backtracking(sleeve):
    """Remove immediate returns (… a, b, a …) → (… a …) and repeats."""
    if not (any(map(operator.eq, sleeve, sleeve[1:])) or any(map(operator.eq, sleeve, sleeve[2:]))):
        return sleeve                          # the common case, found at C speed
    out = []
    for triangle in sleeve:
        if out and out[-1] == triangle:
            continue
        if len(out) >= 2 and out[-2] == triangle:
            out.pop()
            continue
        out.append(triangle)
    return out


def _without_loops(sleeve):
    """The sleeve with every stretch between two visits of one triangle cut out. A shortest path
    crosses a triangle once (inside it, it is straight), but the joins of a warm start to its
    guide can come back to a triangle, and a sleeve that winds round a vertex that way holds the
    path round it."""
    if len(set(sleeve)) == len(sleeve):
        return sleeve                          # the common case, found at C speed
    out, where = [], {}
    for triangle in sleeve:
        if triangle in where:
            for dropped in out[where[triangle] + 1:]:
                del where[dropped]
            del out[where[triangle] + 1:]
        else:
            where[triangle] = len(out)
            out.append(triangle)
    return out


def _run_at(rows, vertex, portal_index):
    """The maximal block of consecutive sleeve triangles (their vertex lists `rows`) around
    `vertex` that holds portal `portal_index` (between sleeve triangles portal_index and
    portal_index + 1)."""
    first = last = max(portal_index, 0)
    while first > 0 and vertex in rows[first - 1]:
        first -= 1
    while last + 1 < len(rows) and vertex in rows[last + 1]:
        last += 1
    return first, last


def _wedge_offset(view, j, vertex, toward, first_side):
    """Angle at `vertex` inside sleeve triangle j between its outer edge (the one not shared with
    the run's neighbour) and the direction to the 2D point `toward`."""
    rows, corners, angles = view
    row = rows[j]
    k = row.index(vertex)
    here = corners[j][k]
    # a run has two or more triangles, so the first has a successor and the last a predecessor
    shared = rows[j + 1] if first_side else rows[j - 1]
    after, before = (k + 1) % 3, (k + 2) % 3
    seen = (corners[j][before if row[after] in shared else after] - here).conjugate() * \
        (complex(toward[0], toward[1]) - here)
    angle = math.atan2(abs(seen.imag), seen.real)
    return min(max(angle, 0.0), angles[j][k])


def _in_plane(point, corners):
    """The 2D position (complex) of a surface point (4,) in its triangle laid out at `corners`
    (three complex numbers, in mesh corner order)."""
    a, b, c = point[1:].tolist()
    return a * corners[0] + b * corners[1] + c * corners[2]


def _vertex_point(triangle, corners, vertex):
    """The surface point at `vertex`, a corner of `triangle` (its vertex list `corners`)."""
    point = np.zeros(4)
    point[0] = triangle
    point[1 + corners.index(vertex)] = 1.0
    return point


def _express_in(mesh, point, triangle):
    """The same surface point in barycentrics of `triangle`, if it lies on that triangle's
    boundary (a shared vertex or edge), else None."""
    here, *bary = point.tolist()
    vertex_at = mesh.triangles.item
    support = [(vertex_at(3 * int(here) + i), weight) for i, weight in enumerate(bary) if weight > 0]
    corners = [vertex_at(3 * triangle + i) for i in range(3)]
    if not all(v in corners for v, _ in support):
        return None
    moved = [float(triangle), 0.0, 0.0, 0.0]
    for v, weight in support:
        moved[1 + corners.index(v)] = weight
    return np.array(moved)
