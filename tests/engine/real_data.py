"""Real meshes for the tests (scans and CAD models shipped by pymeshlab and pyvista, fetched by
dev/real_meshes.py into $MANIFOLD_BEZIER_MESHES), and the exact oracle's view of surface points."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "dev"))
import real_meshes  # noqa: E402  (dev/real_meshes.py)

DIRECTORY = os.environ.get("MANIFOLD_BEZIER_MESHES") or os.path.join(
    os.path.dirname(__file__), "..", "..", ".venvs", "meshes")


def load(name):
    """(vertices (V, 3), faces (F, 3)) of a real mesh as its file has them. Skipped where the
    meshes were not fetched, unless the test command asked for every tier."""
    path = os.path.join(DIRECTORY, name)
    if not os.path.exists(path):
        if os.environ.get("MANIFOLD_BEZIER_REQUIRE_BPY"):
            raise FileNotFoundError(f"{path}: run dev/test.sh, which fetches the real meshes")
        pytest.skip(f"{name} not fetched (dev/real_meshes.py)")
    if not name.endswith(".obj") and not os.environ.get("MANIFOLD_BEZIER_REQUIRE_BPY"):
        pytest.importorskip("trimesh")              # dev/test.sh installs it
    return real_meshes.load(path)


def oracle(vertices, triangles):
    """pygeodesic's exact (MMP) algorithm on a triangle mesh, with its unused vertices dropped
    (it refuses them), and the map from the given vertex numbers to its own."""
    pygeodesic = pytest.importorskip("pygeodesic.geodesic")
    used = np.unique(triangles)
    number = np.full(len(vertices), -1, dtype=np.int64)
    number[used] = np.arange(len(used))
    return pygeodesic.PyGeodesicAlgorithmExact(np.ascontiguousarray(vertices[used]), number[triangles]), number


def points_as_vertices(mesh, points):
    """The surface of `mesh` (a MeshSurface) with each surface point made a vertex, for an oracle
    that measures between vertices only: a point inside a triangle splits it in three, one on an
    edge splits both triangles beside it in two, one at a vertex is that vertex. The same surface,
    so its vertex distances are the points' distances. Returns (vertices, triangles, the vertex of
    each point)."""
    vertices = list(mesh.vertices)
    triangles = [list(t) for t in mesh.triangles.tolist()]
    pieces = {t: [t] for t in range(len(triangles))}          # each input triangle's current pieces
    ids = []
    for point in np.asarray(points, dtype=np.float64):
        origin, bary = int(point[0]), point[1:]
        position = mesh.positions(point)
        if np.count_nonzero(bary > 0) == 1:
            ids.append(int(mesh.triangles[origin, int(np.argmax(bary))]))
            continue
        holder, weights = _locate(vertices, triangles, pieces[origin], position)
        new = len(vertices)
        vertices.append(position)
        ids.append(new)
        corners = triangles[holder]
        if weights.max() >= 1.0 - 1e-12:                          # at a vertex up to rounding
            ids.append(int(corners[int(np.argmax(weights))]))
            vertices.pop()
            continue
        zero = np.flatnonzero(weights <= 1e-12)
        if len(zero) == 0:
            a, b, c = corners
            triangles[holder] = [a, b, new]
            triangles += [[b, c, new], [c, a, new]]
            pieces[origin] += [len(triangles) - 2, len(triangles) - 1]
            continue
        k = int(zero[0])
        a, b = corners[(k + 1) % 3], corners[(k + 2) % 3]        # the edge it lies on
        for t in range(len(triangles)):
            row = triangles[t]
            if a in row and b in row:
                j = row.index(a)
                if row[(j + 1) % 3] == b:                         # a → b, third corner c
                    c = row[(j + 2) % 3]
                    triangles[t] = [a, new, c]
                    triangles.append([new, b, c])
                elif row[(j + 2) % 3] == b:                       # b → a
                    c = row[(j + 1) % 3]
                    triangles[t] = [b, new, c]
                    triangles.append([new, a, c])
                else:
                    continue
                owner = next(o for o, held in pieces.items() if t in held)
                pieces[owner].append(len(triangles) - 1)
    return np.array(vertices), np.array(triangles, dtype=np.int64), ids


def _locate(vertices, triangles, candidates, position):
    """The candidate triangle holding `position`, and its barycentric coordinates there."""
    best = None
    for t in candidates:
        corners = np.array([vertices[i] for i in triangles[t]])
        first, second, offset = corners[1] - corners[0], corners[2] - corners[0], position - corners[0]
        gram = np.array([[first @ first, first @ second], [first @ second, second @ second]])
        b1, b2 = np.linalg.solve(gram, [first @ offset, second @ offset])
        weights = np.array([1.0 - b1 - b2, b1, b2])
        if best is None or weights.min() > best[1].min():
            best = (t, weights)
    return best
