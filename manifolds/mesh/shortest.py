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

import heapq
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ManifoldError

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
        cumulative = np.cumsum(self.lengths)
        total = cumulative[-1] if len(cumulative) else 0.0
        if total <= 0.0:
            return np.concatenate([[self.triangles[0]], self.start[0]])
        goal = min(max(fraction, 0.0), 1.0) * total
        k = int(min(np.searchsorted(cumulative, goal), len(cumulative) - 1))
        before = cumulative[k] - self.lengths[k]
        s = 0.0 if self.lengths[k] <= 0 else (goal - before) / self.lengths[k]
        bary = (1.0 - s) * self.start[k] + s * self.end[k]
        return np.concatenate([[self.triangles[k]], bary])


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
        edge_id = np.empty(len(h), dtype=np.int64)
        edge_id[canonical] = np.arange(canonical.sum())
        paired = ~canonical
        edge_id[paired] = edge_id[topo.twin[paired]]
        self.edge_of_half = edge_id
        # a graph node is a vertex (id < V) or the s-th of `steiner` points on edge e
        # (id V + e * steiner + s); every triangle lists the nodes on its boundary
        # in its triangle, the j-th point of edge k sits at fraction (j + 1) / (steiner + 1) from
        # corner k to corner k + 1; ids count along the edge's canonical direction
        k = self.steiner
        along = np.where(canonical.reshape(-1, 3, 1), np.arange(k), k - 1 - np.arange(k))
        steiner_ids = vertex_count + edge_id.reshape(-1, 3)[:, :, None] * k + along
        self.triangle_nodes = np.concatenate([mesh.triangles, steiner_ids.reshape(len(mesh.triangles), -1)], axis=1)
        weights = [np.eye(3)]
        for corner in range(3):
            fraction = (np.arange(k) + 1) / (k + 1)
            rows = np.zeros((k, 3))
            rows[:, corner], rows[:, (corner + 1) % 3] = 1 - fraction, fraction
            weights.append(rows)
        self.node_weights = np.concatenate(weights)           # (3 + 3k, 3)
        self._best = None                                     # A* costs, reused across queries
        order = np.argsort(topo.origin, kind="stable")
        self.vertex_triangles = order // 3
        self.vertex_offsets = np.concatenate([[0], np.cumsum(np.bincount(topo.origin, minlength=vertex_count))])
        self.vertex_count = vertex_count

    def on(self, mesh):
        """These queries on another surface of the same connectivity (moved vertices): the graph
        tables are shared, the search state is not."""
        other = object.__new__(ShortestPaths)
        other.__dict__.update(self.__dict__)
        other.mesh, other._best = mesh, None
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

    def _graph_path(self, source, target, blocked=None):
        """A* over vertices and Steiner points on edges (segments inside single triangles), from
        the source to the target, not crossing the triangles in `blocked` (a boolean mask).
        Returns the node list and, per step, a triangle holding it."""
        if self._best is None:
            self._best = np.full(self.vertex_count + self.steiner * len(self.edge_half), math.inf)
        best = self._best
        touched = []
        try:
            return self._search(source, target, best, touched, blocked)
        finally:
            best[touched] = math.inf

    def _search(self, source, target, best, touched, blocked):
        t_pos = self.mesh.positions(target)
        finish_nodes, _, finish_cost, _ = self._ends(target)
        finish = dict(zip(finish_nodes, finish_cost))
        start_nodes, start_positions, start_cost, s_tri = self._ends(source)
        parent, via, where = {}, {}, {}
        heap = []
        for node, position, cost in zip(start_nodes, start_positions, start_cost):
            if cost < best[node]:
                best[node], parent[node], via[node], where[node] = cost, -1, s_tri, position
                touched.append(node)
                heapq.heappush(heap, (cost + float(np.linalg.norm(position - t_pos)), cost, node))
        answer, answer_cost = None, math.inf
        width = self.triangle_nodes.shape[1]
        while heap:
            estimate, cost, u = heapq.heappop(heap)
            if estimate >= answer_cost:
                break
            if cost > best[u]:
                continue
            if u in finish and cost + finish[u] < answer_cost:
                answer, answer_cost = u, cost + finish[u]
            triangles = self._node_triangles(u)
            if blocked is not None:
                triangles = [t for t in triangles if not blocked[t]]
                if not triangles:
                    continue
            candidates = self.triangle_nodes[triangles].reshape(-1)
            positions = self._triangle_node_positions(triangles).reshape(-1, 3)
            new = cost + np.sqrt(np.sum((positions - where[u]) ** 2, axis=1))
            better = np.flatnonzero(new < best[candidates])
            if len(better) == 0:
                continue
            # a node may appear in two of the triangles: keep its smallest cost
            order = better[np.argsort(new[better], kind="stable")]
            _, first = np.unique(candidates[order], return_index=True)
            better = order[first]
            nodes = candidates[better]
            best[nodes] = new[better]
            touched.extend(nodes.tolist())
            estimates = new[better] + np.sqrt(np.sum((positions[better] - t_pos) ** 2, axis=1))
            owners = np.asarray(triangles)[better // width]
            for w, c, e, owner, index in zip(nodes.tolist(), new[better].tolist(), estimates.tolist(),
                                             owners.tolist(), better.tolist()):
                parent[w], via[w], where[w] = u, owner, positions[index]
                heapq.heappush(heap, (e, c, w))
        if answer is None:
            raise ManifoldError("geodesic: the two points lie on different connected components")
        nodes, triangles = [answer], []
        while parent[nodes[-1]] != -1:
            triangles.append(via[nodes[-1]])
            nodes.append(parent[nodes[-1]])
        return nodes[::-1], triangles[::-1]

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

    def _far_side_angle(self, sleeve, corners, path, k):
        """At bend k of the path (a vertex), the surface angle on the side away from the sleeve,
        and the sleeve run around that vertex."""
        mesh = self.mesh
        vertex = path[k][1]
        first, last = _run_at(mesh.triangles, sleeve, vertex, path[k][2])
        inward = _wedge_offset(mesh, sleeve, corners, first, vertex, path[k - 1][0], first_side=True)
        outward = _wedge_offset(mesh, sleeve, corners, last, vertex, path[k + 1][0], first_side=False)
        through_sleeve = self._angle(vertex, sleeve[first:last + 1]) - inward - outward
        return mesh.angle_sum[vertex] - through_sleeve, first, last

    def _locally_shortest(self, sleeve, source, target, avoid=-1, max_reroutes=10000):
        """Reroute until every bend is locally shortest. Returns (length, sleeve, corners, portals,
        path, source, target), or None if the path comes to touch the vertex `avoid`.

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
            for k in range(1, len(path) - 1):
                vertex = path[k][1]
                if vertex < 0 or vertex in settled or mesh.topology.is_boundary_vertex[vertex]:
                    continue
                far, first, last = self._far_side_angle(sleeve, corners, path, k)
                if far < math.pi - ANGLE_SLACK and first > reach:
                    way = self._way_round(sleeve, first, last, vertex)
                    if way is not None:
                        changes.append((first, last, way, vertex))
                        reach = last
            if not changes:
                return kept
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
                trial = self._replaced(sleeve, [(indices[0], indices[-1], way)])
                # past a cone vertex the other geodesic must stay clear of it; past a saddle it
                # may run through it
                cone = defect > ANGLE_SLACK
                result = self._locally_shortest(trial, source, target, avoid=vertex if cone else -1)
                if result is not None and result[0] < length * (1 - 1e-12):
                    best, improved = result, True
                    break
        return best

    def path(self, source, target, near=None):
        """The shortest geodesic from surface point `source` (4,) to `target` (4,).

        `near`, a GeodesicPath between points close to these, warm-starts the search: its sleeve,
        extended to the new end points, replaces the global graph search and the tries of other
        routes (for curves sampled densely, where each path is close to the previous one)."""
        mesh = self.mesh
        source, target = np.asarray(source, dtype=np.float64), np.asarray(target, dtype=np.float64)
        if mesh.component[int(source[0])] != mesh.component[int(target[0])]:
            raise ManifoldError("geodesic: the two points lie on different connected components")
        if near is not None:
            old_source = np.concatenate([[near.triangles[0]], near.start[0]])
            old_target = np.concatenate([[near.triangles[-1]], near.end[-1]])
            head = self._nearby_sleeve(source, old_source)
            tail = self._nearby_sleeve(old_target, target)
            sleeve = _without_backtracking(head + [int(t) for t in near.triangles[1:]] + tail[1:])
            best = self._locally_shortest(sleeve, source, target)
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
        middle = np.zeros(len(triangles), dtype=bool)
        middle[sleeve[margin:len(sleeve) - margin]] = True
        touching = np.zeros(len(self.mesh.vertices), dtype=bool)
        touching[triangles[middle]] = True
        ring = touching[triangles].any(axis=1)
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
                            direction / norm if norm > 0 else direction)


def _cross(u, v):
    return float(u[0] * v[1] - u[1] * v[0])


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


def _run_at(triangles, sleeve, vertex, portal_index):
    """The maximal block of consecutive sleeve triangles around `vertex` that holds portal
    `portal_index` (between sleeve triangles portal_index and portal_index + 1)."""
    def has(j):
        row = triangles[sleeve[j]]
        return row[0] == vertex or row[1] == vertex or row[2] == vertex
    first = last = max(portal_index, 0)
    while first > 0 and has(first - 1):
        first -= 1
    while last + 1 < len(sleeve) and has(last + 1):
        last += 1
    return first, last


def _wedge_offset(mesh, sleeve, corners, j, vertex, toward, first_side):
    """Angle at `vertex` inside sleeve triangle j between its outer edge (the one not shared with
    the run's neighbour) and the direction to the 2D point `toward`."""
    triangle = sleeve[j]
    k = list(mesh.triangles[triangle]).index(vertex)
    here = corners[j, k]
    # a run has two or more triangles, so the first has a successor and the last a predecessor
    shared_with = sleeve[j + 1] if first_side else sleeve[j - 1]
    ends = [(k + 1) % 3, (k + 2) % 3]
    outer = ends[0]
    for e in ends:
        if int(mesh.triangles[triangle, e]) in mesh.triangles[shared_with]:
            outer = ends[1] if e == ends[0] else ends[0]
            break
    edge = corners[j, outer] - here
    aim = toward - here
    angle = math.atan2(abs(_cross(edge, aim)), float(edge @ aim))
    return min(max(angle, 0.0), float(mesh.corner_angle[triangle, k]))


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
