"""One triangle split by points and segments in its plane: the arrangement of the segments (their
crossings, and points lying on them) and a constrained triangulation of the triangle that has
every segment as a union of edges.

The triangulation is made by insertion and flips: the points on the triangle's edges split the
triangles holding those edges, the inner points split the triangle (or edge) holding them, and
each segment is then recovered by flipping the edges that cross it (Sloan 1993: where segments
do not cross and no point lies inside one, every crossing edge is eventually flipped away). The
triangles are few (a cut crosses a triangle with a segment or two), so this is plain Python.
"""

import numpy as np

from ..errors import ManifoldError

#: Two points closer than this (relative to the triangle's size) are one; a point this close to a
#: segment lies on it.
COINCIDENT = 1e-10


def arrange(points, segments, scale):
    """The segments (pairs of indices into `points` (n, 2)) split where they cross each other and
    where a point lies on them. Returns (the crossing points (c, 2), appended after `points` as
    indices n …, and for each segment the indices of the points along it in order, its ends
    included)."""
    points = [complex(x, y) for x, y in np.asarray(points, dtype=np.float64).tolist()]
    given = len(points)
    tolerance = COINCIDENT * scale
    along = [[] for _ in segments]
    for i, (a, b) in enumerate(segments):
        for j in range(i):
            c, d = segments[j]
            if len({a, b, c, d}) < 4:
                continue
            hit = _crossing(points[a], points[b], points[c], points[d], tolerance)
            if hit is None:
                continue
            index = _find(points, hit, tolerance)
            if index is None:
                points.append(hit)
                index = len(points) - 1
            along[i].append(index)
            along[j].append(index)
    chains = []
    for i, (a, b) in enumerate(segments):
        start, end = points[a], points[b]
        length = abs(end - start)
        found = {}
        for k in set(along[i]) | set(range(given)):
            if k in (a, b):
                continue
            s = _parameter(start, end, points[k])
            if 0.0 < s < 1.0 and abs(start + s * (end - start) - points[k]) <= tolerance and length > 0:
                found[k] = s
        chains.append([a] + sorted(found, key=found.get) + [b])
    crossings = np.array([[p.real, p.imag] for p in points[given:]]).reshape(-1, 2)
    return crossings, chains


def triangulate(points, sides, constraints, scale):
    """A triangulation (list of index triples, counter-clockwise) of the triangle with corners
    points 0, 1, 2 (counter-clockwise), whose vertices are all `points` (n, 2): `sides[k]` lists
    the points on side k (corner k → k + 1) in order from corner k; the points not on a side lie
    inside. Every pair of `constraints` becomes an edge (they must not cross, and no point may lie
    inside one: see `arrange`)."""
    z = [complex(x, y) for x, y in np.asarray(points, dtype=np.float64).tolist()]
    mesh = _Triangulation(z, COINCIDENT * scale * scale)
    mesh.add((0, 1, 2))
    on_side = set()
    for k in range(3):
        previous = k
        for p in sides[k]:
            mesh.split_edge(previous, (k + 1) % 3, p)
            previous = p
            on_side.add(p)
    for p in range(3, len(z)):
        if p not in on_side:
            mesh.insert(p)
    for a, b in constraints:
        if a != b:
            mesh.recover(a, b)
    return list(mesh.triangles.values())


class _Triangulation:
    """Triangles by id, and the triangle on the left of each directed edge."""

    def __init__(self, z, area_tolerance):
        self.z = z
        self.tolerance = area_tolerance
        self.triangles = {}
        self.left = {}
        self.next_id = 0

    def add(self, triangle):
        self.triangles[self.next_id] = triangle
        a, b, c = triangle
        self.left[(a, b)] = self.left[(b, c)] = self.left[(c, a)] = self.next_id
        self.next_id += 1

    def remove(self, tid):
        a, b, c = self.triangles.pop(tid)
        for edge in ((a, b), (b, c), (c, a)):
            del self.left[edge]

    def orient(self, a, b, c):
        """Twice the signed area of (a, b, c), 0 within the tolerance."""
        value = ((self.z[b] - self.z[a]).conjugate() * (self.z[c] - self.z[a])).imag
        return 0.0 if abs(value) <= self.tolerance else value

    def split_edge(self, a, b, p):
        """Split the edge a → b (and its twin, if any) at point p lying on it."""
        for u, v in ((a, b), (b, a)):
            tid = self.left.get((u, v))
            if tid is None:
                continue
            triangle = self.triangles[tid]
            w = triangle[(triangle.index(u) + 2) % 3]
            self.remove(tid)
            self.add((u, p, w))
            self.add((p, v, w))

    def insert(self, p):
        """Insert inner point p into the triangle (or onto the edge) holding it."""
        for tid, (a, b, c) in list(self.triangles.items()):
            sides = (self.orient(a, b, p), self.orient(b, c, p), self.orient(c, a, p))
            if min(sides) < 0:
                continue
            zero = [edge for edge, side in zip(((a, b), (b, c), (c, a)), sides) if side == 0]
            if not zero:
                self.remove(tid)
                self.add((a, b, p))
                self.add((b, c, p))
                self.add((c, a, p))
            elif len(zero) == 1:
                self.split_edge(*zero[0], p)
            else:
                raise ManifoldError("cut: two cut points fall on one spot of a triangle (below the snapping "
                                    "tolerance)")
            return
        raise ManifoldError("cut: a cut point lies outside its triangle")

    def crosses(self, a, b, u, v):
        """Whether the edge u–v crosses the segment a–b strictly inside both."""
        if u in (a, b) or v in (a, b):
            return False
        return (self.orient(a, b, u) * self.orient(a, b, v) < 0) and (self.orient(u, v, a) * self.orient(u, v, b) < 0)

    def recover(self, a, b):
        """Make the segment a–b an edge by flipping the edges that cross it."""
        if (a, b) in self.left or (b, a) in self.left:
            return
        crossing = [edge for edge in self.left if edge[0] < edge[1] or edge[::-1] not in self.left]
        crossing = [edge for edge in crossing if self.crosses(a, b, *edge)]
        patience = 64 * (len(crossing) + 1) ** 2
        while crossing:
            patience -= 1
            if patience < 0:
                raise ManifoldError("cut: could not insert a cut segment into its triangle (a degenerate triangle)")
            u, v = crossing.pop(0)
            flipped = self.flip(u, v)
            if flipped is None:
                crossing.append((u, v))
            elif self.crosses(a, b, *flipped):
                crossing.append(flipped)
        if (a, b) not in self.left and (b, a) not in self.left:
            raise ManifoldError("cut: a cut segment passes through a cut point of its triangle")

    def flip(self, u, v):
        """Flip the edge u–v of a convex quadrilateral; the new edge, or None where the
        quadrilateral is not strictly convex."""
        first, second = self.left.get((u, v)), self.left.get((v, u))
        if first is None or second is None:
            return None
        t1, t2 = self.triangles[first], self.triangles[second]
        r = t1[(t1.index(u) + 2) % 3]
        s = t2[(t2.index(v) + 2) % 3]
        if not (self.orient(r, s, u) < 0 < self.orient(r, s, v) or self.orient(r, s, v) < 0 < self.orient(r, s, u)):
            return None
        if self.orient(s, v, r) <= 0 or self.orient(r, u, s) <= 0:
            return None
        self.remove(first)
        self.remove(second)
        self.add((s, v, r))
        self.add((r, u, s))
        return (r, s)


def _crossing(a, b, c, d, tolerance):
    """The point where segments a–b and c–d cross strictly inside both, or None."""
    ab, cd = b - a, d - c
    denominator = (ab.conjugate() * cd).imag
    if abs(denominator) <= tolerance * (abs(ab) + abs(cd)):
        return None
    s = ((c - a).conjugate() * cd).imag / denominator
    t = ((c - a).conjugate() * ab).imag / denominator
    if 0.0 < s < 1.0 and 0.0 < t < 1.0:
        return a + s * ab
    return None


def _parameter(a, b, p):
    ab = b - a
    norm = (ab * ab.conjugate()).real
    return ((p - a) * ab.conjugate()).real / norm if norm > 0 else 0.0


def _find(points, p, tolerance):
    for k, q in enumerate(points):
        if abs(p - q) <= tolerance:
            return k
    return None
