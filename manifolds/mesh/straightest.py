"""Straightest geodesics on triangle meshes (Polthier and Schmies 1998; Fig. 4 of the paper).

exp(x, v) walks from surface point x in tangent direction v for length |v|: straight inside a
triangle, straight in the unfolding across an edge, and through a vertex of total angle Θ so that
the angles on its left and right are both Θ/2. At the mesh boundary the walk stops and says so.

Tangent vectors at x are 3D vectors in the plane of x's own triangle. At a vertex, directions
follow Polthier and Schmies' polar map: the angle a vector makes with the triangle's first edge,
scaled by Θ/2π, is its angle around the vertex, so the whole cone of directions is covered. At a
point on an edge a vector may point into the neighbouring triangle, rotated about the edge.
"""

import math
from dataclasses import dataclass

import numpy as np

#: Barycentric coordinates below this count as zero: the walk has reached an edge or a vertex.
ON_EDGE = 1e-12


@dataclass
class Trace:
    """The end of a straightest walk, the triangles it crossed, and why it stopped."""
    point: np.ndarray          # (4,) surface point
    direction: np.ndarray      # unit 3D direction on arrival, in the final triangle's plane
    triangles: list
    travelled: float
    hit_boundary: bool


class Straightest:
    def __init__(self, mesh):
        self.mesh = mesh
        self.topo = mesh.topology

    # -- frames -------------------------------------------------------------------------------
    def _corners(self, triangle):
        return self.mesh.vertices[self.mesh.triangles[triangle]]

    def _barycentric_velocity(self, triangle, direction):
        """db with Σ db_i P_i = direction and Σ db_i = 0 (direction projected onto the plane)."""
        p = self._corners(triangle)
        e1, e2 = p[1] - p[0], p[2] - p[0]
        gram = np.array([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]])
        rhs = np.array([e1 @ direction, e2 @ direction])
        det = gram[0, 0] * gram[1, 1] - gram[0, 1] ** 2
        if det <= 0:
            return np.zeros(3)
        b1 = (gram[1, 1] * rhs[0] - gram[0, 1] * rhs[1]) / det
        b2 = (gram[0, 0] * rhs[1] - gram[0, 1] * rhs[0]) / det
        return np.array([-b1 - b2, b1, b2])

    def in_plane(self, triangle, vector):
        """`vector` projected onto the plane of `triangle`."""
        normal = self.mesh.normal[triangle]
        return vector - (vector @ normal) * normal

    def _wedge(self, corner):
        """At a corner: the unit first edge direction, the unit in-plane perpendicular towards the
        second edge, and the corner angle."""
        triangle, k = corner // 3, corner % 3
        p = self._corners(triangle)
        first = p[(k + 1) % 3] - p[k]
        second = p[(k + 2) % 3] - p[k]
        first = first / np.linalg.norm(first)
        across = second - (second @ first) * first
        norm = np.linalg.norm(across)
        across = across / norm if norm > 0 else across
        return first, across, float(self.mesh.corner_angle[triangle, k])

    def _fan(self, vertex):
        """(corners counter-clockwise, cumulative angle at each, total angle, closed?)."""
        fan = self.topo.fan(vertex)
        angles = [float(self.mesh.corner_angle[c // 3, c % 3]) for c in fan]
        closed = int(self.topo.rotate(fan[-1])) == fan[0]
        return fan, np.concatenate([[0.0], np.cumsum(angles)]), closed

    def _fan_angle_of(self, corner, direction, cumulative, position):
        """Angle coordinate around the vertex of a direction lying in `corner`'s wedge."""
        first, across, angle = self._wedge(corner)
        psi = math.atan2(float(direction @ across), float(direction @ first))
        return cumulative[position] + min(max(psi, 0.0), angle)

    def _direction_at(self, fan, cumulative, closed, phi):
        """The corner whose wedge holds fan angle phi, and the unit direction there, or None
        where phi runs off an open fan."""
        total = cumulative[-1]
        if closed:
            phi = phi % total
        elif phi < 0 or phi > total:
            return None
        j = int(min(np.searchsorted(cumulative, phi, side="right") - 1, len(fan) - 1))
        first, across, _ = self._wedge(fan[j])
        psi = phi - cumulative[j]
        return fan[j], math.cos(psi) * first + math.sin(psi) * across

    # -- tangent vectors at vertices and edges --------------------------------------------------
    def _corner_of(self, point):
        """The corner (3 t + k) if the surface point sits at a vertex, else None."""
        bary = point[1:]
        if np.count_nonzero(bary > ON_EDGE) == 1:
            return 3 * int(point[0]) + int(np.argmax(bary))
        return None

    def to_fan(self, point, vector):
        """A tangent vector at a vertex point, given in the point's triangle plane by the polar
        map, as (corner, unit direction in that corner's wedge) on the surface."""
        corner = self._corner_of(point)
        vertex = int(self.mesh.triangles[corner // 3, corner % 3])
        fan, cumulative, closed = self._fan(vertex)
        first, across, _ = self._wedge(corner)
        polar = math.atan2(float(vector @ across), float(vector @ first)) % (2 * math.pi)
        scale = cumulative[-1] / (2 * math.pi) if closed else 1.0
        start = cumulative[fan.index(corner)]
        return self._direction_at(fan, cumulative, closed, start + polar * scale)

    def from_fan(self, point, corner, direction):
        """Inverse of to_fan: a unit direction in `corner`'s wedge at the vertex of `point`, as a
        unit vector in the plane of the point's own triangle."""
        own = self._corner_of(point)
        vertex = int(self.mesh.triangles[own // 3, own % 3])
        fan, cumulative, closed = self._fan(vertex)
        phi = self._fan_angle_of(corner, direction, cumulative, fan.index(corner))
        scale = cumulative[-1] / (2 * math.pi) if closed else 1.0
        polar = (phi - cumulative[fan.index(own)]) / scale
        first, across, _ = self._wedge(own)
        return math.cos(polar) * first + math.sin(polar) * across

    def hinge(self, half_edge, direction):
        """A direction in the plane of half_edge's triangle, unfolded across that edge into the
        twin's triangle (angles with the edge are kept). None on the boundary."""
        twin = int(self.topo.twin[half_edge])
        if twin < 0:
            return None
        t, k = half_edge // 3, half_edge % 3
        p = self._corners(t)
        edge = p[(k + 1) % 3] - p[k]
        edge = edge / np.linalg.norm(edge)
        out_here = -_perpendicular(p[(k + 2) % 3] - p[k], edge)
        u, kt = twin // 3, twin % 3
        q = self._corners(u)
        into_there = _perpendicular(q[(kt + 2) % 3] - q[kt], edge)
        along, across = float(direction @ edge), float(direction @ out_here)
        return along * edge + across * into_there

    # -- the walk -------------------------------------------------------------------------------
    def trace(self, point, vector):
        """Walk |vector| from `point` (4,) in the direction of `vector` (3,) (in the plane of the
        point's triangle; at a vertex by the polar map)."""
        point = np.asarray(point, dtype=np.float64)
        vector = np.asarray(vector, dtype=np.float64)
        triangle, bary = int(point[0]), point[1:].copy()
        remaining = float(np.linalg.norm(vector))
        crossed = [triangle]
        if remaining == 0.0:
            return Trace(point.copy(), np.zeros(3), crossed, 0.0, False)
        corner = self._corner_of(point)
        if corner is not None:
            found = self.to_fan(point, self.in_plane(triangle, vector))
            if found is None:
                return Trace(point.copy(), np.zeros(3), crossed, 0.0, True)
            corner, direction = found
            triangle = corner // 3
            bary = np.zeros(3)
            bary[corner % 3] = 1.0
            crossed = [triangle]
        else:
            direction = self.in_plane(triangle, vector)
            direction = direction / np.linalg.norm(direction)
        travelled = 0.0
        for _ in range(100 * len(self.mesh.triangles) + 10):
            velocity = self._barycentric_velocity(triangle, direction)
            leaving = velocity < -1e-12 * float(np.abs(velocity).max())
            exits = np.where(leaving, np.maximum(bary, 0.0) / np.where(leaving, -velocity, 1.0), np.inf)
            step = float(exits.min())
            if step >= remaining:
                bary = np.clip(bary + remaining * velocity, 0.0, None)
                travelled += remaining
                end = np.concatenate([[triangle], bary / bary.sum()])
                return Trace(end, direction, crossed, travelled, False)
            bary = np.clip(bary + step * velocity, 0.0, None)
            bary /= bary.sum()
            remaining -= step
            travelled += step
            zero = bary <= ON_EDGE
            if np.count_nonzero(zero) >= 2:
                # through a vertex: leave with half the total angle on either side
                k = int(np.argmax(bary))
                vertex = int(self.mesh.triangles[triangle, k])
                fan, cumulative, closed = self._fan(vertex)
                if not closed:
                    end = np.concatenate([[triangle], np.eye(3)[k]])
                    return Trace(end, direction, crossed, travelled, True)
                here = 3 * triangle + k
                phi_in = self._fan_angle_of(here, -direction, cumulative, fan.index(here))
                corner, direction = self._direction_at(fan, cumulative, True, phi_in + cumulative[-1] / 2)
                triangle = corner // 3
                bary = np.zeros(3)
                bary[corner % 3] = 1.0
            else:
                i = int(np.argmin(bary))             # the edge opposite corner i
                half_edge = 3 * triangle + (i + 1) % 3
                turned = self.hinge(half_edge, direction)
                if turned is None:
                    end = np.concatenate([[triangle], bary])
                    return Trace(end, direction, crossed, travelled, True)
                twin = int(self.topo.twin[half_edge])
                a, b = (i + 1) % 3, (i + 2) % 3
                moved = np.zeros(3)
                moved[twin % 3], moved[(twin % 3 + 1) % 3] = bary[b], bary[a]
                triangle, bary = twin // 3, moved
                direction = turned / np.linalg.norm(turned)
            if crossed[-1] != triangle:
                crossed.append(triangle)
        raise RuntimeError("straightest geodesic: walk did not end")


def _perpendicular(vector, unit):
    """The unit component of `vector` perpendicular to the unit vector `unit`."""
    rest = vector - (vector @ unit) * unit
    norm = np.linalg.norm(rest)
    return rest / norm if norm > 0 else rest
