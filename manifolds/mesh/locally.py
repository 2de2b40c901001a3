"""Locally shortest geodesics: a sleeve tightened until every bend is locally shortest, and the
straight walks that find a sleeve at once.

The shortest path inside a sleeve (the funnel's) is straight across every edge and bends only at
sleeve vertices. Where it bends at an interior vertex whose angle on the other side of the path is
below π, it is not locally shortest: the sleeve is rerouted round that vertex the other way and the
funnel runs again. Every reroute shortens the path, so the loop ends with a geodesic that passes a
vertex only where both its angles are at least π. No certificate: another route may be shorter
(the exact search, exact.py, decides that).
"""

import math

import numpy as np

from ..errors import ManifoldError
from .graph import _without_backtracking
from .sleeve import Portals, _express_in, _in_plane

#: Angles (radians) within this of π count as π when deciding whether a bend is locally shortest.
ANGLE_SLACK = 1e-9
#: How many triangles a walk that ran past its target may pass beside it and be walked again.
REJOIN_REACH = 8


class LocallyShortest:
    """Locally shortest paths on a MeshSurface, from its search graph's sleeves and their layouts."""

    def __init__(self, mesh, graph, layout):
        self.mesh = mesh
        self.graph = graph
        self.layout = layout

    def tighten(self, sleeve, source, target, max_reroutes=10000, walk=False, walk_first=False, like=None):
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
            corners, portals = self.layout.unfold(sleeve, like)
            if walk and walk_first:
                walk, (walked, line) = False, self._walked(sleeve, corners, source, target)
                if line is not None:
                    return line                    # straight in its sleeve: locally shortest
            path = self.layout.funnel(_in_plane(source, corners[0]), _in_plane(target, corners[-1]), portals)
            length = sum(math.dist(a[0], b[0]) for a, b in zip(path[:-1], path[1:]))
            if kept is not None and length >= kept[0] * (1 - 1e-15):
                settled.update(vertex for _, _, _, vertex in changes)
                length, sleeve, corners, portals, path, source, target = kept
            kept = (length, sleeve, corners, portals, path, source, target)
            # reroute round every bend that is not locally shortest at once (their runs do not
            # overlap), then unfold again
            changes, reach = [], -1
            view = self.view(sleeve, corners)
            for k in range(1, len(path) - 1):
                vertex = path[k][1]
                if vertex < 0 or vertex in settled or mesh.topology.is_boundary_vertex.item(vertex):
                    continue
                far, first, last = self.far_side_angle(view, path, k)
                if far < math.pi - ANGLE_SLACK and first > reach:
                    way = self.way_round(sleeve, first, last, vertex)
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
            sleeve = self.replaced(sleeve, [change[:3] for change in changes])
        raise ManifoldError("geodesic: no locally shortest path found within the reroute limit")

    def way_round(self, sleeve, first, last, vertex):
        """The triangles from sleeve[first] to sleeve[last] around `vertex` the other way from
        the sleeve's own run between them, or None if the boundary blocks it."""
        forward = self.graph.turn(self.graph.corner(sleeve[first], vertex), clockwise=False) // 3
        return self.graph.walk_round(vertex, sleeve[first], sleeve[last], clockwise=forward == sleeve[first + 1])[0]

    @staticmethod
    def replaced(sleeve, changes):
        """The sleeve with each non-overlapping run sleeve[first..last] replaced by its way."""
        for first, last, way in sorted(changes, reverse=True):
            sleeve = sleeve[:first] + way + sleeve[last + 1:]
        return _without_backtracking(sleeve)

    def view(self, sleeve, corners):
        return self.mesh.triangles[sleeve].tolist(), corners, self.mesh.corner_angle[sleeve].tolist()

    def far_side_angle(self, view, path, k):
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

    def straight_sleeve(self, sleeve, corners, source, target, retries=2):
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
                    return self.straight_sleeve(walked, unfolded, source, target, retries - 1)
                return walked, straight
            crossed = self.layout.across(3 * triangle + k, a, b)
            if crossed is None:                               # the boundary, maybe past the target
                return self._rejoined(walked, passed, source, target, retries if placed else 0)
            triangle, entry, c = crossed
            walked.append(triangle)
            crossings.extend((entry, b, a, c))
            if goal_vertex >= 0 and vertex_at(3 * triangle + (entry + 2) % 3) == goal_vertex:
                return walked + self.graph.fan(goal_vertex, triangle, goal)[1:], None   # round it to its triangle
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
        rest = self.graph.nearby_sleeve(last, target, reach=REJOIN_REACH, search=False)
        if rest is None:
            return None
        joined = _without_loops(walked + rest[1:])
        return self.straight_sleeve(joined, self.layout.unfold(joined)[0], source, target, retries - 1)

    def _walked(self, sleeve, corners, source, target, shorter_than=math.inf):
        """`_straight_sleeve` as (walked triangles or None, its straight path or None), the path
        kept only when shorter than `shorter_than`."""
        walked = self.straight_sleeve(sleeve, corners, source, target)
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
        for _ in range(int(self.graph.vertex_offsets[vertex + 1] - self.graph.vertex_offsets[vertex])):
            if min(abs(side_a), abs(side_b)) <= slack:
                return None                                   # along an edge from the vertex
            if side_a < 0 < side_b:                           # inside this triangle's corner
                return walked, (triangle, (j + 1) % 3, a, b)
            # a left of the line: turn clockwise across s → a; else counter-clockwise across b → s
            if side_a > 0:
                crossed = self.layout.across(3 * triangle + j, start, a)
                if crossed is None:
                    return None
                triangle, entry, c = crossed
                j = (entry + 1) % 3
                a, b = c, a
            else:
                crossed = self.layout.across(3 * triangle + (j + 2) % 3, b, start)
                if crossed is None:
                    return None
                triangle, entry, c = crossed
                j = entry
                a, b = b, c
            walked.append(triangle)
            side_a, side_b = (back * (a - start)).imag, (back * (b - start)).imag
        return None

    def same_point(self, p, q):
        """Whether two surface points are one position (to 1e-12 of the mesh's size)."""
        return float(self.mesh._gap(p, q)) <= 1e-12 * self.mesh.scale

    def search(self, source, target):
        """(length, sleeve, corners, portals, path, source, target) of the locally shortest path
        from the graph search's sleeve."""
        return self.tighten(self.graph.initial_sleeve(source, target), source, target, walk=True, walk_first=True)

    def warm(self, source, target, guide):
        """As `search`, from `guide`, a stretch of a path found before that this one runs close to
        (see GeodesicPath.stretch): its sleeve joined to the new end points by the fewest
        triangles, its layout lent."""
        start, triangles, end, straight, layout = guide
        head, tail = self.graph.nearby_sleeve(source, start), self.graph.nearby_sleeve(end, target)
        sleeve = head + triangles[1:] + tail[1:]
        # a straight guide whose ends moved may walk the new line (a guide between the same
        # points, a part of a path, holds its line already); it walks at once when an end left
        # the guide's end triangle, where the line mostly leaves the joined sleeve
        walk = straight and not (self.same_point(source, start) and self.same_point(target, end))
        return self.tighten(_without_loops(sleeve), source, target, walk=walk, walk_first=len(head) > 1 or len(tail) > 1,
                            like=layout)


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
