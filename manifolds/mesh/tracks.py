"""A curve on a mesh as straight pieces inside single triangles: what a cut inserts and what a band
measures from.

A curve is given as a polyline of surface points (its samples, (k, 4)). Between two samples that
share a triangle the piece is the straight segment there. Between samples farther apart the curve
is carried by the exact shortest geodesic between them: straight in the unfolding of the triangles
it crosses, so it is a chain of straight pieces, one per triangle, meeting on the edges. That is
the curve the polyline stands for on the surface (the de Casteljau curve between two of its
samples is closer to this geodesic than to any other path, and consecutive samples of a curve are
a few edges apart at most), it is certified, and the searches of all gaps run together. A straight
3D chord projected onto the surface would leave the triangles' planes wherever the surface bends,
and could jump across a fold; the geodesic stays on the surface by construction.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import ManifoldError
from .exact import _containing


@dataclass
class Track:
    """A curve on a MeshSurface as straight pieces in triangles.

    nodes (n, 4): surface points where pieces meet, in order along the curve (each given in one
    triangle holding it); piece k runs inside triangle `triangles[k]` from node `start[k]` to node
    `end[k]` = start[k] + 1 (the last piece of a closed curve ends at node 0). `sample[i]` is the
    index of the curve sample that node i is, or −1 for a node where the curve crosses an edge
    between samples. `closed`: the curve returns to its first sample."""
    nodes: np.ndarray
    triangles: np.ndarray
    start: np.ndarray
    end: np.ndarray
    sample: np.ndarray
    closed: bool

    def barycentric(self, surface, piece_nodes, triangles):
        """The barycentric coordinates (k, 3) of nodes `piece_nodes` (k,) in `triangles` (k,),
        each of which holds its node."""
        out = np.empty((len(piece_nodes), 3))
        for i, (node, triangle) in enumerate(zip(np.asarray(piece_nodes).tolist(), np.asarray(triangles).tolist())):
            point = self.nodes[node]
            if int(point[0]) == triangle:
                out[i] = point[1:]
                continue
            for other, bary in _containing(surface.exact_geodesics, point):
                if other == triangle:
                    out[i] = bary
                    break
            else:
                raise ManifoldError(f"track: triangle {triangle} does not hold node {node}")
        return out

    def segments(self, surface):
        """(triangles (m,), start barycentrics (m, 3), end barycentrics (m, 3)) of every piece."""
        return (self.triangles, self.barycentric(surface, self.start, self.triangles),
                self.barycentric(surface, self.end, self.triangles))


def trace(surface, points, closed=False, name="curve"):
    """The Track of a curve given by its samples (k, 4) on `surface` (k ≥ 1; one sample is a
    point). `closed`: join the last sample back to the first (a repeated first sample at the end
    is dropped)."""
    points = surface.check(np.asarray(points, dtype=np.float64).reshape(-1, 4), name)
    if len(points) == 0:
        raise ManifoldError(f"{name}: no samples")
    if closed and len(points) > 1 and np.array_equal(surface.positions(points[0]), surface.positions(points[-1])):
        points = points[:-1]
    surface.same_component(points, name)
    count = len(points)
    pairs = [(i, i + 1) for i in range(count - 1)] + ([(count - 1, 0)] if closed and count > 2 else [])
    shared = [_shared_triangle(surface, points[a], points[b]) for a, b in pairs]
    far = [k for k, triangle in enumerate(shared) if triangle is None]
    paths = {}
    if far:
        rows = np.array([pairs[k] for k in far])
        for k, path in zip(far, surface.shortest_paths.exact_paths(points[rows[:, 0]], points[rows[:, 1]])):
            paths[k] = path
    nodes, sample, triangles = [points[0]], [0], []
    for k, (a, b) in enumerate(pairs):
        if k in paths:
            crossings = paths[k].points()[1:-1]
            for triangle, crossing in zip(paths[k].triangles[:-1].tolist(), crossings):
                triangles.append(triangle)
                nodes.append(crossing)
                sample.append(-1)
            triangles.append(int(paths[k].triangles[-1]))
        else:
            triangles.append(shared[k])
        nodes.append(points[b])
        sample.append(b)
    if closed and count > 2:
        nodes, sample = nodes[:-1], sample[:-1]      # the last piece ends at node 0
    nodes = np.array(nodes, dtype=np.float64).reshape(-1, 4)
    start = np.arange(len(triangles), dtype=np.int64)
    end = start + 1
    if closed and count > 2:
        end[-1] = 0
    return Track(nodes, np.array(triangles, dtype=np.int64), start, end, np.array(sample, dtype=np.int64),
                 bool(closed and count > 2))


def _shared_triangle(surface, a, b):
    """A triangle holding both surface points, or None: a's own where it holds b."""
    if int(a[0]) == int(b[0]):
        return int(a[0])
    inside = (np.count_nonzero(a[1:] > 0) == 3, np.count_nonzero(b[1:] > 0) == 3)
    if inside[0] and inside[1]:
        return None
    solver = surface.exact_geodesics
    first = [t for t, _ in _containing(solver, a)]
    second = {t for t, _ in _containing(solver, b)}
    return next((t for t in first if t in second), None)
