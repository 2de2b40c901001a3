"""A polyhedral surface as a manifold: ingested once, then queried many times.

A surface point is (triangle, barycentric coordinates), stored as a float array
``(..., 4) = (triangle index, b0, b1, b2)`` so that the de Casteljau engine can batch it like any
other point. Triangles are those of the internal triangulation; `face_of` maps them back to the
input faces.
"""

from functools import cached_property

import numpy as np

from .. import tolerances
from ..errors import ManifoldError, as_float_array, fail_where
from ..space import Space
from .locate import TriangleGrid
from .topology import Topology, polygons_to_triangles, weld_vertices


def _corner_angles(vertices, triangles):
    """Interior angles (T, 3) at each corner, by atan2 of |cross| and dot (accurate near 0 and π)."""
    p = vertices[triangles]
    out = np.roll(p, -1, axis=1) - p   # towards the next corner
    back = np.roll(p, 1, axis=1) - p   # towards the previous corner
    return np.arctan2(np.linalg.norm(np.cross(out, back), axis=-1), np.sum(out * back, axis=-1))


class MeshSurface(Space):
    """A triangle or polygon mesh as a metric surface.

    vertices: (V, 3). faces: a (F, k) index array or a sequence of index sequences (n-gons are
    fan-triangulated); or give `triangles` (T, 3) with `triangle_face` (T,) directly, e.g. from
    Blender's loop_triangles. Vertices at identical positions are welded, faces that collapse to a
    repeated vertex are dropped (listed in `dropped_faces`). Raises ManifoldError for indices out of
    range, non-finite positions, non-manifold edges or vertices, and inconsistent winding.
    """

    point_shape = (4,)

    def __init__(self, vertices, faces=None, *, triangles=None, triangle_face=None, name="mesh"):
        self.name = name
        vertices = as_float_array(vertices, "vertices")
        if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 3:
            raise ManifoldError(f"vertices: expected shape (V ≥ 3, 3), got {vertices.shape}")
        if triangles is None:
            if faces is None:
                raise ManifoldError("give faces or triangles")
            triangles, triangle_face = polygons_to_triangles(faces)
        else:
            triangles = np.asarray(triangles, dtype=np.int64)
            if triangles.ndim != 2 or triangles.shape[1] != 3:
                raise ManifoldError(f"triangles: expected shape (T, 3), got {triangles.shape}")
            triangle_face = (np.arange(len(triangles)) if triangle_face is None
                             else np.asarray(triangle_face, dtype=np.int64))
        out_of_range = (triangles < 0) | (triangles >= len(vertices))
        if np.any(out_of_range):
            t = int(np.argmax(out_of_range.any(axis=1)))
            raise ManifoldError(f"faces[{int(triangle_face[t])}]: vertex index out of range 0..{len(vertices) - 1}: "
                                f"{triangles[t].tolist()}")
        welded, self.input_vertex = weld_vertices(vertices)
        triangles = self.input_vertex[triangles]
        collapsed = ((triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2])
                     | (triangles[:, 2] == triangles[:, 0]))
        self.dropped_faces = np.unique(triangle_face[collapsed])
        triangles, triangle_face = triangles[~collapsed], triangle_face[~collapsed]
        if len(triangles) == 0:
            raise ManifoldError("mesh: no faces left with three distinct vertices")
        self.vertices = welded
        self.triangles = triangles
        self.triangle_face = triangle_face
        # the first input vertex of each welded one, to name vertices in messages
        first_input = np.full(len(welded), len(vertices), dtype=np.int64)
        np.minimum.at(first_input, self.input_vertex, np.arange(len(vertices)))
        self.topology = Topology(triangles, len(welded), triangle_face, vertex_label=first_input)
        self.scale = float(np.linalg.norm(welded.max(axis=0) - welded.min(axis=0)))
        self.corner_angle = _corner_angles(welded, triangles)
        self.angle_sum = np.bincount(triangles.reshape(-1), self.corner_angle.reshape(-1),
                                     minlength=len(welded))
        edges = welded[self.topology.target] - welded[self.topology.origin]
        self.edge_length = np.linalg.norm(edges, axis=1)           # per half-edge
        cross = np.cross(welded[triangles[:, 1]] - welded[triangles[:, 0]],
                         welded[triangles[:, 2]] - welded[triangles[:, 0]])
        self.area = 0.5 * np.linalg.norm(cross, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            normals = cross / (2.0 * self.area[:, None])
        self.normal = np.where(self.area[:, None] > tolerances.SINGULAR * self.scale ** 2, normals, 0.0)

    # -- surface points ------------------------------------------------------------------------
    @property
    def component(self):
        """Connected component label of each triangle."""
        return self.topology.component

    def surface_points(self, triangle, barycentric):
        triangle = np.asarray(triangle, dtype=np.float64)
        return np.concatenate([triangle[..., None], np.asarray(barycentric, dtype=np.float64)], axis=-1)

    @staticmethod
    def split(points):
        """(triangle indices (int), barycentric coordinates (..., 3))."""
        points = np.asarray(points, dtype=np.float64)
        return points[..., 0].astype(np.int64), points[..., 1:]

    def positions(self, points):
        """3D positions (..., 3) of surface points (..., 4)."""
        triangle, bary = self.split(points)
        return np.einsum("...i,...ij->...j", bary, self.vertices[self.triangles[triangle]])

    def face_of(self, points):
        """The input face index of each surface point."""
        return self.triangle_face[self.split(points)[0]]

    def at_vertices(self, indices, name="vertex indices"):
        """Surface points at input vertices (indices into the vertices given at ingestion)."""
        indices = np.asarray(indices)
        if indices.dtype.kind not in "iu":
            raise ManifoldError(f"{name}: expected integer vertex indices, got dtype {indices.dtype}")
        fail_where((indices < 0) | (indices >= len(self.input_vertex)), name,
                   f"vertex index out of range 0..{len(self.input_vertex) - 1}", indices)
        welded = self.input_vertex[indices]
        fail_where(~self.topology.vertex_used[welded], name, "vertex belongs to no face", indices)
        corner = self.topology.vertex_corner[welded]
        bary = np.zeros(indices.shape + (3,))
        np.put_along_axis(bary, (corner % 3)[..., None], 1.0, axis=-1)
        return self.surface_points(corner // 3, bary)

    @cached_property
    def grid(self):
        return TriangleGrid(self.vertices, self.triangles)

    def closest_points(self, positions, name="positions"):
        """The closest surface points (k, 4) to 3D positions (k, 3), and their distances (k,)."""
        positions = as_float_array(positions, name).reshape(-1, 3)
        found = [self.grid.closest(p) for p in positions]
        points = self.surface_points([f[0] for f in found], np.array([f[1] for f in found]).reshape(-1, 3))
        return points, np.array([f[2] for f in found])

    def to_surface_points(self, controls, name="control points", max_distance=None):
        """Control points given as vertex indices (k,), surface points (k, 4) or 3D positions
        (k, 3) near the surface (bound to the closest surface point; farther than `max_distance`
        is an error when it is given)."""
        array = np.asarray(controls)
        if array.dtype.kind in "iu" and array.ndim == 1:
            return self.at_vertices(array, name)
        if array.ndim == 2 and array.shape[1] == 4:
            return self.check(array, name)
        if array.ndim == 2 and array.shape[1] == 3:
            points, distance = self.closest_points(array, name)
            if max_distance is not None:
                fail_where(distance > max_distance, name,
                           f"farther than {max_distance:g} from the surface", distance)
            return points
        raise ManifoldError(f"{name}: expected vertex indices (k,), surface points (k, 4) or "
                            f"positions (k, 3), got shape {array.shape} and dtype {array.dtype}")

    # -- membership ----------------------------------------------------------------------------
    def conditions(self, x):
        triangle = x[..., 0]
        valid = (triangle == np.round(triangle)) & (triangle >= 0) & (triangle < len(self.triangles))
        yield f"triangle index an integer in 0..{len(self.triangles) - 1}", np.where(valid, 0.0, np.inf)
        bary = x[..., 1:]
        yield "barycentric coordinates sum to 1", np.abs(bary.sum(axis=-1) - 1.0)
        yield "barycentric coordinates ≥ 0", np.maximum(0.0, -bary.min(axis=-1))

    def project(self, x):
        bary = np.clip(x[..., 1:], 0.0, None)
        return np.concatenate([x[..., :1], bary / bary.sum(axis=-1, keepdims=True)], axis=-1)

    def same_component(self, points, name="control points"):
        """Raise unless all surface points lie on one connected component."""
        labels = self.component[self.split(points)[0]].reshape(-1)
        fail_where(labels != labels[0], name,
                   "lies on a different connected component of the mesh than the first control point "
                   "(no geodesic joins them)")
