"""The search graph of a mesh, and the first sleeve of a path from it.

The graph's nodes are the mesh's vertices; from each corner one step runs along its edge to the
next corner, and one across the diagonal of the pair of triangles beyond the opposite edge (where
they are convex there); a boundary edge is also walked backwards. A* over it gives a route of
vertices, and the sleeve of a path (the triangles it crosses) goes round each vertex of the route
by the narrower fan.
"""

import heapq
import operator
import math

import numpy as np

from ..errors import ManifoldError
from .topology import stable_sort


class SearchGraph:
    """The search graph of a MeshSurface and the sleeves it gives (set up once per mesh)."""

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
        self.measure()

    def measure(self):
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
        """The graph of another surface of the same connectivity (moved vertices): shared; its
        lengths are measured on the new surface by its first search (a sculpt stroke whose
        remembered paths all stay needs none)."""
        other = object.__new__(SearchGraph)
        other.__dict__.update(self.__dict__)
        other.mesh, other.diagonal_length = mesh, None
        return other

    def _ends(self, point):
        """The vertices a surface point reaches straight inside its triangle, with their
        distances: the vertex itself for a point at a vertex, else its triangle's corners."""
        triangle, bary = int(point[0]), point[1:]
        corners = self.mesh.triangles[triangle]
        if np.count_nonzero(bary > 0) == 1:
            return {int(corners[np.argmax(bary)]): 0.0}
        distance = np.linalg.norm(self.mesh.vertices[corners] - self.mesh.positions(point), axis=1)
        return dict(zip(corners.tolist(), distance.tolist()))

    def route(self, source, target):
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
            self.measure()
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

    def walk_round(self, vertex, from_triangle, to_triangle, clockwise):
        """Triangles around `vertex` from one triangle to another (inclusive) in one rotational
        direction and the sum of their angles at `vertex`, or (None, that sum so far) where the
        boundary is in the way."""
        angles = self.mesh.corner_angle
        start = self.corner(from_triangle, vertex)
        run, corner, angle = [from_triangle], start, angles.item(start)
        while run[-1] != to_triangle:
            corner = self.turn(corner, clockwise)
            if corner < 0 or corner == start:
                return None, angle
            run.append(corner // 3)
            angle += angles.item(corner)
        return run, angle

    def turn(self, corner, clockwise):
        """The corner at the same vertex in the next triangle round it (counter-clockwise, or
        clockwise), or −1 at the boundary: `Topology.rotate` and `rotate_back` for one corner,
        without numpy's per-call cost."""
        twin = self.topo.twin
        if not clockwise:
            return twin.item(3 * (corner // 3) + (corner + 2) % 3)
        opposite = twin.item(corner)
        return 3 * (opposite // 3) + (opposite + 1) % 3 if opposite >= 0 else -1

    def fan(self, vertex, from_triangle, to_triangle):
        """The narrower of the two ways around `vertex` between two of its triangles (both hold
        the end triangles, so one way's angle is the vertex's angle sum less the other's plus
        the two ends', at an interior vertex)."""
        way, angle = self.walk_round(vertex, from_triangle, to_triangle, clockwise=False)
        if way is not None and not self.topo.is_boundary_vertex[vertex]:
            ends = self.mesh.corner_angle.item(self.corner(from_triangle, vertex)) + \
                self.mesh.corner_angle.item(self.corner(to_triangle, vertex))
            if angle <= self.mesh.angle_sum[vertex] - angle + ends:
                return way
        other, other_angle = self.walk_round(vertex, from_triangle, to_triangle, clockwise=True)
        if way is None and other is None:
            raise ManifoldError(f"geodesic: triangles {from_triangle} and {to_triangle} do not share vertex {vertex}")
        if way is None or (other is not None and other_angle < angle):
            return other
        return way

    def corner(self, triangle, vertex):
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
        nodes, steps = self.route(source, target)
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
                sleeve.extend(t for t in self.fan(node, sleeve[-1], towards)[1:] if t != sleeve[-1])
            if across is not None:
                sleeve.append(across)
        return _without_backtracking(sleeve)

    def nearby_sleeve(self, source, target, reach=64, search=True):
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


def _rolled(values, shift):
    """Per half-edge values moved `shift` places round each triangle: entry 3 t + k becomes
    the value of 3 t + (k + shift) % 3 (shift 1: the next half-edge, for a corner the edge
    opposite it)."""
    return np.roll(values.reshape(-1, 3), -shift, axis=1).ravel()


def _step_back(halves):
    """For half-edges h ≥ 0, the offset to the previous half-edge of the triangle (whose origin
    is the corner opposite h): −1, or +2 for the first of a triangle."""
    return np.where(halves % 3 == 0, 2, -1)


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
