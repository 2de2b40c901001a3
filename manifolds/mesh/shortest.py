"""Shortest geodesics between surface points of a triangle mesh (Fig. 5 of the paper): the exact
ones (exact.py, certified), and locally shortest ones (locally.py, fast), as GeodesicPaths.

The parts, each a module of one job: the search graph and first sleeves (graph.py), sleeve layout
and the funnel (sleeve.py), tightening to a locally shortest path and straight walks (locally.py),
many straight paths at once (shooting.py), the exact window propagation (exact.py), and paths
themselves (paths.py).
"""

import numpy as np

from ..errors import ManifoldError
from .graph import SearchGraph
from .locally import LocallyShortest
from .paths import part, reversed_path
from .shooting import Shooting
from .sleeve import Layout, _in_plane


class ShortestPaths:
    """Shortest-geodesic queries on a MeshSurface (set up once per mesh, queried many times)."""

    def __init__(self, mesh, graph=None):
        self.mesh = mesh
        self.graph = SearchGraph(mesh) if graph is None else graph
        self.layout = Layout(mesh)
        self.locally = LocallyShortest(mesh, self.graph, self.layout)
        self.shooting = Shooting(mesh, self.layout)

    def on(self, mesh):
        """These queries on another surface of the same connectivity (moved vertices), sharing
        the search graph (see SearchGraph.on)."""
        return ShortestPaths(mesh, self.graph.on(mesh))

    def path(self, source, target, guide=None, exact=True):
        """The shortest geodesic from surface point `source` (4,) to `target` (4,).

        `exact`: the shortest of all paths, certified by the exact search (`exact_paths`).
        Otherwise a locally shortest one: `guide`, a stretch of a path found before that this one
        runs close to (see GeodesicPath.stretch), warm-starts it; without a guide it starts from
        the graph search's sleeve."""
        mesh = self.mesh
        source, target = np.asarray(source, dtype=np.float64), np.asarray(target, dtype=np.float64)
        if mesh.component[int(source[0])] != mesh.component[int(target[0])]:
            raise ManifoldError("geodesic: the two points lie on different connected components")
        if exact:
            return self.exact_paths(source[None], target[None])[0]
        best = self.locally.search(source, target) if guide is None else self.locally.warm(source, target, guide)
        _, sleeve, corners, portals, path, source, target = best
        found = self.layout.pieces(sleeve, portals, path, source, target)
        found.layout = (sleeve, corners, portals)
        return found

    def exact_paths(self, sources, targets):
        """The shortest paths between many pairs of surface points (n, 4), found together by the
        exact search (`exact.ExactGeodesics`): each in the sleeve its windows crossed, by the
        funnel. A pair and its reverse give one path, walked both ways: the search runs from the
        end whose coordinates sort first."""
        sources, targets = np.asarray(sources, dtype=np.float64), np.asarray(targets, dtype=np.float64)
        flip = np.array([tuple(b.tolist()) < tuple(a.tolist()) for a, b in zip(sources, targets)], dtype=bool)
        starts, ends = np.where(flip[:, None], targets, sources), np.where(flip[:, None], sources, targets)
        found = []
        for certificate, reverse in zip(self.mesh.exact_geodesics.solve_many(starts, ends), flip.tolist()):
            path = self._certified(certificate)
            found.append(reversed_path(self.mesh, path) if reverse else path)
        return found

    def _certified(self, certificate):
        """The GeodesicPath of an exact search's certificate: the funnel's path through its sleeve
        (no longer than the search's path, which lies in that sleeve, and no shorter than the
        shortest: the same length)."""
        sleeve = certificate.sleeve
        corners, portals = self.layout.unfold(sleeve)
        path = self.layout.funnel(_in_plane(certificate.source, corners[0]), _in_plane(certificate.target, corners[-1]),
                                  portals)
        found = self.layout.pieces(sleeve, portals, path, certificate.source, certificate.target)
        found.layout = (sleeve, corners, portals)
        return found

    def reversed(self, path):
        """The same path walked from its end to its start."""
        return reversed_path(self.mesh, path)

    def part(self, path, low, high):
        """The part of `path` between arc-length fractions low ≤ high (see paths.part)."""
        return part(self.mesh, path, low, high)

    def shoot(self, sources, targets, retries=2):
        """Straight paths for many pairs at once, or None per pair (see Shooting.shoot)."""
        return self.shooting.shoot(sources, targets, retries)
