"""Straightest geodesics on triangle meshes (Polthier and Schmies 1998; Fig. 4 of the paper).

exp(x, v) walks from surface point x in tangent direction v for length |v|: straight inside a
triangle, straight in the unfolding across an edge, and through a vertex of total angle Θ so that
the angles on its left and right are both Θ/2. At the mesh boundary the walk stops and says so;
through a boundary vertex it goes on straight (π from the direction it came from) where the
surface holds that direction, as along a straight boundary edge.

The walk lays its triangles out in one plane along its own straight ray (a *development*): each
triangle across the edge it shares with the one before, and past a vertex the triangle it leaves
by turned so that the ray goes on straight. A point of a triangle the walk crossed then has one
position in that plane, which is how log finds the direction whose walk reaches a point
(shooting, aiming.py). The layout takes each triangle's shape from its 3D corners
(`MeshSurface.frames`), so slivers keep their digits.

Tangent vectors at x are 3D vectors in the plane of x's own triangle. At a vertex, directions
follow Polthier and Schmies' polar map: the angle a vector makes with the triangle's first edge,
scaled by Θ/2π, is its angle around the vertex (unscaled at a boundary vertex, whose directions
run from one boundary edge to the other). At a point on an edge a vector may point into the
neighbouring triangle, rotated about the edge.
"""

import cmath
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ManifoldError

#: Barycentric coordinates below this count as zero: a point on an edge or at a vertex.
ON_EDGE = 1e-12
#: A vertex this close to the ray (relative to its distance along it) lies on the ray.
ON_RAY = 1e-13


@dataclass
class Trace:
    """The end of a straightest walk, the triangles it crossed, and why it stopped."""
    point: np.ndarray          # (4,) surface point
    direction: np.ndarray      # unit 3D direction on arrival, in the final triangle's plane
    triangles: list
    travelled: float
    hit_boundary: bool
    # per triangle crossed, its corners in the walk's development (the ray runs from `start`
    # along `heading`), for shooting
    layouts: list = None
    start: complex = 0j
    heading: complex = 1 + 0j


class Straightest:
    def __init__(self, mesh):
        self.mesh = mesh
        self.topo = mesh.topology

    # -- layouts ---------------------------------------------------------------------------------
    def _placed(self, corner, at=0j, turn=1 + 0j):
        """The corners (complex, mesh corner order) of `corner`'s triangle laid out with that
        corner at `at` and its first edge (to the next corner) along the unit complex `turn`."""
        frame = self.mesh.frames
        length, x, y = frame.item(3 * corner), frame.item(3 * corner + 1), frame.item(3 * corner + 2)
        k = corner % 3
        placed = [0j, 0j, 0j]
        placed[k], placed[(k + 1) % 3], placed[(k + 2) % 3] = at, at + turn * length, at + turn * complex(x, y)
        return placed

    def _axes(self, triangle):
        """The 3D axes of a triangle's own layout (`_placed` at its corner 0): along its first
        edge, and the normal's turn of it."""
        corners = self.mesh.vertices[self.mesh.triangles[triangle]]
        along = corners[1] - corners[0]
        along = along / np.linalg.norm(along)
        return along, np.cross(self.mesh.normal[triangle], along)

    def _fan(self, vertex):
        """(corners counter-clockwise, the angle each starts at, total angle, closed?)."""
        fan = self.topo.fan(vertex)
        angles = self.mesh.corner_angle.reshape(-1)[fan]
        closed = int(self.topo.rotate(fan[-1])) == fan[0]
        return fan, np.concatenate([[0.0], np.cumsum(angles)]), closed

    def _corner_at(self, fan, starts, closed, phi):
        """(corner, angle inside it) of fan angle phi, or None where phi runs off an open fan."""
        total = starts[-1]
        if closed:
            phi %= total
        elif phi < -ON_EDGE or phi > total + ON_EDGE:
            return None
        phi = min(max(phi, 0.0), total)
        j = int(min(np.searchsorted(starts, phi, side="right") - 1, len(fan) - 1))
        return fan[j], min(phi - starts[j], float(self.mesh.corner_angle.reshape(-1)[fan[j]]))

    def _corner_of(self, point):
        """The corner (3 t + k) if the surface point sits at a vertex, else None."""
        bary = point[1:]
        if np.count_nonzero(bary > ON_EDGE) == 1:
            return 3 * int(point[0]) + int(np.argmax(bary))
        return None

    # -- tangent vectors -------------------------------------------------------------------------
    def _polar(self, point, vector):
        """A tangent vector at a vertex point (in its triangle's plane) by the polar map, as
        (corner, angle inside it), or None where it points off an open fan."""
        corner = self._corner_of(point)
        vertex = int(self.mesh.triangles[corner // 3, corner % 3])
        fan, starts, closed = self._fan(vertex)
        along, across = self._edge_axes(corner)
        psi = math.atan2(float(vector @ across), float(vector @ along))
        if closed:
            psi %= 2 * math.pi
            return self._corner_at(fan, starts, closed, starts[fan.index(corner)] + psi * starts[-1] / (2 * math.pi))
        return self._corner_at(fan, starts, closed, starts[fan.index(corner)] + psi)

    def _unpolar(self, point, corner, angle):
        """Inverse of `_polar`: the unit vector, in the plane of the point's own triangle, of the
        direction at `angle` inside `corner` (at the point's vertex)."""
        own = self._corner_of(point)
        vertex = int(self.mesh.triangles[own // 3, own % 3])
        fan, starts, closed = self._fan(vertex)
        phi = starts[fan.index(corner)] + angle - starts[fan.index(own)]
        psi = phi * 2 * math.pi / starts[-1] if closed else phi
        along, across = self._edge_axes(own)
        return math.cos(psi) * along + math.sin(psi) * across

    def _edge_axes(self, corner):
        """Unit 3D axes at a corner: along its first edge, and the in-plane turn towards the
        second."""
        triangle, k = corner // 3, corner % 3
        p = self.mesh.vertices[self.mesh.triangles[triangle]]
        along = p[(k + 1) % 3] - p[k]
        along = along / np.linalg.norm(along)
        return along, np.cross(self.mesh.normal[triangle], along)

    def to_fan(self, point, vector):
        """A tangent vector at a vertex point as (corner, unit 3D direction in that corner's
        wedge), or None where it points off an open fan."""
        found = self._polar(point, vector)
        if found is None:
            return None
        corner, angle = found
        along, across = self._edge_axes(corner)
        return corner, math.cos(angle) * along + math.sin(angle) * across

    def from_fan(self, point, corner, direction):
        """Inverse of to_fan: a unit direction in `corner`'s wedge at the vertex of `point`, as a
        unit vector in the plane of the point's own triangle."""
        along, across = self._edge_axes(corner)
        angle = math.atan2(float(direction @ across), float(direction @ along))
        return self._unpolar(point, corner, min(max(angle, 0.0), float(self.mesh.corner_angle.reshape(-1)[corner])))

    def hinge(self, half_edge, direction):
        """A direction in the plane of half_edge's triangle, unfolded across that edge into the
        twin's triangle (angles with the edge are kept). None on the boundary."""
        twin = int(self.topo.twin[half_edge])
        if twin < 0:
            return None
        t, k = half_edge // 3, half_edge % 3
        p = self.mesh.vertices[self.mesh.triangles[t]]
        edge = p[(k + 1) % 3] - p[k]
        edge = edge / np.linalg.norm(edge)
        out_here = -_perpendicular(p[(k + 2) % 3] - p[k], edge)
        q = self.mesh.vertices[self.mesh.triangles[twin // 3]]
        kt = twin % 3
        into_there = _perpendicular(q[(kt + 2) % 3] - q[kt], edge)
        along, across = float(direction @ edge), float(direction @ out_here)
        return along * edge + across * into_there

    # -- the walk --------------------------------------------------------------------------------
    def _start(self, point, vector):
        """(triangle, its layout, the start and unit heading (complex), the corner the start
        stands at or −1) of a walk from `point` along `vector`, or None where it points off the
        surface at an open fan's vertex."""
        triangle = int(point[0])
        corner = self._corner_of(point)
        if corner is not None:
            found = self._polar(point, vector)
            if found is None:
                return None
            corner, angle = found
            return corner // 3, self._placed(corner), 0j, cmath.exp(1j * angle), corner
        placed = self._placed(3 * triangle)
        along, across = self._axes(triangle)
        heading = complex(float(vector @ along), float(vector @ across))
        a, b, c = point[1:].tolist()
        return triangle, placed, a * placed[0] + b * placed[1] + c * placed[2], heading / abs(heading), -1

    def trace(self, point, vector):
        """Walk |vector| from `point` (4,) in the direction of `vector` (3,) (in the plane of the
        point's triangle; at a vertex by the polar map)."""
        point = np.asarray(point, dtype=np.float64)
        vector = np.asarray(vector, dtype=np.float64)
        length = float(np.linalg.norm(vector))
        if length == 0.0 or not np.any(self.mesh.normal[int(point[0])]):
            return Trace(point.copy(), np.zeros(3), [int(point[0])], 0.0, False, [], 0j, 1 + 0j)
        started = self._start(point, vector)
        if started is None:
            return Trace(point.copy(), np.zeros(3), [int(point[0])], 0.0, True, [], 0j, 1 + 0j)
        return self._walk(*started, length)

    def _walk(self, triangle, placed, start, heading, at_vertex, length):
        """The straightest walk from `start` along `heading` (complex, in `triangle` laid out at
        `placed`) for `length`: the ray stays straight in the development; across an edge the
        next triangle is laid out beyond it, past an interior vertex the triangle holding the
        direction Θ/2 round from the one it came from is turned onto the ray. `at_vertex`: the
        corner the walk stands at (at its start, or after passing a vertex), or −1."""
        back = heading.conjugate()
        crossed, layouts = [triangle], [placed]
        position, travelled = start, 0.0
        twin_at = self.topo.twin.item
        for _ in range(8 * len(self.mesh.triangles) + 16):
            base = 3 * triangle
            # the ray's side of each corner, and how far along it each lies
            seen = [back * (p - start) for p in placed]
            scale = max(abs(p - position) for p in placed)
            hit = None
            for k in range(3):
                if base + k != at_vertex and abs(seen[k].imag) <= ON_RAY * max(abs(seen[k]), scale) and \
                        seen[k].real >= travelled:
                    if hit is None or seen[k].real < seen[hit].real:
                        hit = k
            exit_k, reach = None, math.inf
            for k in range(3):
                a, b = seen[k], seen[(k + 1) % 3]
                if a.imag < 0 < b.imag:                   # out across corner k → k + 1
                    exit_k = k
                    reach = a.real + (b.real - a.real) * (-a.imag) / (b.imag - a.imag)
            # a vertex on the ray where it would leave the triangle is passed through, not slipped
            # past: along an edge, rounding puts the exit a hair before the vertex it ends at
            if hit is not None and (exit_k is None or seen[hit].real <= reach + ON_RAY * scale):
                reach = seen[hit].real
            if hit is None and exit_k is None:
                raise ManifoldError(f"straightest geodesic: the walk found no way out of triangle {triangle} "
                                    "(a degenerate face)")
            if reach >= length:
                return self._end(triangle, placed, start + heading * length, heading, crossed, length, False,
                                 layouts, start)
            travelled = reach
            if hit is not None and seen[hit].real <= reach:
                # through a vertex: leave with half its total angle on either side; at a boundary
                # vertex straight on (π from where it came) where the fan holds that direction
                corner = base + hit
                vertex = self.mesh.triangles.item(corner)
                fan, starts, closed = self._fan(vertex)
                here = placed[hit]
                first = placed[(hit + 1) % 3] - here
                inside = math.atan2((first.conjugate() * -heading).imag, (first.conjugate() * -heading).real)
                inside = min(max(inside, 0.0), float(self.mesh.corner_angle.reshape(-1)[corner]))
                arrived = starts[fan.index(corner)] + inside
                if closed:
                    out = arrived + starts[-1] / 2
                else:
                    out = next((phi for phi in (arrived + math.pi, arrived - math.pi)
                                if -ON_EDGE <= phi <= starts[-1] + ON_EDGE), None)
                    if out is None:
                        return self._end(triangle, placed, here, heading, crossed, travelled, True, layouts, start)
                leaving, angle = self._corner_at(fan, starts, closed, out)
                triangle = leaving // 3
                placed = self._placed(leaving, here, heading * cmath.exp(-1j * angle))
                position, at_vertex = here, leaving
            else:
                half = base + exit_k
                other = twin_at(half)
                if other < 0:
                    point = start + heading * reach
                    return self._end(triangle, placed, point, heading, crossed, travelled, True, layouts, start)
                a, b = placed[exit_k], placed[(exit_k + 1) % 3]
                frame = self.mesh.frames
                entry = other % 3
                triangle = other // 3
                third = b + (a - b) * complex(frame.item(3 * other + 1), frame.item(3 * other + 2)) / \
                    max(frame.item(3 * other), 1e-300)
                placed = [0j, 0j, 0j]
                placed[entry], placed[(entry + 1) % 3], placed[(entry + 2) % 3] = b, a, third
                position, at_vertex = start + heading * reach, -1
            crossed.append(triangle)
            layouts.append(placed)
        raise ManifoldError("straightest geodesic: the walk did not end (a degenerate mesh)")

    def polyline(self, point, trace):
        """The walk of `trace` from `point` as surface points (k + 1, 4): where it enters each
        triangle it crossed, then its end. Along the ray the barycentrics of each laid-out triangle
        change linearly, so its entry is where the last of them to turn non-negative does."""
        points, travelled = [np.asarray(point, dtype=np.float64)], 0.0
        for triangle, placed in list(zip(trace.triangles, trace.layouts))[1:]:
            here = _weights(trace.start, placed)
            rate = _weights(trace.start + trace.heading, placed) - here
            travelled = max([travelled] + [-here[k] / rate[k] for k in range(3) if rate[k] > 0])
            travelled = min(travelled, trace.travelled)
            bary = _barycentric(trace.start + trace.heading * travelled, placed)
            points.append(np.concatenate([[float(triangle)], bary]))
        points.append(trace.point)
        return np.stack(points)

    def _end(self, triangle, placed, point, heading, crossed, travelled, hit_boundary, layouts, start):
        """The Trace of a walk ending at `point` (complex) of `triangle` laid out at `placed`."""
        bary = _barycentric(point, placed)
        end = np.concatenate([[float(triangle)], bary])
        # the arrival direction in 3D: barycentric rates Σ r_k P_k = heading, Σ r_k = 0
        p0, p1, p2 = placed
        area = ((p1 - p0).conjugate() * (p2 - p0)).imag
        rate1 = (heading.conjugate() * (p2 - p0)).imag / area if area else 0.0
        rate2 = ((p1 - p0).conjugate() * heading).imag / area if area else 0.0
        corners = self.mesh.vertices[self.mesh.triangles[triangle]]
        direction = rate1 * (corners[1] - corners[0]) + rate2 * (corners[2] - corners[0])
        norm = np.linalg.norm(direction)
        return Trace(end, direction / norm if norm > 0 else direction, crossed, travelled, hit_boundary, layouts,
                     start, heading)

def _weights(point, placed):
    """Barycentric coordinates (3,) of a complex point of the plane of a triangle laid out at
    `placed` (negative outside it)."""
    p0, p1, p2 = placed
    area = ((p1 - p0).conjugate() * (p2 - p0)).imag
    if area == 0.0:
        return np.array([1.0, 0.0, 0.0])
    return np.array([((p1 - point).conjugate() * (p2 - point)).imag,
                     ((p2 - point).conjugate() * (p0 - point)).imag,
                     ((p0 - point).conjugate() * (p1 - point)).imag]) / area


def _barycentric(point, placed):
    """Barycentric coordinates (3,) of a complex point in a triangle laid out at `placed`,
    clipped to the triangle."""
    weights = np.maximum(_weights(point, placed), 0.0)
    weights[weights <= ON_EDGE * weights.sum()] = 0.0
    return weights / weights.sum()


def _perpendicular(vector, unit):
    """The unit component of `vector` perpendicular to the unit vector `unit`."""
    rest = vector - (vector @ unit) * unit
    norm = np.linalg.norm(rest)
    return rest / norm if norm > 0 else rest
