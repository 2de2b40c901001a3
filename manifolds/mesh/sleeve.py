"""A sleeve of triangles laid out in the plane, and the funnel algorithm through it.

A sleeve is a sequence of triangles, each sharing an edge with the next. It unfolds isometrically
into the plane, where the shortest path inside it is found by the funnel algorithm: straight
across every edge, bending only at sleeve vertices. The layout is plain Python (sleeves are a few
dozen to a few hundred triangles, where numpy's cost per call would be most of the work), each
triangle placed across the edge it shares with the one before from the mesh's 3D frames.
"""

from functools import cached_property

import numpy as np

from ..errors import ManifoldError
from .paths import GeodesicPath, first_direction


class Layout:
    """Sleeve layouts on a MeshSurface."""

    def __init__(self, mesh):
        self.mesh = mesh
        self.topo = mesh.topology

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
        crossed = self.across(base + k, right, left)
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
        return 0, [self.placed_alone([sleeve[0]])[0].tolist()], []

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

    def placed_alone(self, triangles):
        """Each triangle's corners placed in its own plane (`MeshSurface.frames`), as complex
        numbers (n, 3): corner 0 at 0, corner 1 on the positive real axis, corner 2 above it
        (triangles are counter-clockwise about their normals)."""
        length, x, y = self.mesh.frames[3 * np.asarray(triangles, dtype=np.int64)].T
        local = np.zeros((len(length), 3), dtype=np.complex128)
        local[:, 1] = length
        local[:, 2] = x + 1j * y
        return local

    def across(self, half, a, b):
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

    @staticmethod
    def funnel(start, end, portals):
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

    def pieces(self, sleeve, portals, path, source, target):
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
        return GeodesicPath(sleeve, starts, ends, lengths, first_direction(mesh, sleeve, starts, ends, lengths),
                            bends=len(path) - 2)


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


def _in_plane(point, corners):
    """The 2D position (complex) of a surface point (4,) in its triangle laid out at `corners`
    (three complex numbers, in mesh corner order)."""
    a, b, c = point[1:].tolist()
    return a * corners[0] + b * corners[1] + c * corners[2]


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
