"""Many straight paths at once: lines walked across the triangles in lockstep with numpy.

For each pair, the line from the source along the 3D chord to the target, projected into the
source's triangle, is walked across the triangles, every pair in step; where it reaches the
target's triangle but the segment between the ends, in the walk's own unfolding, misses an edge it
crossed, it is aimed along that segment and walked again (shooting). A segment that passes strictly
inside every edge it crosses is a straight geodesic: a locally shortest path with no bend.
"""

import math

import numpy as np

from .paths import GeodesicPath


class Shooting:
    """Lockstep straight walks on a MeshSurface (see the module)."""

    def __init__(self, mesh, layout):
        self.mesh = mesh
        self.topo = mesh.topology
        self.layout = layout

    def shoot(self, sources, targets, retries=2):
        """Straight paths for many pairs of surface points at once (sources, targets: (n, 4), each
        inside a triangle; a source in one of zero area has no plane to aim in and gives None):
        the line from each source along the 3D chord to its target, projected into the source's
        triangle, is walked across the triangles, all pairs in step with numpy; where it reaches
        the target's triangle but the segment between the ends, in the walk's own unfolding,
        misses an edge it crossed, it is aimed along that segment and walked again, up to
        `retries` times (shooting, as `LocallyShortest.straight_sleeve` does for one pair). Returns per pair a
        GeodesicPath where the segment passes strictly inside every edge it crosses, a straight
        geodesic through no vertex (locally shortest); else None (the line met a vertex or the
        boundary, or ran past the target)."""
        sources, targets = np.asarray(sources, dtype=np.float64), np.asarray(targets, dtype=np.float64)
        first, goal = sources[:, 0].astype(np.int64), targets[:, 0].astype(np.int64)
        placed = self.layout.placed_alone(first)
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
