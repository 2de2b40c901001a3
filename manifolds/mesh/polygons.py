"""Polygon meshes as Blender stores them (faces as runs of loops, a loop being a face's corner),
and the interpolation that carries attributes from one mesh to a mesh made from it.

Blender's arrays map one to one: `polygons.foreach_get("loop_start" | "loop_total")` and
`loops.foreach_get("vertex_index")`. Faces may be given as a list of index lists instead.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import ManifoldError, as_float_array, fail_where


class Polygons:
    """A polygon mesh: vertices (V, 3) and faces as loops — face f's corners are the loops
    loop_start[f] … loop_start[f] + loop_total[f] − 1, in winding order, loop l sitting at vertex
    loop_vertex[l]. Validated at construction (ManifoldError naming the face)."""

    def __init__(self, vertices, loop_start, loop_total, loop_vertex):
        self.vertices = as_float_array(vertices, "vertices")
        if self.vertices.ndim != 2 or self.vertices.shape[1] != 3:
            raise ManifoldError(f"vertices: expected shape (V, 3), got {self.vertices.shape}")
        self.loop_start = _integers(loop_start, "loop_start")
        self.loop_total = _integers(loop_total, "loop_total")
        self.loop_vertex = _integers(loop_vertex, "loop_vertex")
        if self.loop_start.shape != self.loop_total.shape or self.loop_start.ndim != 1:
            raise ManifoldError(f"loop_start and loop_total: expected one entry per face, got shapes "
                                f"{self.loop_start.shape} and {self.loop_total.shape}")
        fail_where(self.loop_total < 3, "loop_total", "a face needs at least 3 corners", self.loop_total)
        fail_where((self.loop_start < 0) | (self.loop_start + self.loop_total > len(self.loop_vertex)), "loop_start",
                   f"the face's loops run beyond the {len(self.loop_vertex)} loops given", self.loop_start)
        fail_where((self.loop_vertex < 0) | (self.loop_vertex >= len(self.vertices)), "loop_vertex",
                   f"vertex index out of range 0..{len(self.vertices) - 1}", self.loop_vertex)

    @classmethod
    def trusted(cls, vertices, loop_start, loop_total, loop_vertex):
        """From arrays made by the engine itself (int64, consistent): no checks, no copies."""
        polygons = cls.__new__(cls)
        polygons.vertices, polygons.loop_start, polygons.loop_total, polygons.loop_vertex = (
            vertices, loop_start, loop_total, loop_vertex)
        return polygons

    @classmethod
    def from_faces(cls, vertices, faces):
        """From faces as a (F, k) index array or a sequence of index sequences."""
        if isinstance(faces, np.ndarray) and faces.ndim == 2:
            total = np.full(len(faces), faces.shape[1], dtype=np.int64)
            flat = faces.reshape(-1)
        else:
            try:
                total = np.array([len(face) for face in faces], dtype=np.int64)
                flat = np.concatenate([np.asarray(face).reshape(-1) for face in faces]) if len(total) else np.zeros(0)
            except TypeError:
                raise ManifoldError("faces: expected a (F, k) index array or a sequence of index sequences") from None
        start = np.concatenate([[0], np.cumsum(total)[:-1]]).astype(np.int64)
        return cls(vertices, start, total, flat)

    @property
    def face_count(self):
        return len(self.loop_start)

    def face(self, f):
        """The vertices of face f in winding order."""
        start = int(self.loop_start[f])
        return self.loop_vertex[start:start + int(self.loop_total[f])]

    def faces(self):
        """Every face as a list of vertex indices."""
        return [self.face(f).tolist() for f in range(self.face_count)]

    @cached_property
    def loop_face(self):
        """The face of each loop (L,), −1 for loops no face uses."""
        face = np.full(len(self.loop_vertex), -1, dtype=np.int64)
        face[_ranges(self.loop_start, self.loop_total)] = np.repeat(np.arange(self.face_count), self.loop_total)
        return face

    def next_loop(self, loops):
        """The loop after each of `loops` in its face (wrapping round)."""
        loops = np.asarray(loops, dtype=np.int64)
        face = self.loop_face[loops]
        start, total = self.loop_start[face], self.loop_total[face]
        return start + (loops - start + 1) % total

    def triangle_loops(self, surface, triangles):
        """The loops (k, 3) of the corners of a MeshSurface's `triangles` (k,): each corner as the
        corner of the input face its triangle came from. The surface must have been made from
        these faces (`MeshSurface(vertices, faces)` or from Blender's loop triangles)."""
        triangles = np.asarray(triangles, dtype=np.int64)
        out = np.empty((len(triangles), 3), dtype=np.int64)
        welded = surface.input_vertex
        for row, t in enumerate(triangles.tolist()):
            face = int(surface.triangle_face[t])
            if face >= self.face_count:
                raise ManifoldError(f"surface triangle {t} comes from face {face}, but the mesh has "
                                    f"{self.face_count} faces: the surface was made from another mesh")
            start = int(self.loop_start[face])
            corners = welded[self.face(face)].tolist()
            for k, vertex in enumerate(surface.triangles[t].tolist()):
                if vertex not in corners:
                    raise ManifoldError(f"surface triangle {t} has a corner at vertex {vertex} that face {face} lacks: "
                                        "the surface was made from another mesh")
                out[row, k] = start + corners.index(vertex)
        return out


@dataclass
class Interpolation:
    """How each element of a new mesh (vertex, loop) takes its attributes from the old mesh.

    Element i copies old element `source[i]` where source[i] ≥ 0; otherwise it is the weighted
    sum Σ_k weight[j, k] · old[index[j, k]] of row j = −1 − source[i] (three old elements at
    most; the weights sum to 1). Loops interpolate only over loops of the same old face, so a
    UV map that was continuous stays so, and a seam stays a seam.
    """
    source: np.ndarray
    index: np.ndarray
    weight: np.ndarray

    def __len__(self):
        return len(self.source)

    def __call__(self, values):
        """New values (n, ...) from old ones (N, ...): positions, UVs, colours, weights, shape keys."""
        values = np.asarray(values)
        out = values[np.maximum(self.source, 0)].astype(np.result_type(values.dtype, np.float64), copy=True)
        mixed = self.source < 0
        if mixed.any():
            rows = -1 - self.source[mixed]
            out[mixed] = np.einsum("nk,nk...->n...", self.weight[rows], values[self.index[rows]])
        return out

    def nearest(self, values):
        """New values taken from the old element of largest weight (for integer or boolean
        attributes: selection, face sets on loops, flags)."""
        values = np.asarray(values)
        out = values[np.maximum(self.source, 0)].copy()
        mixed = self.source < 0
        if mixed.any():
            rows = -1 - self.source[mixed]
            out[mixed] = values[self.index[rows, np.argmax(self.weight[rows], axis=1)]]
        return out

    def weights(self, i):
        """{old element: weight} of new element i."""
        s = int(self.source[i])
        if s >= 0:
            return {s: 1.0}
        found = {}
        for old, w in zip(self.index[-1 - s].tolist(), self.weight[-1 - s].tolist()):
            if w != 0.0:
                found[old] = found.get(old, 0.0) + w
        return found


def _integers(values, name):
    array = np.asarray(values)
    if array.dtype.kind not in "iu":
        if array.dtype.kind == "f" and np.all(np.isfinite(array)) and np.all(array == np.round(array)):
            return array.astype(np.int64)
        raise ManifoldError(f"{name}: expected integers, got {array.dtype}")
    return array.astype(np.int64).reshape(-1) if array.ndim <= 1 else array.astype(np.int64)


def _ranges(start, total):
    """The concatenated index ranges start[i] … start[i] + total[i] − 1."""
    total = np.asarray(total, dtype=np.int64)
    offsets = np.repeat(np.asarray(start, dtype=np.int64) - np.cumsum(total) + total, total)
    return offsets + np.arange(int(total.sum()))
