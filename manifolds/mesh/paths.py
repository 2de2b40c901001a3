"""Geodesic paths on a mesh as pieces inside single triangles, and what is done with one found:
its parts, its reverse, and which paths a change of the surface cannot have reached."""

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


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
    # its sleeve laid out as the search left it (see Layout.unfold), until a stretch takes it to
    # warm-start a nearby path
    layout: tuple = field(default=None, repr=False, compare=False)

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
        is straight in its unfolding: it passes no vertex, and the path's layout or None). The
        layout is handed over, not kept: along a curve each path guides the next one once, and
        the many paths a surface remembers would otherwise each hold one."""
        first, last = self._piece_at(low)[0], self._piece_at(high)[0]
        layout, self.layout = self.layout, None
        return (self.point_at(low), self.triangles[first:last + 1].tolist(), self.point_at(high),
                self.bends == 0, layout)

    @cached_property
    def _cumulative(self):
        return np.cumsum(self.lengths)           # read by every point taken off the path

    def _piece_at(self, fraction):
        """(piece index, fraction of that piece) at arc-length `fraction` of the path."""
        if fraction >= 1.0:
            return len(self.lengths) - 1, 1.0      # the last piece, past any of zero length
        cumulative = self._cumulative
        total = cumulative[-1] if len(cumulative) else 0.0
        if total <= 0.0:
            return 0, 0.0
        goal = min(max(fraction, 0.0), 1.0) * total
        k = int(min(np.searchsorted(cumulative, goal), len(cumulative) - 1))
        before = cumulative[k] - self.lengths[k]
        return k, 0.0 if self.lengths[k] <= 0 else (goal - before) / self.lengths[k]


def first_direction(mesh, triangles, starts, ends, lengths):
    """The unit 3D direction of a path's first piece of nonzero length (see GeodesicPath)."""
    nonzero = np.flatnonzero(lengths > 0)
    k = int(nonzero[0]) if len(nonzero) else 0
    direction = (ends[k] - starts[k]) @ mesh.vertices[mesh.triangles[triangles[k]]]
    norm = np.linalg.norm(direction)
    return direction / norm if norm > 0 else direction


def part(mesh, path, low, high):
    """The part of `path` between arc-length fractions low ≤ high, as a path of its own: a part
    of a shortest path is the shortest path between its points (and so for a locally shortest
    one)."""
    first, at_first = path._piece_at(low)
    last, at_last = path._piece_at(high)
    pieces = slice(first, last + 1)
    triangles, starts, ends = path.triangles[pieces].copy(), path.start[pieces].copy(), path.end[pieces].copy()
    lengths = path.lengths[pieces].copy()
    starts[0] = (1.0 - at_first) * path.start[first] + at_first * path.end[first]
    ends[-1] = (1.0 - at_last) * path.start[last] + at_last * path.end[last]
    if first == last:
        lengths[0] *= at_last - at_first
    else:
        lengths[0] *= 1.0 - at_first
        lengths[-1] *= at_last
    # it passes a vertex where pieces end at one (a run of them, round the vertex's fan)
    at_vertex = np.max(ends[:-1], axis=1) >= 1.0
    bends = int(np.count_nonzero(at_vertex[1:] & ~at_vertex[:-1])) + int(at_vertex[:1].sum())
    return GeodesicPath(triangles, starts, ends, lengths, first_direction(mesh, triangles, starts, ends, lengths),
                        bends=bends)


def reversed_path(mesh, path):
    """The same path walked from its end to its start."""
    triangles, starts, ends, lengths = path.triangles[::-1], path.end[::-1], path.start[::-1], path.lengths[::-1]
    return GeodesicPath(triangles.copy(), starts.copy(), ends.copy(), lengths.copy(),
                        first_direction(mesh, triangles, starts, ends, lengths), bends=path.bends)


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
