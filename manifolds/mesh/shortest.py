"""Exact shortest geodesics between surface points of a triangle mesh (Fig. 5 of the paper).

The path lives in a *sleeve*: a sequence of triangles, each sharing an edge with the next. A sleeve
unfolds isometrically into the plane, where the shortest path inside it is found by the funnel
algorithm; it is straight across every edge and bends only at sleeve vertices. Where it bends at
an interior vertex whose angle on the other side of the path is below π, the path is not locally
shortest: the sleeve is rerouted around that vertex the other way and the funnel runs again.
Every reroute shortens the path, so the loop ends with a locally shortest geodesic that passes a
vertex only where both its angles are at least π. The first sleeve follows the A* shortest edge
path, which puts the result in the homotopy class of the globally shortest path in practice.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ManifoldError
from .topology import stable_sort

#: Angles (radians) within this of π count as π when deciding whether a bend is locally shortest.
ANGLE_SLACK = 1e-9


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
        is straight in its unfolding: it passes no vertex)."""
        first, last = self._piece_at(low)[0], self._piece_at(high)[0]
        return (self.point_at(low), [int(t) for t in self.triangles[first:last + 1]], self.point_at(high),
                self.bends == 0)

    def _piece_at(self, fraction):
        """(piece index, fraction of that piece) at arc-length `fraction` of the path."""
        if fraction >= 1.0:
            return len(self.lengths) - 1, 1.0      # the last piece, past any of zero length
        cumulative = np.cumsum(self.lengths)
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

    def __init__(self, mesh, steiner=3):
        self.mesh = mesh
        topo = mesh.topology
        self.topo = topo
        self.steiner = int(steiner)
        vertex_count = len(mesh.vertices)
        # undirected edges: one id per half-edge pair, with its canonical half-edge
        h = np.arange(len(topo.origin))
        canonical = (topo.twin < 0) | (h < topo.twin)
        self.edge_half = h[canonical]
        numbered = np.cumsum(canonical) - 1                   # each canonical half-edge's id
        edge_id = np.where(canonical, numbered, numbered[topo.twin])
        self.edge_of_half = edge_id
        # a graph node is a vertex (id < V) or the s-th of `steiner` points on edge e
        # (id V + e * steiner + s); every triangle lists the nodes on its boundary
        # in its triangle, the j-th point of edge k sits at fraction (j + 1) / (steiner + 1) from
        # corner k to corner k + 1; ids count along the edge's canonical direction
        k = self.steiner
        nodes = np.empty((len(mesh.triangles), 3 + 3 * k), dtype=np.int64)
        nodes[:, :3] = mesh.triangles
        first = vertex_count + edge_id * k + np.where(canonical, 0, k - 1)
        step = np.where(canonical, 1, -1)
        steiner_ids = nodes[:, 3:].reshape(-1, 3, k)
        for j in range(k):
            steiner_ids[:, :, j] = (first + j * step).reshape(-1, 3)
        self.triangle_nodes = nodes
        weights = [np.eye(3)]
        for corner in range(3):
            fraction = (np.arange(k) + 1) / (k + 1)
            rows = np.zeros((k, 3))
            rows[:, corner], rows[:, (corner + 1) % 3] = 1 - fraction, fraction
            weights.append(rows)
        self.node_weights = np.concatenate(weights)           # (3 + 3k, 3)
        self._best = None                                     # A* costs, reused across queries
        order, _ = stable_sort(topo.origin, vertex_count)
        self.vertex_triangles = order // 3
        self.vertex_offsets = np.concatenate([[0], np.cumsum(np.bincount(topo.origin, minlength=vertex_count))])
        self.vertex_count = vertex_count

    def on(self, mesh):
        """These queries on another surface of the same connectivity (moved vertices): the graph
        tables are shared, the search state is not."""
        other = object.__new__(ShortestPaths)
        other.__dict__.update(self.__dict__)
        other.mesh, other._best = mesh, None                  # with it the search's parents
        return other

    # -- the first sleeve ------------------------------------------------------------------------
    def _node_triangles(self, node):
        if node < self.vertex_count:
            return self.vertex_triangles[self.vertex_offsets[node]:self.vertex_offsets[node + 1]]
        half = self.edge_half[(node - self.vertex_count) // self.steiner]
        twin = self.topo.twin[half]
        return [half // 3] if twin < 0 else [half // 3, twin // 3]

    def _triangle_node_positions(self, triangles):
        """Positions (m, 3 + 3k, 3) of the nodes on the boundaries of `triangles`."""
        corners = self.mesh.vertices[self.mesh.triangles[triangles]]
        return np.einsum("nc,mcx->mnx", self.node_weights, corners)

    def _ends(self, point):
        """Graph nodes a surface point reaches straight inside its triangle, their positions and
        distances: the vertex itself for a point at a vertex, else its triangle's boundary nodes."""
        triangle, bary = int(point[0]), point[1:]
        nodes = self.triangle_nodes[triangle]
        positions = self._triangle_node_positions([triangle])[0]
        if np.count_nonzero(bary > 0) == 1:
            corner = int(np.argmax(bary))
            return [int(nodes[corner])], positions[corner:corner + 1], [0.0], triangle
        distance = np.linalg.norm(positions - self.mesh.positions(point), axis=1)
        return nodes.tolist(), positions, distance.tolist(), triangle

    def _node_positions(self, nodes):
        """Positions (m, 3) of graph nodes: vertices, and Steiner points at fraction (s + 1) /
        (steiner + 1) along their edge's canonical half-edge."""
        nodes = np.asarray(nodes, dtype=np.int64)
        vertices = self.mesh.vertices
        out = np.empty((len(nodes), 3))
        on_vertex = nodes < self.vertex_count
        out[on_vertex] = vertices[nodes[on_vertex]]
        steiner = nodes[~on_vertex] - self.vertex_count
        half = self.edge_half[steiner // self.steiner]
        fraction = ((steiner % self.steiner + 1) / (self.steiner + 1))[:, None]
        out[~on_vertex] = (1 - fraction) * vertices[self.topo.origin[half]] + fraction * vertices[self.topo.target[half]]
        return out

    def _nodes_triangles(self, nodes):
        """The triangles (with repeats) that hold any of the graph nodes on their boundary."""
        nodes = np.asarray(nodes, dtype=np.int64)
        on_vertex = nodes[nodes < self.vertex_count]
        low, high = self.vertex_offsets[on_vertex], self.vertex_offsets[on_vertex + 1]
        counts = high - low
        fans = self.vertex_triangles[np.repeat(low - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())]
        half = self.edge_half[(nodes[nodes >= self.vertex_count] - self.vertex_count) // self.steiner]
        twin = self.topo.twin[half]
        return np.concatenate([fans, half // 3, twin[twin >= 0] // 3])

    def _graph_path(self, source, target, blocked=None):
        """Shortest path over vertices and Steiner points on edges (segments inside single
        triangles), from the source to the target, not crossing the triangles in `blocked` (a
        boolean mask). Returns the node list and, per step, a triangle holding it."""
        if self._best is None:
            count = self.vertex_count + self.steiner * len(self.edge_half)
            self._best = np.full(count, math.inf)
            self._parent = np.full(count, -1, dtype=np.int64)
            self._via = np.full(count, -1, dtype=np.int64)
        touched = []
        try:
            return self._search(source, target, touched, blocked)
        finally:
            for nodes in touched:
                self._best[nodes] = math.inf

    def _search(self, source, target, touched, blocked):
        """A* with the straight-line distance to the target as its bound, a bucket of nodes at a
        time: each round expands the waiting nodes whose bound lies within BUCKET edges of the
        lowest, and every triangle around them relaxes all pairs of its boundary nodes at once.
        A node waits again whenever its cost improves, so the result is the graph's shortest
        path; the rounds end when no waiting node can still beat the best cost to the target."""
        best, parent, via = self._best, self._parent, self._via
        t_pos = self.mesh.positions(target)
        finish_nodes, _, finish, _ = self._ends(target)
        finish_nodes, finish = np.asarray(finish_nodes, dtype=np.int64), np.asarray(finish, dtype=np.float64)
        start_nodes, _, start_cost, s_tri = self._ends(source)
        front = np.asarray(start_nodes, dtype=np.int64)
        best[front], parent[front], via[front] = start_cost, -1, s_tri
        touched.append(front)
        upper = float(np.min(best[finish_nodes] + finish))
        width = self.triangle_nodes.shape[1]
        slack = 1e-12 * self.mesh.scale
        step = self.BUCKET * self.mesh.typical_edge
        waiting = np.empty(0, dtype=np.int64)
        waiting_bound = np.empty(0)
        front_bound = best[front] + np.sqrt(np.sum((self._node_positions(front) - t_pos) ** 2, axis=1))
        while True:
            # expand the nodes whose bound lies within one bucket of the lowest (Δ-stepping), the
            # others wait; a waiting node improved since is in the front already
            waiting = np.concatenate([waiting, front])
            waiting_bound = np.concatenate([waiting_bound, front_bound])
            keep = waiting_bound < upper
            waiting, waiting_bound = waiting[keep], waiting_bound[keep]
            if not len(waiting):
                break
            now = waiting_bound <= waiting_bound.min() + step
            front = np.unique(waiting[now])
            waiting, waiting_bound = waiting[~now], waiting_bound[~now]
            triangles = np.unique(self._nodes_triangles(front))
            if blocked is not None:
                triangles = triangles[~blocked[triangles]]
            nodes = self.triangle_nodes[triangles]                           # (m, w)
            positions = self._triangle_node_positions(triangles)            # (m, w, 3)
            cost, source_node = self._relax(nodes, positions)
            reached = nodes.ravel()
            better = np.flatnonzero(cost < best[reached] - slack)
            if len(better) == 0:
                front, front_bound = front[:0], front_bound[:0]
                continue
            order = better[np.argsort(cost[better], kind="stable")]
            _, first = np.unique(reached[order], return_index=True)          # each node's cheapest
            better = order[first]
            improved = reached[better]
            best[improved] = cost[better]
            parent[improved] = source_node[better]
            via[improved] = triangles[better // width]
            touched.append(improved)
            upper = min(upper, float(np.min(best[finish_nodes] + finish)))
            front_bound = cost[better] + np.sqrt(np.sum((positions.reshape(-1, 3)[better] - t_pos) ** 2, axis=1))
            front = improved
        if not math.isfinite(upper):
            raise ManifoldError("geodesic: the two points lie on different connected components")
        answer = int(finish_nodes[np.argmin(best[finish_nodes] + finish)])
        nodes, triangles = [answer], []
        while parent[nodes[-1]] != -1:
            triangles.append(int(via[nodes[-1]]))
            nodes.append(int(parent[nodes[-1]]))
        return nodes[::-1], triangles[::-1]

    #: Width of the search's buckets, in typical edge lengths: nodes whose bound lies within one
    #: bucket of the lowest are expanded together.
    BUCKET = 0.5

    def _relax(self, nodes, positions, chunk=2048):
        """For the boundary nodes (m, w) of triangles at `positions` (m, w, 3): each node's
        cheapest cost through another node of the same triangle, and that node (both (m·w,))."""
        best = self._best
        cost, source = np.empty(nodes.size), np.empty(nodes.size, dtype=np.int64)
        width = nodes.shape[1]
        for first in range(0, len(nodes), chunk):
            block, at = nodes[first:first + chunk], positions[first:first + chunk]
            step = at[:, :, None] - at[:, None]
            gaps = np.sqrt(np.einsum("mijx,mijx->mij", step, step))
            through = best[block][:, :, None] + gaps                         # from node i to node j
            origin = np.argmin(through, axis=1)
            span = slice(first * width, (first + len(block)) * width)
            cost[span] = np.take_along_axis(through, origin[:, None], axis=1).ravel()
            source[span] = np.take_along_axis(block, origin, axis=1).ravel()
        return cost, source

    def _walk(self, vertex, from_triangle, to_triangle, step):
        """Triangles around `vertex` from one triangle to another (inclusive) in one rotational
        direction, or None where the boundary is in the way."""
        start = self._corner(from_triangle, vertex)
        run, corner = [from_triangle], start
        while run[-1] != to_triangle:
            corner = int(step(corner))
            if corner < 0 or corner == start:
                return None
            run.append(corner // 3)
        return run

    def _fan(self, vertex, from_triangle, to_triangle):
        """The narrower of the two ways around `vertex` between two of its triangles."""
        ways = [self._walk(vertex, from_triangle, to_triangle, step)
                for step in (self.topo.rotate, self.topo.rotate_back)]
        ways = [w for w in ways if w is not None]
        if not ways:
            raise ManifoldError(f"geodesic: triangles {from_triangle} and {to_triangle} do not share vertex {vertex}")
        return min(ways, key=lambda way: self._angle(vertex, way))

    def _angle(self, vertex, triangles):
        mesh = self.mesh
        return sum(float(mesh.corner_angle[t, list(mesh.triangles[t]).index(vertex)]) for t in triangles)

    def _corner(self, triangle, vertex):
        corners = self.mesh.triangles[triangle]
        k = int(np.flatnonzero(corners == vertex)[0])
        return 3 * triangle + k

    def initial_sleeve(self, source, target, blocked=None):
        """Triangles along the A* graph path: consecutive steps share an edge point (their
        triangles are neighbours) or a vertex (joined by the narrower fan around it)."""
        s_tri, t_tri = int(source[0]), int(target[0])
        if s_tri == t_tri:
            return [s_tri]
        nodes, steps = self._graph_path(source, target, blocked)
        sleeve = [s_tri]
        for node, triangle in zip(nodes, steps + [t_tri]):
            if triangle == sleeve[-1]:
                continue
            if node < self.vertex_count:
                way = self._fan(node, sleeve[-1], triangle)
            else:
                way = [sleeve[-1], triangle]
            sleeve.extend(t for t in way[1:] if t != sleeve[-1])
        return _without_backtracking(sleeve)

    def _nearby_sleeve(self, source, target, reach=64):
        """A sleeve between nearby points: the fewest triangles across edges (breadth first,
        at most `reach` deep), or the graph search's sleeve when they are farther apart."""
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
        return self.initial_sleeve(source, target)

    # -- unfolding and the funnel ----------------------------------------------------------------
    def _shared_half_edges(self, sleeve):
        """For each consecutive pair of sleeve triangles, the half-edge of the first whose twin
        lies in the second."""
        sleeve = np.asarray(sleeve, dtype=np.int64)
        halves = 3 * sleeve[:-1, None] + np.arange(3)
        twins = self.topo.twin[halves]
        shared = (twins >= 0) & (twins // 3 == sleeve[1:, None])
        missing = np.flatnonzero(~shared.any(axis=1))
        if len(missing):
            j = int(missing[0])
            raise ManifoldError(f"geodesic: triangles {sleeve[j]} and {sleeve[j + 1]} are not adjacent")
        return halves[np.arange(len(halves)), np.argmax(shared, axis=1)]

    def unfold(self, sleeve):
        """2D corner positions (len(sleeve), 3, 2), in mesh corner order, and the portals:
        for each consecutive pair, (left vertex, right vertex, left 2D, right 2D).

        Each triangle has a local placement from its edge lengths; the rigid motion from one
        triangle's placement to the next's is read off their shared edge, and the placements in
        the plane are the prefix compositions of those motions (as complex numbers z ↦ a z + b:
        a cumulative product and a cumulative sum), so no loop runs over the triangles."""
        sleeve = np.asarray(sleeve, dtype=np.int64)
        n = len(sleeve)
        a, b, c = self.mesh.edge_length.reshape(-1, 3)[sleeve].T           # |01|, |12|, |20|
        x = (a * a + c * c - b * b) / np.where(a > 0, 2 * a, 1.0)
        local = np.zeros((n, 3), dtype=np.complex128)
        local[:, 1] = a
        local[:, 2] = x + 1j * np.sqrt(np.maximum(c * c - x * x, 0.0))
        if n == 1:
            return local.view(np.float64).reshape(n, 3, 2), []
        half = self._shared_half_edges(sleeve)
        k = half % 3
        kt = self.topo.twin[half] % 3
        flat, base = local.ravel(), 3 * np.arange(n - 1)
        p, q = flat[base + k], flat[base + (k + 1) % 3]                  # the shared edge, in t's placement
        p_next, q_next = flat[base + 3 + (kt + 1) % 3], flat[base + 3 + kt]   # the same vertices in u's
        turn = (q - p) * np.conj(q_next - p_next)
        modulus = np.abs(turn)
        turn = np.divide(turn, modulus, out=np.ones_like(turn), where=modulus > 0)
        rotation, offset = np.ones(n, dtype=np.complex128), np.zeros(n, dtype=np.complex128)
        np.cumprod(turn, out=rotation[1:])
        np.cumsum(rotation[:-1] * (p - turn * p_next), out=offset[1:])
        placed = rotation[:, None] * local + offset[:, None]
        corners = placed.view(np.float64).reshape(n, 3, 2)
        # triangles are counter-clockwise, so crossing t's edge k → k + 1 has corner k + 1 on the left
        corner_vertex = self.mesh.triangles.ravel()
        left_v, right_v = corner_vertex[3 * sleeve[:-1] + (k + 1) % 3], corner_vertex[3 * sleeve[:-1] + k]
        # the funnel compares points for equality: a vertex on consecutive portals gets the
        # coordinates of its first placement in the run, not each triangle's rounding
        first_left, first_right = _run_starts(left_v), _run_starts(right_v)
        placed = placed.ravel()
        left = placed[3 * (first_left + 1) + kt[first_left]]
        right = placed[3 * (first_right + 1) + (kt[first_right] + 1) % 3]
        portals = list(zip(left_v.tolist(), right_v.tolist(), zip(left.real.tolist(), left.imag.tolist()),
                           zip(right.real.tolist(), right.imag.tolist())))
        return corners, portals

    def funnel(self, start, end, portals):
        """Shortest path through the portals (the 'simple stupid funnel'): a list of
        (2D point, vertex id or −1, portal index). The turn tests are written out: this loop
        runs once per portal of every sleeve tried."""
        start, end = (float(start[0]), float(start[1])), (float(end[0]), float(end[1]))
        gates = [(-1, -1, start, start)] + list(portals) + [(-1, -1, end, end)]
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
        return [(np.array(point), vertex, index) for point, vertex, index in path]

    # -- locally shortest -------------------------------------------------------------------------
    def _way_round(self, sleeve, first, last, vertex):
        """The triangles from sleeve[first] to sleeve[last] around `vertex` the other way from
        the sleeve's own run between them, or None if the boundary blocks it."""
        forward = int(self.topo.rotate(self._corner(sleeve[first], vertex))) // 3
        step = self.topo.rotate_back if forward == sleeve[first + 1] else self.topo.rotate
        return self._walk(vertex, sleeve[first], sleeve[last], step)

    @staticmethod
    def _replaced(sleeve, changes):
        """The sleeve with each non-overlapping run sleeve[first..last] replaced by its way."""
        for first, last, way in sorted(changes, reverse=True):
            sleeve = sleeve[:first] + way + sleeve[last + 1:]
        return _without_backtracking(sleeve)

    def _view(self, sleeve, corners):
        return self.mesh.triangles[sleeve].tolist(), corners.tolist(), self.mesh.corner_angle[sleeve].tolist()

    def _far_side_angle(self, view, path, k):
        """At bend k of the path (a vertex), the surface angle on the side away from the sleeve,
        and the sleeve run around that vertex. `view` is the sleeve as Python lists (this runs at
        every bend of every reroute): its triangles' vertices, 2D corners and corner angles."""
        rows, _, angles = view
        vertex = path[k][1]
        first, last = _run_at(rows, vertex, path[k][2])
        inward = _wedge_offset(view, first, vertex, path[k - 1][0], first_side=True)
        outward = _wedge_offset(view, last, vertex, path[k + 1][0], first_side=False)
        around = sum(angles[j][rows[j].index(vertex)] for j in range(first, last + 1))
        return self.mesh.angle_sum[vertex] - (around - inward - outward), first, last

    def _locally_shortest(self, sleeve, source, target, avoid=-1, max_reroutes=10000, walk=False):
        """Reroute until every bend is locally shortest. Returns (length, sleeve, corners, portals,
        path, source, target), or None if the path comes to touch the vertex `avoid`. With
        `walk`, a first path that needs rerouting is replaced by the sleeve of the straight line
        between the ends in the first unfolding, if that line can be walked (`_straight_sleeve`).

        Every reroute must shorten the path. One that does not (a far-side angle misread where
        bends crowd together) is undone and its vertices are left as they are, so the loop
        cannot cycle."""
        mesh = self.mesh
        kept, settled, changes = None, set(), []
        for _ in range(max_reroutes):
            sleeve, source, target = self._trim_ends(sleeve, source, target)
            corners, portals = self.unfold(sleeve)
            path = self.funnel(source[1:] @ corners[0], target[1:] @ corners[-1], portals)
            length = sum(math.dist(a[0], b[0]) for a, b in zip(path[:-1], path[1:]))
            if kept is not None and length >= kept[0] * (1 - 1e-15):
                settled.update(vertex for _, _, _, vertex in changes)
                length, sleeve, corners, portals, path, source, target = kept
            if any(vertex == avoid for _, vertex, _ in path[1:-1]):
                return None
            kept = (length, sleeve, corners, portals, path, source, target)
            # reroute round every bend that is not locally shortest at once (their runs do not
            # overlap), then unfold again
            changes, reach = [], -1
            view = self._view(sleeve, corners)
            for k in range(1, len(path) - 1):
                vertex = path[k][1]
                if vertex < 0 or vertex in settled or mesh.topology.is_boundary_vertex[vertex]:
                    continue
                far, first, last = self._far_side_angle(view, path, k)
                if far < math.pi - ANGLE_SLACK and first > reach:
                    way = self._way_round(sleeve, first, last, vertex)
                    if way is not None:
                        changes.append((first, last, way, vertex))
                        reach = last
            if not changes:
                return kept
            walked = self._straight_sleeve(sleeve, corners, source, target) if walk else None
            walk = False
            if walked is not None:
                # tighten the walked sleeve next; if its path is not shorter, the loop comes back
                # to this one and reroutes it (with nothing settled)
                sleeve, changes = walked, []
                continue
            sleeve = self._replaced(sleeve, [change[:3] for change in changes])
        raise ManifoldError("geodesic: no locally shortest path found within the reroute limit")

    def _other_classes(self, best):
        """Try passing vertices beside the path on their other side: a second geodesic there may
        be shorter. Keeps the shortest found.

        Unfolded around a vertex w of angle defect δ = 2π − Θ(w), the other way round w reaches
        the end point turned by δ about w. That moves the straight line from the start, where it
        passes w, by at most |δ| · a · b / L (a, b the distances from w to the ends, L the
        length), so a second straight path can only exist when w lies about that close to the
        path: only such vertices are tried, with a margin of 1.5."""
        mesh = self.mesh
        improved = True
        while improved:
            improved = False
            length, sleeve, corners, _, path, source, target = best
            view = self._view(sleeve, corners)
            bends = self._bend_runs(view, path)
            touched = {v for _, v, _ in path}
            polyline = np.array([p for p, _, _ in path])
            runs = {}
            for j, triangle in enumerate(sleeve):
                for k, vertex in enumerate(mesh.triangles[triangle].tolist()):
                    runs.setdefault(vertex, []).append((j, k))
            for vertex, places in runs.items():
                if vertex in touched or mesh.topology.is_boundary_vertex[vertex]:
                    continue
                defect = 2 * math.pi - mesh.angle_sum[vertex]
                j0, k0 = places[0]
                here = corners[j0, k0]
                lever = math.dist(here, polyline[0]) * math.dist(here, polyline[-1]) / max(length, 1e-300)
                if _distance_to_polyline(here, polyline) > 1.5 * abs(defect) * lever:
                    continue
                indices = [j for j, _ in places]
                if len(indices) < 2 or indices[-1] - indices[0] != len(indices) - 1:
                    continue
                way = self._way_round(sleeve, indices[0], indices[-1], vertex)
                if way is None:
                    continue
                # past a cone vertex the other geodesic must stay clear of it; past a saddle it
                # may run through it
                cone = defect > ANGLE_SLACK
                result = self._trial(best, view, bends, indices[0], indices[-1], way, avoid=vertex if cone else -1)
                if result is not None and result[0] < length * (1 - 1e-12):
                    best, improved = result, True
                    break
        return best

    def _trial(self, best, view, bends, first, last, way, avoid):
        """The locally shortest path from `best`'s sleeve with its run sleeve[first..last]
        replaced by `way`, or None if that path comes to touch `avoid` or is not shorter.

        A stretch of the path round the run is tightened first, alone, pinned at the second
        bends on either side of the run. When it still passes the nearer bends as before
        (through the same triangles), the bends outside see the same path, so the whole
        rerouted path is the old one with that stretch replaced: it is tightened whole only
        when that is shorter. Otherwise the stretch widens to twice as many bends. A stretch
        that comes to touch `avoid` is taken as the whole path's answer (in tests on rough
        spheres every such decision matched the whole path's)."""
        length, sleeve, _, _, path, source, target = best
        reach = 2
        while True:
            window = self._window(sleeve, view, bends, path, first, last, source, target, reach)
            if window is None:
                break
            start, end, window_source, window_target, keep_head, keep_tail, old_length = window
            stretch = sleeve[start:end + 1]
            piece = self._locally_shortest(self._replaced(stretch, [(first - start, last - start, way)]),
                                           window_source, window_target, avoid)
            if piece is None:
                return None
            if self._keeps_ends(piece, stretch, keep_head, keep_tail):
                if length - old_length + piece[0] >= length * (1 - 1e-12):
                    return None
                break
            reach *= 2
        return self._locally_shortest(self._replaced(sleeve, [(first, last, way)]), source, target, avoid)

    @staticmethod
    def _keeps_ends(piece, window, keep_head, keep_tail):
        """Whether the tightened window `piece` still bends first and last at the window's kept
        bends, reached through the same triangles: each is (vertex, how many of the window's
        triangles lead to it from the window's near end)."""
        sleeve, path = piece[1], piece[4]
        if len(path) < 3:
            return False
        if keep_head is not None:
            vertex, count = keep_head
            if path[1][1] != vertex or sleeve[:count] != window[:count]:
                return False
        if keep_tail is not None:
            vertex, count = keep_tail
            if path[-2][1] != vertex or sleeve[-count:] != window[-count:]:
                return False
        return True

    @staticmethod
    def _bend_runs(view, path):
        """(path index, sleeve run round its vertex) of every bend of the path."""
        rows = view[0]
        return [(k, _run_at(rows, vertex, index)) for k, (_, vertex, index) in enumerate(path) if 0 < k < len(path) - 1]

    def _window(self, sleeve, view, bends, path, first, last, source, target, reach):
        """The stretch of the path that a change of the sleeve run [first, last] is tried on:
        from the `reach`-th bend before the run to the `reach`-th after, each a vertex pinned
        in the window's end triangle (or the path's own end where there are fewer bends).
        Returns (start, end, window source, window target, kept head bend, kept tail bend, old
        length of the stretch), or None when the window would be the whole path. The kept
        bends are the next ones inwards: (vertex, how many of the window's triangles lead to
        it from the window's near end). `bends` are the path's bends (see `_bend_runs`)."""
        rows = view[0]
        before = [(k, run) for k, run in bends if run[1] < first]
        after = [(k, run) for k, run in bends if run[0] > last]
        if len(before) <= reach and len(after) <= reach:
            return None
        start, window_source, keep_head, head = 0, source, None, 0
        if len(before) > reach:
            (head, run), (inner, inner_run) = before[-reach - 1], before[-reach]
            start = run[1]
            window_source = _vertex_point(sleeve[start], rows[start], path[head][1])
            keep_head = (path[inner][1], max(inner_run[0] - start + 1, 1))   # runs may share triangles
        end, window_target, keep_tail, tail = len(sleeve) - 1, target, None, len(path) - 1
        if len(after) > reach:
            (inner, inner_run), (tail, run) = after[reach - 1], after[reach]
            end = run[0]
            window_target = _vertex_point(sleeve[end], rows[end], path[tail][1])
            keep_tail = (path[inner][1], max(end - inner_run[1] + 1, 1))
        old_length = sum(math.dist(path[k][0], path[k + 1][0]) for k in range(head, tail))
        return start, end, window_source, window_target, keep_head, keep_tail, old_length

    def path(self, source, target, guide=None):
        """The shortest geodesic from surface point `source` (4,) to `target` (4,).

        `guide`, a stretch of a path found before that this one runs close to (see
        GeodesicPath.stretch), warm-starts the search: its sleeve, joined to the new end points
        by the fewest triangles, replaces the global graph search and the tries of other routes
        (for curves sampled densely, where each path is close to one already found)."""
        mesh = self.mesh
        source, target = np.asarray(source, dtype=np.float64), np.asarray(target, dtype=np.float64)
        if mesh.component[int(source[0])] != mesh.component[int(target[0])]:
            raise ManifoldError("geodesic: the two points lie on different connected components")
        if guide is not None:
            start, triangles, end, straight = guide
            sleeve = self._nearby_sleeve(source, start) + triangles[1:] + self._nearby_sleeve(end, target)[1:]
            # a straight guide whose ends moved may walk the new line (a guide between the same
            # points, a part of a path, holds its line already)
            walk = straight and not (self._same_point(source, start) and self._same_point(target, end))
            best = self._locally_shortest(_without_loops(sleeve), source, target, walk=walk)
        else:
            best = self._other_classes(self._locally_shortest(self.initial_sleeve(source, target), source, target))
            best = self._other_route(best, source, target)
        _, sleeve, corners, portals, path, source, target = best
        return self._pieces(sleeve, corners, portals, path, source, target)

    def _other_route(self, best, source, target):
        """The best path found by a second graph search that may not use the middle of the first
        path's sleeve: routes on the other side of a hole, handle or bump, which the first
        search can miss when their lengths nearly tie.

        The search first keeps a ring of triangles clear of that middle too, so that it goes
        round whatever lies beside the path rather than along its edge; where that leaves no way
        (the ends hemmed in), it may pass next to the middle."""
        sleeve = best[1]
        if len(sleeve) < 8:
            return best
        triangles = self.mesh.triangles
        margin = len(sleeve) // 4
        inside = np.asarray(sleeve[margin:len(sleeve) - margin], dtype=np.int64)
        middle = np.zeros(len(triangles), dtype=bool)
        middle[inside] = True
        ring = np.zeros(len(triangles), dtype=bool)       # every triangle touching the middle
        ring[self._nodes_triangles(np.unique(triangles[inside]))] = True
        ring[[sleeve[0], sleeve[-1]]] = False
        for blocked in (ring, middle):
            try:
                detour = self.initial_sleeve(source, target, blocked)
            except ManifoldError:
                continue      # no way round
            other = self._other_classes(self._locally_shortest(detour, source, target))
            return other if other[0] < best[0] * (1 - 1e-12) else best
        return best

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

    def _pieces(self, sleeve, corners, portals, path, source, target):
        """Cut the 2D path into one straight piece per sleeve triangle, in its barycentrics: the
        path bends only at vertices, which sit on portals, so inside a triangle it is straight."""
        mesh = self.mesh
        points = np.array([point for point, _, _ in path])
        bends = np.array([index for _, _, index in path[1:-1]], dtype=np.int64)
        j = np.arange(len(portals))
        segment = np.searchsorted(bends, j, side="right")        # path segment across portal j
        stations = np.empty((len(portals) + 2, 2))
        stations[0], stations[-1] = points[0], points[-1]
        if len(portals):
            left = np.array([portal[2] for portal in portals])
            right = np.array([portal[3] for portal in portals])
            crossing = _crossings(points[segment], points[segment + 1], left, right)
            # where the path bends at this portal's end point, the station is that point
            at_bend = (segment > 0) & (bends[np.maximum(segment - 1, 0)] == j) if len(bends) else np.zeros(len(j), bool)
            stations[1:-1] = np.where(at_bend[:, None], points[segment], crossing)
        starts = _barycentric_many(corners, stations[:-1])
        ends = _barycentric_many(corners, stations[1:])
        starts[0], ends[-1] = source[1:], target[1:]
        lengths = np.linalg.norm(np.diff(stations, axis=0), axis=1)
        nonzero = np.flatnonzero(lengths > 0)
        k = int(nonzero[0]) if len(nonzero) else 0
        frame = mesh.vertices[mesh.triangles[sleeve[k]]]
        direction = (ends[k] - starts[k]) @ frame
        norm = np.linalg.norm(direction)
        return GeodesicPath(np.array(sleeve), starts, ends, lengths,
                            direction / norm if norm > 0 else direction, bends=len(path) - 2)

    def _same_point(self, p, q):
        """Whether two surface points are one position (to 1e-12 of the mesh's size)."""
        return self.mesh._gap(p, q) <= 1e-12 * self.mesh.scale

    def _straight_sleeve(self, sleeve, corners, source, target):
        """The triangles that the straight line from `source` towards `target` crosses, when it
        reaches the target's triangle: the sleeve of a path with no bends, found in one walk
        rather than by rerouting round one vertex at a time. The line's direction is read off
        `sleeve` unfolded (its `corners`), a sleeve close to it (a warm start's). None where the
        walk meets a vertex or the boundary, runs past the target, or an end lies on an edge."""
        if np.any(source[1:] <= 0) or np.any(target[1:] <= 0):
            return None
        sx, sy = source[1:] @ corners[0]
        tx, ty = target[1:] @ corners[-1]
        dx, dy = tx - sx, ty - sy
        reach2 = dx * dx + dy * dy
        if reach2 == 0.0:
            return None
        slack, beyond = 1e-12 * reach2, 1.5 * reach2
        side = [dx * (y - sy) - dy * (x - sx) for x, y in corners[0].tolist()]   # > 0: left of the line
        if min(abs(c) for c in side) <= slack:
            return None
        # the edge ahead runs from a corner right of the line to one left of it
        exits = [k for k in range(3) if side[k] < 0 < side[(k + 1) % 3]]
        if not exits:
            return None
        triangle, k = int(sleeve[0]), exits[0]
        (ax, ay), (bx, by) = corners[0][k].tolist(), corners[0][(k + 1) % 3].tolist()
        goal, twin, lengths = int(target[0]), self.topo.twin, self.mesh.edge_length
        walked = [triangle]
        for _ in range(4 * len(sleeve) + 16):
            half = 3 * triangle + k
            other = twin.item(half)
            if other < 0:
                return None
            triangle, entry = divmod(other, 3)
            walked.append(triangle)
            if triangle == goal:
                return walked
            # the neighbour: its corner `entry` is b, entry + 1 is a, and its third corner c
            # lies left of b → a, placed from the neighbour's edge lengths
            base = lengths.item(half)
            to_c = lengths.item(3 * triangle + (entry + 2) % 3)           # c → b
            from_a = lengths.item(3 * triangle + (entry + 1) % 3)         # a → c
            if base == 0.0:
                return None
            along = (to_c * to_c - from_a * from_a + base * base) / (2.0 * base)
            up = math.sqrt(max(to_c * to_c - along * along, 0.0))
            ux, uy = (ax - bx) / base, (ay - by) / base
            cx, cy = bx + along * ux - up * uy, by + along * uy + up * ux
            turn = dx * (cy - sy) - dy * (cx - sx)
            if abs(turn) <= slack or (cx - sx) * dx + (cy - sy) * dy > beyond:
                return None                                   # through a vertex, or past the target
            if turn > 0:
                k, bx, by = (entry + 1) % 3, cx, cy           # out across a → c
            else:
                k, ax, ay = (entry + 2) % 3, cx, cy           # out across c → b
        return None


def _run_starts(values):
    """For each entry, the index where its run of equal consecutive values starts."""
    change = np.concatenate([[True], values[1:] != values[:-1]])
    return np.maximum.accumulate(np.where(change, np.arange(len(values)), 0))


def _distance_to_polyline(point, polyline):
    """Smallest distance from a 2D point to a 2D polyline (k, 2)."""
    a, b = polyline[:-1], polyline[1:]
    edge = b - a
    length2 = np.sum(edge * edge, axis=1)
    s = np.clip(np.sum((point - a) * edge, axis=1) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + s[:, None] * edge - point, axis=1)))


def _crossings(a, b, left, right):
    """Where segments a→b (k, 2) meet the portals left→right (k, 2), clamped onto the portals."""
    edge, direction = right - left, b - a
    denominator = direction[:, 0] * edge[:, 1] - direction[:, 1] * edge[:, 0]
    offset = a - left
    numerator = direction[:, 0] * offset[:, 1] - direction[:, 1] * offset[:, 0]
    parallel = np.abs(denominator) < 1e-300
    s = np.clip(numerator / np.where(parallel, 1.0, denominator), 0.0, 1.0)
    return np.where(parallel[:, None], a, left + s[:, None] * edge)


def _barycentric_many(corners, points):
    """Barycentric coordinates (k, 3) of 2D points (k, 2) in 2D triangles (k, 3, 2), clipped onto
    the triangle and renormalised."""
    a = corners[:, 0]
    e1, e2 = corners[:, 1] - a, corners[:, 2] - a
    d = points - a
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    safe = np.where(det != 0, det, 1.0)
    v = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / safe
    w = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / safe
    bary = np.clip(np.stack([1.0 - v - w, v, w], axis=1), 0.0, None)
    scale = np.maximum(np.sum(e1 * e1, axis=1), np.sum(e2 * e2, axis=1))
    flat = ~(np.abs(det) > 1e-14 * scale)
    for k in np.flatnonzero(flat):
        # a zero-area triangle is a segment: place the point between its two farthest corners
        pairs = [(0, 1), (1, 2), (2, 0)]
        i, j = max(pairs, key=lambda ij: float(np.sum((corners[k, ij[1]] - corners[k, ij[0]]) ** 2)))
        span = corners[k, j] - corners[k, i]
        length2 = float(span @ span)
        t = 0.0 if length2 == 0 else min(max(float((points[k] - corners[k, i]) @ span) / length2, 0.0), 1.0)
        bary[k] = 0.0
        bary[k, i], bary[k, j] = 1.0 - t, t
    return bary / bary.sum(axis=1, keepdims=True)


def _without_backtracking(sleeve):
    """Remove immediate returns (… a, b, a …) → (… a …) and repeats."""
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
    hx, hy = corners[j][k]
    # a run has two or more triangles, so the first has a successor and the last a predecessor
    shared = rows[j + 1] if first_side else rows[j - 1]
    after, before = (k + 1) % 3, (k + 2) % 3
    ex, ey = corners[j][before if row[after] in shared else after]
    ex, ey, ax, ay = ex - hx, ey - hy, float(toward[0]) - hx, float(toward[1]) - hy
    angle = math.atan2(abs(ex * ay - ey * ax), ex * ax + ey * ay)
    return min(max(angle, 0.0), angles[j][k])


def _vertex_point(triangle, corners, vertex):
    """The surface point at `vertex`, a corner of `triangle` (its vertex list `corners`)."""
    point = np.zeros(4)
    point[0] = triangle
    point[1 + corners.index(vertex)] = 1.0
    return point


def _express_in(mesh, point, triangle):
    """The same surface point in barycentrics of `triangle`, if it lies on that triangle's
    boundary (a shared vertex or edge), else None."""
    here = int(point[0])
    bary = point[1:]
    support = [int(mesh.triangles[here, i]) for i in range(3) if bary[i] > 0]
    corners = list(mesh.triangles[triangle])
    if not all(v in corners for v in support):
        return None
    moved = np.zeros(3)
    for i in range(3):
        if bary[i] > 0:
            moved[corners.index(int(mesh.triangles[here, i]))] = bary[i]
    return np.concatenate([[triangle], moved])
