"""log for straightest geodesics: the direction whose straightest walk reaches a point, found by
shooting (see Aiming.aim), or an error where no straightest geodesic reaches it (the point lies
in the shadow of a saddle vertex)."""

import cmath
import math

import numpy as np

from ..errors import ManifoldError
from .straightest import _weights

#: How close (relative to the distance) the walk must pass the target, and how many shots refine
#: one direction; where that fails, how many directions within how far (radians) of the shortest
#: path's are scanned, and how many of the brackets found there are refined.
AIM = 1e-12
SHOTS = 80
SCAN = 96
SCAN_WIDTH = math.pi / 4
REFINED = 12


class Aiming:
    """Straightest log on a MeshSurface, by shooting its straightest walks (`Straightest`)."""

    def __init__(self, mesh, walker):
        self.mesh = mesh
        self.walker = walker

    def aim(self, point, target, guess):
        """The tangent vector v at `point` whose straightest walk ends at `target` (both (4,)):
        the inverse of exp, found by shooting (`_refine`) from the direction and length `guess`
        (the shortest path's: right at once where that path passes no vertex). Where that ends
        at a vertex the target hides behind (its shadow, on the rays near the guess), the rays
        within SCAN_WIDTH of the guess are scanned for the target passing from one side to the
        other, and the brackets found refined; of the walks that reach the target the shortest
        is taken. ManifoldError where none does."""
        point, target = np.asarray(point, dtype=np.float64), np.asarray(target, dtype=np.float64)
        goal = self.mesh.positions(target)
        if np.linalg.norm(goal - self.mesh.positions(point)) <= AIM * self.mesh.scale:
            return np.zeros(3)
        reach = 3.0 * float(np.linalg.norm(guess)) + 4.0 * self.mesh.typical_edge
        shot = self._shooter(point, guess)
        if shot is None:
            raise ManifoldError("straightest geodesic: the target lies off the surface's side of this boundary vertex")
        found = self._refine(shot, target, goal, reach, shot.first)
        if found is not None:
            return found
        low, high = max(shot.first - SCAN_WIDTH, shot.low), min(shot.first + SCAN_WIDTH, shot.high)
        angles = np.linspace(low, high, SCAN + 1)
        reach = 2.0 * float(np.linalg.norm(guess)) + 4.0 * self.mesh.typical_edge
        sides = [self._side(shot, angle, target, goal, reach) for angle in angles]
        brackets = sorted((abs(a) + abs(b), k) for k, (a, b) in enumerate(zip(sides[:-1], sides[1:])) if a > 0 > b)
        reached = []
        for _, k in brackets[:REFINED]:
            vector = self._refine(shot, target, goal, reach, 0.5 * (angles[k] + angles[k + 1]), angles[k], angles[k + 1])
            if vector is not None:
                reached.append(vector)
        if not reached:
            raise ManifoldError(
                f"straightest geodesic: no straightest geodesic from the point reaches the target (of {SCAN} "
                f"directions within {math.degrees(SCAN_WIDTH):.0f}° of the shortest path's, up to twice its "
                "length): it lies in the shadow of the vertices those rays pass. Use the shortest geodesic, or "
                "points closer together")
        return min(reached, key=np.linalg.norm)

    def _side(self, shot, angle, target, goal, reach):
        """How far (relative to the distance) the target lies to the left of the ray at `angle`
        (negative: to its right; 0 where it lies behind the start), where the walk passes its
        triangle or else from the nearest triangle it passes (`_developed`)."""
        triangle, placed, start, heading, at_vertex = shot(angle)
        trace = self.walker._walk(triangle, placed, start, heading, at_vertex, reach)
        offset = heading.conjugate() * (self._developed(trace, target, goal)[0] - start)
        return offset.imag / abs(offset) if offset.real > 0 else 0.0

    def _refine(self, shot, target, goal, reach, angle, right=-math.inf, left=math.inf):
        """Shots from `angle` until one reaches the target: its tangent vector, or None where the
        bracket of angles passing the target on its right and its left shrinks onto a vertex
        (the target lies in its shadow) or the target lies past the boundary. Each shot lays its
        triangles out along its ray; the target, where the ray passes its triangle, has a place
        in that development, and the next shot turns by the angle between the two (in one step
        where no vertex lies between the two rays), or halves the bracket when that leaves it."""
        for _ in range(SHOTS):
            angle = min(max(angle, shot.low), shot.high)
            triangle, placed, start, heading, at_vertex = shot(angle)
            trace = self.walker._walk(triangle, placed, start, heading, at_vertex, reach)
            seen, visit = self._developed(trace, target, goal)
            offset = heading.conjugate() * (seen - start)
            if abs(offset.imag) <= AIM * abs(offset) and offset.real > 0 and visit is not None and \
                    np.all(_weights(start + heading * offset.real, trace.layouts[visit]) >= -1e-9):
                return shot.vector(angle) * abs(offset)
            turn = cmath.phase(offset)
            if (angle <= shot.low and turn < 0) or (angle >= shot.high and turn > 0):
                return None                          # beyond the boundary beside a boundary vertex
            if turn > 0:
                right = max(right, angle)            # the target is to this ray's left
            else:
                left = min(left, angle)
            angle += turn
            if left - right <= 1e-14:
                return None
            if not right < angle < left:             # outside the bracket: halve it
                angle = 0.5 * (right + left)
        return None

    def _shooter(self, point, guess):
        """Shots from `point` aimed by one angle (see `aim`): a callable from the angle to a
        walk's start (as `_start` gives it), with `first` (the angle of `guess`) and
        `vector(angle)` (the unit tangent vector at `point` of that direction)."""
        started = self.walker._start(point, guess)
        if started is None:
            return None
        triangle, placed, start, heading, corner = started
        if corner < 0:
            def shoot(angle):
                return triangle, placed, start, cmath.exp(1j * angle), -1

            def vector(angle):
                along, across = self.walker._axes(triangle)
                return math.cos(angle) * along + math.sin(angle) * across

            shoot.first = cmath.phase(heading)
            shoot.low, shoot.high = -math.inf, math.inf
        else:
            vertex = self.mesh.triangles.item(corner)
            fan, starts, closed = self.walker._fan(vertex)

            def shoot(angle):
                leaving, inside = self.walker._corner_at(fan, starts, closed, angle)
                return leaving // 3, self.walker._placed(leaving), 0j, cmath.exp(1j * inside), leaving

            def vector(angle):
                leaving, inside = self.walker._corner_at(fan, starts, closed, angle)
                return self.walker._unpolar(point, leaving, inside)

            shoot.first = starts[fan.index(corner)] + cmath.phase(heading)
            # an open fan's directions run from one boundary edge to the other
            shoot.low, shoot.high = (-math.inf, math.inf) if closed else (0.0, float(starts[-1]))
        shoot.vector = vector
        return shoot

    def _developed(self, trace, target, goal):
        """(The target's position in a walk's development, the visit it was taken from or None):
        from its barycentrics in the triangle crossed that holds it (of several visits, the one
        whose ray passes it closest), else from its 3D offset to the nearest triangle crossed,
        laid into that triangle's plane (a guess)."""
        holders = {int(target[0])}
        if np.count_nonzero(target[1:] > 0) < 3:
            holders |= {t for t, _ in _holding(self.mesh, target)}
        best = None
        for visit, (triangle, placed) in enumerate(zip(trace.triangles, trace.layouts)):
            if triangle in holders:
                weights = _express(self.mesh, target, triangle)
                seen = weights[0] * placed[0] + weights[1] * placed[1] + weights[2] * placed[2]
                offset = trace.heading.conjugate() * (seen - trace.start)
                miss = abs(offset.imag) if offset.real > 0 else math.inf
                if best is None or miss < best[0]:
                    best = (miss, seen, visit)
        if best is not None:
            return best[1], best[2]
        centres = self.mesh.vertices[self.mesh.triangles[np.array(trace.triangles)]].mean(axis=1)
        j = int(np.argmin(np.linalg.norm(centres - goal, axis=1)))
        triangle, placed = trace.triangles[j], trace.layouts[j]
        corners = self.mesh.vertices[self.mesh.triangles[triangle]]
        along, across = corners[1] - corners[0], corners[2] - corners[0]
        offset = goal - corners[0]
        gram = np.array([[along @ along, along @ across], [along @ across, across @ across]])
        b1, b2 = np.linalg.solve(gram, [along @ offset, across @ offset])
        return placed[0] + b1 * (placed[1] - placed[0]) + b2 * (placed[2] - placed[0]), None


def _holding(mesh, point):
    from .exact import _containing
    return _containing(mesh.exact_geodesics, point)


def _express(mesh, point, triangle):
    for other, bary in _holding(mesh, point):
        if other == triangle:
            return bary
    return point[1:]
