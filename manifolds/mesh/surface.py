"""A polyhedral surface as a manifold: ingested once, then queried many times.

A surface point is (triangle, barycentric coordinates), stored as a float array
``(..., 4) = (triangle index, b0, b1, b2)`` so that the de Casteljau engine can batch it like any
other point. Triangles are those of the internal triangulation; `face_of` maps them back to the
input faces.
"""

from collections import OrderedDict
from functools import cached_property

import numpy as np

from .. import tolerances
from ..errors import Interrupted, ManifoldError, as_float_array, check_trailing_shape, fail_where
from ..basic import BasicFunction, dynamical
from ..space import Space
from .locate import TriangleGrid, closest_near_vertices, closest_on_triangles, nearest_hit_on_line
from .exact import ExactGeodesics
from .paths import unreached
from .shortest import ShortestPaths
from .aiming import Aiming
from .straightest import Straightest
from .topology import Topology, close_pairs, lonely_edge_vertices, polygons_to_triangles, weld_vertices


def _triangle_geometry(vertices, triangles):
    """Per triangle: its edges' lengths (T, 3), edge k running from corner k to k + 1 (the
    half-edges in order); its interior angles (T, 3), by atan2 of |cross| and dot (accurate near 0
    and π; |cross| is twice the area at every corner); and the cross product of its first two
    edges (T, 3), along the normal, twice the area long. Worked coordinate by coordinate, on
    (T, 3) arrays of the corners' x, y and z (one gather each, no (T, 3, 3) temporaries)."""
    corners = (np.take(column, triangles) for column in np.ascontiguousarray(vertices.T))
    ex, ey, ez = (c[:, [1, 2, 0]] - c for c in corners)               # edge k: corner k → k + 1
    bx, by, bz = ex[:, [2, 0, 1]], ey[:, [2, 0, 1]], ez[:, [2, 0, 1]]    # the edge into corner k
    cross = np.stack([ey[:, 0] * -bz[:, 0] - ez[:, 0] * -by[:, 0],
                      ez[:, 0] * -bx[:, 0] - ex[:, 0] * -bz[:, 0],
                      ex[:, 0] * -by[:, 0] - ey[:, 0] * -bx[:, 0]], axis=1)
    twice_area = np.sqrt(cross[:, 0] * cross[:, 0] + cross[:, 1] * cross[:, 1] + cross[:, 2] * cross[:, 2])
    inner = -(ex * bx + ey * by + ez * bz)                               # out of the corner · back
    angles = np.arctan2(twice_area[:, None], inner)
    return np.sqrt(ex * ex + ey * ey + ez * ez), angles, cross


class MeshSurface(Space):
    """A triangle or polygon mesh as a metric surface.

    vertices: (V, 3). faces: a (F, k) index array or a sequence of index sequences (n-gons are
    fan-triangulated); or give `triangles` (T, 3) with `triangle_face` (T,) directly, e.g. from
    Blender's loop_triangles. Vertices at identical positions are welded, faces that collapse to a
    repeated vertex are dropped (listed in `dropped_faces`). Raises ManifoldError for indices out of
    range, non-finite positions, non-manifold edges or vertices, and inconsistent winding.

    `like`, an earlier surface of the same mesh (before a sculpt stroke, say), makes the set-up
    incremental: where the connectivity is unchanged its half-edges and path graph are reused,
    and the shortest paths it found that the moved vertices cannot reach are kept.
    """

    point_shape = (4,)
    #: None, or a function that returns True when the caller wants the geodesic queries under
    #: way to stop: they raise Interrupted at the next path (a thread handing the surface back).
    should_stop = None

    def __init__(self, vertices, faces=None, *, triangles=None, triangle_face=None, name="mesh", like=None):
        self.name = name
        vertices = as_float_array(vertices, "vertices")
        if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 3:
            raise ManifoldError(f"vertices: expected shape (V ≥ 3, 3), got {vertices.shape}")
        # squares of coordinates must not overflow (lengths, areas, angles)
        fail_where(np.abs(vertices) > LARGEST_COORDINATE, "vertices",
                   f"coordinate beyond ±{LARGEST_COORDINATE:g} (lengths would overflow)", vertices)
        if triangles is None:
            if faces is None:
                raise ManifoldError("give faces or triangles")
            triangles, triangle_face = polygons_to_triangles(faces)
        else:
            triangles = _indices(triangles, "triangles")             # our own copy, kept
            if triangles.ndim != 2 or triangles.shape[1] != 3:
                raise ManifoldError(f"triangles: expected shape (T, 3), got {triangles.shape}")
            triangle_face = (np.arange(len(triangles)) if triangle_face is None
                             else _indices(triangle_face, "triangle_face"))
            if triangle_face.shape != (len(triangles),):
                raise ManifoldError(f"triangle_face: expected one input face per triangle, shape ({len(triangles)},), "
                                    f"got {triangle_face.shape}")
        out_of_range = (triangles < 0) | (triangles >= len(vertices))
        if np.any(out_of_range):
            t = int(np.argmax(out_of_range.any(axis=1)))
            raise ManifoldError(f"faces[{int(triangle_face[t])}]: vertex index out of range 0..{len(vertices) - 1}: "
                                f"{triangles[t].tolist()}")
        try:
            self._connect(vertices, triangles, triangle_face, like)
            failure, boundary = None, np.flatnonzero(self.topology.is_boundary_vertex)
            boundary = np.flatnonzero(np.isin(self.input_vertex, boundary)) if len(boundary) else boundary
        except ManifoldError as error:              # perhaps a seam a rounding apart, pinched at its ends
            failure, boundary = error, lonely_edge_vertices(triangles)
        # boundary vertices a rounding apart (relative to the mesh's size) are one: a float32 seam
        joins = close_pairs(vertices, boundary, WELD * _extent(vertices)) if len(boundary) > 1 else np.zeros((0, 2))
        if len(joins):
            self._connect(vertices, triangles, triangle_face, like, joins)
        elif failure is not None:
            raise failure
        welded, triangles = self.vertices, self.triangles
        self.scale = float(np.linalg.norm(welded.max(axis=0) - welded.min(axis=0)))
        edge_length, self.corner_angle, cross = _triangle_geometry(welded, triangles)
        self.angle_sum = np.bincount(triangles.reshape(-1), self.corner_angle.reshape(-1),
                                     minlength=len(welded))
        self.edge_length = edge_length.reshape(-1)                 # per half-edge
        self.typical_edge = float(np.median(self.edge_length))
        self.area = 0.5 * np.sqrt(np.einsum("ij,ij->i", cross, cross))
        with np.errstate(invalid="ignore", divide="ignore"):
            normals = cross / (2.0 * self.area[:, None])
        self.normal = np.where(self.area[:, None] > tolerances.SINGULAR * self.scale ** 2, normals, 0.0)
        if self._same:
            self._carry_over(like)

    def _connect(self, vertices, triangles, triangle_face, like, joins=None):
        """Weld (equal positions, and `joins`), drop the faces that collapse, and build or (from
        `like`, same connectivity) take over the half-edge topology."""
        welded, self.input_vertex, first_input = weld_vertices(vertices, joins)
        if len(welded) < len(vertices):
            triangles = self.input_vertex[triangles]
        collapsed = ((triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2])
                     | (triangles[:, 2] == triangles[:, 0]))
        self.dropped_faces = np.unique(triangle_face[collapsed])
        if len(self.dropped_faces):
            triangles, triangle_face = triangles[~collapsed], triangle_face[~collapsed]
        if len(triangles) == 0:
            raise ManifoldError("mesh: no faces left with three distinct vertices")
        self.vertices = welded
        self.triangles = triangles
        self.triangle_face = triangle_face
        self._same = like is not None and like.connected_as(self)
        # the first input vertex of each welded one names vertices in messages
        self.topology = like.topology if self._same else Topology(triangles, len(welded), triangle_face,
                                                                  vertex_label=first_input)

    def connected_as(self, other):
        """Whether `other` has this surface's vertices (by number), triangles and faces."""
        return (len(other.vertices) == len(self.vertices) and other.triangles.shape == self.triangles.shape
                and np.array_equal(other.input_vertex, self.input_vertex)
                and np.array_equal(other.triangles, self.triangles)
                and np.array_equal(other.triangle_face, self.triangle_face))

    def _carry_over(self, earlier):
        """Take over an earlier surface's path graph and the shortest paths of each kind that the
        change of positions cannot have changed (same connectivity)."""
        if "shortest_paths" in earlier.__dict__:
            self.shortest_paths = earlier.shortest_paths.on(self)
        moved = np.flatnonzero(np.any(earlier.vertices != self.vertices, axis=1))
        region = self._moved_region(earlier, moved) if len(moved) else None
        for kind, kept in earlier._recent.items():
            if kept and region is not None:
                paths = list(kept.values())
                starts = np.array([[path.triangles[0], *path.start[0]] for path in paths])
                finishes = np.array([[path.triangles[-1], *path.end[-1]] for path in paths])
                ends = np.stack([earlier.positions(starts), earlier.positions(finishes)], axis=1)
                lengths = np.array([path.length for path in paths])
                untouched = unreached(ends, lengths, region)
                kept = {key: path for (key, path), keep in zip(kept.items(), untouched) if keep}
            self._recent[kind].update(kept)

    def _moved_region(self, earlier, moved):
        """(points, reach): every triangle with a moved vertex, before or after the move, lies
        within `reach` of one of the points."""
        flag = np.zeros(len(self.vertices), dtype=bool)
        flag[moved] = True
        touched = self.triangles[flag[self.triangles].any(axis=1)]
        edges = np.concatenate([surface.vertices[touched] for surface in (earlier, self)])
        reach = float(np.max(np.linalg.norm(edges - np.roll(edges, 1, axis=1), axis=2)))
        return np.concatenate([earlier.vertices[moved], self.vertices[moved]]), reach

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

    # -- input faces -----------------------------------------------------------------------------
    @cached_property
    def _face_triangles(self):
        """(offsets, triangles): the internal triangles of each input face, in one block per face."""
        faces = int(max(self.triangle_face.max(initial=-1), self.dropped_faces.max(initial=-1))) + 1
        order = np.argsort(self.triangle_face, kind="stable")
        offsets = np.concatenate([[0], np.cumsum(np.bincount(self.triangle_face, minlength=faces))])
        return offsets, order

    def _triangles_of_face(self, face, name):
        offsets, order = self._face_triangles
        if not 0 <= face < len(offsets) - 1:
            raise ManifoldError(f"{name}: no input face {face} (faces 0..{len(offsets) - 2})")
        found = order[offsets[face]:offsets[face + 1]]
        if not len(found):
            raise ManifoldError(f"{name}: input face {face} was dropped (its vertices collapse to fewer than three)")
        return found

    def face_points(self, faces, positions, name="face points"):
        """Surface points (k, 4) on given input faces (k,) at (or nearest to) 3D positions (k, 3):
        the map from the faces the mesh was made of to the engine's triangles, which differ where
        n-gons were split or faces dropped. A point given by weights over a face's corners is
        the position Σ w_i v_i."""
        faces = _indices(faces, f"{name} (faces)").reshape(-1)
        positions = as_float_array(positions, f"{name} (positions)").reshape(-1, 3)
        if len(positions) != len(faces):
            raise ManifoldError(f"{name}: {len(faces)} faces but {len(positions)} positions")
        out = np.empty((len(faces), 4))
        for i, (face, position) in enumerate(zip(faces.tolist(), positions)):
            triangles = self._triangles_of_face(face, f"{name}[{i}]")
            corners = self.vertices[self.triangles[triangles]]
            bary, distance = closest_on_triangles(position, corners[:, 0], corners[:, 1], corners[:, 2])
            best = int(np.argmin(distance))
            out[i] = [float(triangles[best]), *bary[best]]
        return out

    def at_face_corners(self, faces, vertices, name="face corners"):
        """Surface points (k, 4) at input vertices (k,) taken in a triangle of given input faces
        (k,) holding them: a vertex as a corner of the face it was picked on."""
        faces = _indices(faces, f"{name} (faces)").reshape(-1)
        vertices = _indices(vertices, f"{name} (vertices)").reshape(-1)
        if len(vertices) != len(faces):
            raise ManifoldError(f"{name}: {len(faces)} faces but {len(vertices)} vertices")
        fail_where((vertices < 0) | (vertices >= len(self.input_vertex)), f"{name} (vertices)",
                   f"vertex index out of range 0..{len(self.input_vertex) - 1}", vertices)
        out = np.zeros((len(faces), 4))
        for i, (face, vertex) in enumerate(zip(faces.tolist(), self.input_vertex[vertices].tolist())):
            for triangle in self._triangles_of_face(face, f"{name}[{i}]").tolist():
                row = self.triangles[triangle].tolist()
                if vertex in row:
                    out[i, 0], out[i, 1 + row.index(vertex)] = triangle, 1.0
                    break
            else:
                raise ManifoldError(f"{name}[{i}]: input face {face} has no corner at vertex {int(vertices[i])}")
        return out

    @cached_property
    def frames(self):
        """Per half-edge (3T, 3): its length, and its triangle's third corner (x, y) in its frame
        (origin at its start, x along it, the triangle at y > 0). From the 3D positions, not the
        edge lengths, so that a sliver's height keeps its digits (the law of cosines cancels
        them)."""
        corners = self.vertices[self.triangles]                             # (T, 3, 3)
        edge = np.roll(corners, -1, axis=1) - corners                        # corner k → k + 1
        third = np.roll(corners, -2, axis=1) - corners                       # corner k → k + 2
        length = np.sqrt(np.einsum("tkj,tkj->tk", edge, edge))
        inverse = 1.0 / np.maximum(length, 1e-300)
        along = np.einsum("tkj,tkj->tk", third, edge) * inverse
        across = np.linalg.norm(np.cross(edge, third), axis=2) * inverse
        return np.stack([length.ravel(), along.ravel(), across.ravel()], axis=1)

    @cached_property
    def vertex_normals(self):
        """Unit normals (V, 3) at the (welded) vertices: sums of the area-weighted face normals
        around each vertex, as Blender's smooth shading does."""
        sums = np.zeros_like(self.vertices)
        weighted = self.normal * self.area[:, None]
        for corner in range(3):
            np.add.at(sums, self.triangles[:, corner], weighted)
        length = np.linalg.norm(sums, axis=1, keepdims=True)
        return np.where(length > 0, sums / np.where(length > 0, length, 1.0), 0.0)

    def normals_at(self, points):
        """Smooth unit normals (..., 3) at surface points: the vertex normals interpolated with the
        barycentric coordinates (the face normal where they cancel)."""
        triangle, bary = self.split(points)
        mixed = np.einsum("...i,...ij->...j", bary, self.vertex_normals[self.triangles[triangle]])
        length = np.linalg.norm(mixed, axis=-1, keepdims=True)
        return np.where(length > 1e-12, mixed / np.where(length > 1e-12, length, 1.0), self.normal[triangle])

    def tangent_directions(self, x, angles):
        """Unit tangent vectors (k, 3) at surface point x (4,), at `angles` (k,) radians from its
        triangle's first edge (corner 0 → 1), counter-clockwise about the normal: a fan for exp.
        At a vertex, exp reads them by the polar map (straightest.py)."""
        x = self._points(x, "x")
        if x.shape != (4,):
            raise ManifoldError(f"tangent_directions: x is one surface point (4,), got {x.shape}")
        angles = as_float_array(angles, "angles")
        triangle = int(x[0])
        along = self.vertices[self.triangles[triangle, 1]] - self.vertices[self.triangles[triangle, 0]]
        along = along / np.linalg.norm(along)
        across = np.cross(self.normal[triangle], along)
        return np.cos(angles)[..., None] * along + np.sin(angles)[..., None] * across

    @cached_property
    def grid(self):
        return TriangleGrid(self.vertices, self.triangles)

    #: Up to this many closest-point queries on a surface without its grid are answered near the
    #: nearest vertex (about 50 ms each on 10^6 triangles) rather than by building the grid
    #: (over a second there): rebinding a curve's few control points after a sculpt stroke.
    FEW_QUERIES = 16

    def closest_points(self, positions, name="positions"):
        """The closest surface points (k, 4) to 3D positions (k, 3) or one (3,), and their
        distances (k,)."""
        positions = as_float_array(positions, name)
        if positions.ndim not in (1, 2) or positions.shape[-1] != 3:
            raise ManifoldError(f"{name}: expected positions of shape (k, 3) or (3,), got {positions.shape}")
        positions = positions.reshape(-1, 3)
        if "grid" in self.__dict__ or len(positions) > self.FEW_QUERIES:
            found = [self.grid.closest(p) for p in positions]
        else:
            longest = float(self.edge_length.max())
            found = [closest_near_vertices(p, self.vertices, self.triangles, self.topology.vertex_used, longest)
                     for p in positions]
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

    def _points(self, points, name):
        """Surface points (..., 4) validated as `check` does (a ManifoldError naming `name`, the
        first bad index and the broken condition), returned as given where they are on the
        surface (their bits are the keys of remembered paths) and projected where a coordinate
        lies a rounding below 0."""
        array = as_float_array(points, name)
        check_trailing_shape(array, self.point_shape, name, self.name)
        for condition, residual in self.conditions(array):
            fail_where(residual > tolerances.MEMBERSHIP, name,
                       f"must satisfy {condition} (tolerance {tolerances.MEMBERSHIP:g})", residual)
        if np.any(array[..., 1:] < 0):
            array = self.project(array)
        return array

    #: A tangent vector longer than this many times the mesh's size is refused by exp: its walk
    #: would cross the mesh that many times (an error of units, as a rule).
    LONGEST_WALK = 100.0

    def _vectors(self, vectors, name):
        """Tangent vectors (..., 3), finite and no longer than LONGEST_WALK times the mesh's size."""
        array = as_float_array(vectors, name)
        check_trailing_shape(array, (3,), name, "a tangent vector of a mesh surface")
        length = np.linalg.norm(array, axis=-1)
        fail_where(length > self.LONGEST_WALK * self.scale, name,
                   f"longer than {self.LONGEST_WALK:g} times the mesh's size ({self.scale:.6g})", length)
        return array

    def same_component(self, points, name="control points"):
        """Raise unless all surface points lie on one connected component."""
        labels = self.component[self.split(points)[0]].reshape(-1)
        fail_where(labels != labels[0], name,
                   "lies on a different connected component of the mesh than the first control point "
                   "(no geodesic joins them)")

    # -- geodesics -----------------------------------------------------------------------------
    @cached_property
    def shortest_paths(self):
        return ShortestPaths(self)

    @cached_property
    def exact_geodesics(self):
        return ExactGeodesics(self)

    @cached_property
    def straightest(self):
        return Straightest(self)

    @cached_property
    def aiming(self):
        return Aiming(self, self.straightest)

    def _pairs(self, function, x, y, out_shape):
        """Apply `function(x_i, y_i)` over the broadcast batch of x (..., 4) and y (..., ·)."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        batch = np.broadcast_shapes(x.shape[:-1], y.shape[:-1])
        xs = np.broadcast_to(x, batch + x.shape[-1:]).reshape(-1, x.shape[-1])
        ys = np.broadcast_to(y, batch + y.shape[-1:]).reshape(-1, y.shape[-1])
        out = np.array([self._checkpoint() or function(a, b) for a, b in zip(xs, ys)])
        return out.reshape(batch + out_shape)

    def _checkpoint(self):
        if self.should_stop is not None and self.should_stop():
            raise Interrupted(f"{self.name}: geodesic queries stopped on request")

    def path(self, x, y, guide=None, exact=True):
        """The shortest geodesic (a GeodesicPath) between surface points x and y (4,), exact; or,
        with `exact` off, a locally shortest one, which `guide`, a stretch of a nearby path
        (GeodesicPath.stretch), warm-starts."""
        x, y = self._points(x, "x"), self._points(y, "y")
        if x.shape != (4,) or y.shape != (4,):
            raise ManifoldError(f"path: x and y are one surface point each (4,), got {x.shape} and {y.shape}")
        self.same_component(np.stack([x, y]), "geodesic end points")
        return self.shortest_paths.path(x, y, guide, exact)

    def dist(self, x, y):
        x, y = self._points(x, "x"), self._points(y, "y")
        batch = np.broadcast_shapes(x.shape[:-1], y.shape[:-1])
        xs, ys = (np.broadcast_to(a, batch + (4,)).reshape(-1, 4) for a in (x, y))
        return np.array([path.length for path in self._exact_paths(xs, ys)]).reshape(batch)

    def log(self, x, y):
        """The initial tangent of the shortest path from x to y, scaled by its length, as a 3D
        vector in the plane of x's triangle (a vertex's cone by the polar map)."""
        x, y = self._points(x, "x"), self._points(y, "y")
        batch = np.broadcast_shapes(x.shape[:-1], y.shape[:-1])
        xs, ys = (np.broadcast_to(a, batch + (4,)).reshape(-1, 4) for a in (x, y))
        out = np.array([self._into_frame(a, int(path.triangles[0]), path.first_direction) * path.length
                        for a, path in zip(xs, self._exact_paths(xs, ys))]).reshape(-1, 3)
        return out.reshape(batch + (3,))

    def _exact_paths(self, xs, ys):
        """The exact shortest paths of pairs (n, 4), those remembered taken as they are and the
        rest found in one exact search (`ShortestPaths.exact_paths`)."""
        recent = self._recent[True]
        keys = [(a.tobytes(), b.tobytes()) for a, b in zip(xs, ys)]
        found, todo = {}, {}
        for i, key in enumerate(keys):
            if key in recent:
                found[key] = recent[key]
            elif key not in todo:
                todo[key] = i
        if todo:
            rows = np.array(list(todo.values()))
            for pair in rows.tolist():
                self.same_component(np.stack([xs[pair], ys[pair]]), "geodesic end points")
            for key, path in zip(todo, self.shortest_paths.exact_paths(xs[rows], ys[rows])):
                found[key] = _keep(recent, key, path, self.RECENT_PATHS)
        return [found[key] for key in keys]

    def _into_frame(self, point, triangle, direction):
        """A unit direction at `point`, given in the plane of a triangle touching it, in the
        convention of tangent vectors at `point` (its own triangle's plane)."""
        own = int(point[0])
        if triangle == own:
            return direction
        walker = self.straightest
        corner = walker._corner_of(point)
        if corner is not None:
            vertex = int(self.triangles[own, corner % 3])
            k = int(np.flatnonzero(self.triangles[triangle] == vertex)[0])
            return walker.from_fan(point, 3 * triangle + k, direction)
        for k in range(3):                 # the edge of `triangle` shared with `own`
            twin = int(self.topology.twin[3 * triangle + k])
            if twin >= 0 and twin // 3 == own:
                return walker.hinge(3 * triangle + k, direction)
        raise ManifoldError(f"triangle {triangle} does not touch the surface point in triangle {own}")

    def exp(self, x, v):
        """The end of the straightest geodesic from x along v (stops at the boundary)."""
        return self._pairs(lambda a, b: self.straightest.trace(a, b).point, self._points(x, "x"),
                           self._vectors(v, "v"), (4,))

    def straightest_path(self, x, v):
        """The straightest geodesic from surface point x (4,) along v (3,) for |v| (exp's walk,
        Fig. 4) as a polyline of surface points (k + 1, 4): x, where it enters each triangle it
        crosses, and its end (at the boundary, if it gets there first)."""
        x, v = self._points(x, "x"), self._vectors(v, "v")
        if x.shape != (4,) or v.shape != (3,):
            raise ManifoldError(f"straightest_path: x is one surface point (4,) and v one vector (3,), got "
                                f"{x.shape} and {v.shape}")
        return self.straightest.polyline(x, self.straightest.trace(x, v))

    def geodesic_segment(self, x, y, t):
        """Φ_t(x, y): the point at arc-length fraction t of the exact shortest geodesic (Fig. 5),
        and beyond its ends for t outside [0, 1] (`_beyond`). Every pair of the batch not
        remembered and not on a path found before is found in one exact search
        (`_exact_paths`)."""
        return self._segment(x, y, t, exact=True)

    def locally_shortest_segment(self, x, y, t):
        """Φ_t(x, y) along a locally shortest geodesic: the exact one's route where the two agree,
        found without the certificate (fast, for heavy sculpts and live updates). The batch is
        walked along its leading axes with the last one held: the de Casteljau engine puts the
        parameters there, so each path warm-starts from the previous parameter's path of the same
        pair (see `_guide`). Those paths are first shot all at once (`_shot_paths`); only the ones
        not found straight that way are warm-started."""
        return self._segment(x, y, t, exact=False)

    def _segment(self, x, y, t, exact):
        """Φ_t for either kind of shortest geodesic. A pair that lies on a path found before takes
        that path's part between them (a part of a shortest path, or of a locally shortest one,
        is one of the same kind)."""
        x, y, t = self._points(x, "x"), self._points(y, "y"), as_float_array(t, "t")
        batch = np.broadcast_shapes(x.shape[:-1], y.shape[:-1], t.shape)
        columns = batch[-1] if batch else 1
        xs, ys = (np.broadcast_to(a, batch + (4,)).reshape(-1, columns, 4) for a in (x, y))
        ts = np.broadcast_to(t, batch).reshape(-1, columns)
        recent, taken = self._recent[exact], self._taken[exact]
        found = {}
        for row in range(xs.shape[0]):
            for column in range(columns):
                a, b = xs[row, column], ys[row, column]
                key = (a.tobytes(), b.tobytes())
                if key not in found:
                    path = recent.get(key) or self._part_between(a, b, exact)
                    if path is not None:
                        found[key] = path
        if exact:
            missing = [(row, column) for row in range(xs.shape[0]) for column in range(columns)
                       if (xs[row, column].tobytes(), ys[row, column].tobytes()) not in found]
            if missing:
                self._checkpoint()
                where = tuple(np.array(missing).T)
                for key, path in zip(((a.tobytes(), b.tobytes()) for a, b in zip(xs[where], ys[where])),
                                     self._exact_paths(xs[where], ys[where])):
                    found[key] = path
        else:
            shot = self._shot_paths(xs, ys)
        previous = [None] * columns
        out = np.empty(xs.shape)
        for row in range(xs.shape[0]):
            for column in range(columns):
                a, b = xs[row, column], ys[row, column]
                key = (a.tobytes(), b.tobytes())
                path = found.get(key)
                if path is None:
                    path = shot.get((row, column))
                    if path is None:
                        self._checkpoint()
                        path = self.path(a, b, self._guide(a, b, previous[column]), exact=False)
                    found[key] = path
                _keep(recent, key, path, self.RECENT_PATHS)
                previous[column] = path
                # Φ_0(x, y) = x and Φ_1(x, y) = y as given, not re-expressed in the path's end
                # triangles: the next level's paths at t = 0 and 1 are then the remembered ones
                fraction = float(ts[row, column])
                if fraction in (0.0, 1.0):
                    out[row, column] = a if fraction == 0.0 else b
                elif not 0.0 < fraction < 1.0:
                    out[row, column] = self._beyond(path, a, b, fraction)
                else:
                    out[row, column] = path.point_at(fraction)
                    _keep(taken, out[row, column].tobytes(), (path, fraction, key), self.RECENT_POINTS)
        return out.reshape(batch + (4,))

    def _beyond(self, path, a, b, fraction):
        """The point at arc-length fraction t < 0 or t > 1 of the geodesic from a to b: the path
        goes on straightest past its end (or back past its start) for (t − 1) or −t times its
        length, as Aitken's algorithm asks of Φ."""
        if fraction > 1.0:
            start, triangle, direction = b, int(path.triangles[-1]), self.shortest_paths.reversed(path).first_direction
            direction, extra = -direction, fraction - 1.0
        else:
            start, triangle, direction, extra = a, int(path.triangles[0]), -path.first_direction, -fraction
        if path.length == 0.0:
            return start
        vector = self._into_frame(start, triangle, direction) * (extra * path.length)
        return self.straightest.trace(start, vector).point

    #: How many recent shortest paths a mesh keeps of each kind, by their exact end points (at
    #: t = 0 every level of the de Casteljau triangle asks again for the paths between the control
    #: points), and for how many recent points Φ_t gave it keeps the path they lie on.
    RECENT_PATHS = 4096
    RECENT_POINTS = 16384

    @cached_property
    def _recent(self):
        """Remembered paths by their end points, for exact (True) and locally shortest paths."""
        return {True: OrderedDict(), False: OrderedDict()}

    @cached_property
    def _taken(self):
        """For recent points Φ_t gave, the path they lie on, by kind as `_recent`."""
        return {True: OrderedDict(), False: OrderedDict()}

    def forget_paths(self):
        """Drop the remembered paths (each query then starts afresh, as in a benchmark)."""
        for memory in (*self._recent.values(), *self._taken.values()):
            memory.clear()

    def _guide(self, a, b, near):
        """A stretch of a path already found that the path from a to b runs close to: `near`,
        the previous parameter's path of the same pair, unless its ends moved more than half
        its length; else None (a global search)."""
        if near is not None:
            guide = near.stretch(0.0, 1.0)
            if self._close_enough(self._gap(np.stack([a, b]), np.stack([guide[0], guide[2]])).max(), near.length):
                return guide
        return None

    def _close_enough(self, moved, length):
        """Whether a path may warm-start from one of `length` whose ends lie `moved` from its
        own (or more, arrays): no more than half that length, or four typical edges."""
        return moved <= np.maximum(0.5 * length, 4.0 * self.typical_edge)

    def _shared_path(self, a, b, exact):
        """When b is the end of the path that a was taken from (by Φ_t of the level below, or of
        the polygon before a subdivision), or a the start of b's: that path and the arc-length
        fractions of a and b on it (a part of a shortest path is the shortest path between its
        points, see ShortestPaths.part). Else None."""
        taken = self._taken[exact]
        first, second = taken.get(a.tobytes()), taken.get(b.tobytes())
        if first is not None and first[2][1] == b.tobytes():
            return first[0], first[1], 1.0
        if second is not None and second[2][0] == a.tobytes():
            return second[0], 0.0, second[1]
        return None

    def _part_between(self, a, b, exact):
        """The part between a and b of the path found before that they both lie on, or None."""
        shared = self._shared_path(a, b, exact)
        return None if shared is None else self.shortest_paths.part(*shared)

    def _on_two_legs(self, a, b):
        """Whether a was taken from a locally shortest path that ends where b's path starts: Φ_t
        of two legs of the level below, which meet at a point of its polygon (the pairs of a
        subdivision)."""
        taken = self._taken[False]
        first, second = taken.get(a.tobytes()), taken.get(b.tobytes())
        return first is not None and second is not None and first[2][1] == second[2][0]

    def _shot_paths(self, xs, ys):
        """Straight locally shortest paths for pairs (rows × columns of surface points) found all
        at once (`ShortestPaths.shoot`): {(row, column): path}. A pair is shot when its path is
        not remembered, is not part of a path found before, both its ends lie inside triangles of
        one component, and it is local: it would warm-start from the previous row's path (its
        ends as close to that row's as `_close_enough` asks, with that row's chord for the
        length), or it lies on two legs that meet (`_on_two_legs`). Pairs not found straight are
        left to the warm start, or the search."""
        here, there = self.positions(xs), self.positions(ys)
        triangle, target = xs[..., 0].astype(np.int64), ys[..., 0].astype(np.int64)
        chord = np.linalg.norm(there - here, axis=-1)
        moved = np.maximum(np.linalg.norm(here[1:] - here[:-1], axis=-1), np.linalg.norm(there[1:] - there[:-1], axis=-1))
        near = np.zeros(xs.shape[:2], dtype=bool)
        near[1:] = self._close_enough(moved, chord[:-1])
        inside = (np.count_nonzero(xs[..., 1:] > 0, axis=-1) == 3) & (np.count_nonzero(ys[..., 1:] > 0, axis=-1) == 3)
        candidates = inside & (self.component[triangle] == self.component[target]) & np.any(self.normal[triangle] != 0, axis=-1)
        seen, lanes = set(), []
        recent = self._recent[False]
        for row, column in zip(*(index.tolist() for index in np.nonzero(candidates))):
            a, b = xs[row, column], ys[row, column]
            key = (a.tobytes(), b.tobytes())
            if key not in seen and key not in recent and self._shared_path(a, b, False) is None and \
                    (near[row, column] or self._on_two_legs(a, b)):
                lanes.append((row, column))
            seen.add(key)
        if not lanes:
            return {}
        self._checkpoint()
        where = tuple(np.array(lanes).T)
        found = self.shortest_paths.shoot(xs[where], ys[where])
        return {lane: path for lane, path in zip(lanes, found) if path is not None}

    def _gap(self, p, q):
        """The 3D distance between surface points p and q (each (..., 4))."""
        return np.linalg.norm(self.positions(p) - self.positions(q), axis=-1)

    @cached_property
    def locally_shortest_geodesic(self):
        """Locally shortest geodesics: the shortest path's route without its certificate."""
        return BasicFunction(self.locally_shortest_segment, self, "locally shortest", symmetric=True)

    def straightest_log(self, x, y):
        """The inverse of the straightest exp: the tangent vector at x (in the convention of
        `log`) whose straightest walk ends at y, found by shooting from the shortest path's
        (`Straightest.aim`). Raises ManifoldError where y lies in the shadow of a vertex that
        every straightest geodesic from x passes on one side or the other."""
        x, y = self._points(x, "x"), self._points(y, "y")
        batch = np.broadcast_shapes(x.shape[:-1], y.shape[:-1])
        xs, ys = (np.broadcast_to(a, batch + (4,)).reshape(-1, 4) for a in (x, y))
        guesses = self.log(xs, ys)
        out = np.array([self.aiming.aim(a, b, guess) for a, b, guess in zip(xs, ys, guesses)]).reshape(-1, 3)
        return out.reshape(batch + (3,))

    def straightest_segment(self, x, y, t):
        """Φ_t(x, y) = exp(x, t · log(x, y)) with the straightest exp and its inverse (Section 3):
        Φ_0 = x and Φ_1 = y as given (Definition 1), the walk between."""
        x, y, t = self._points(x, "x"), self._points(y, "y"), as_float_array(t, "t")
        batch = np.broadcast_shapes(x.shape[:-1], y.shape[:-1], t.shape)
        xs, ys = (np.broadcast_to(a, batch + (4,)).reshape(-1, 4) for a in (x, y))
        ts = np.broadcast_to(t, batch).reshape(-1)
        aims = {}
        out = np.empty(xs.shape)
        for i, (a, b, fraction) in enumerate(zip(xs, ys, ts.tolist())):
            if fraction == 0.0 or fraction == 1.0:
                out[i] = a if fraction == 0.0 else b
                continue
            key = (a.tobytes(), b.tobytes())
            if key not in aims:
                self._checkpoint()
                aims[key] = self.straightest_log(a, b)
            out[i] = self.straightest.trace(a, fraction * aims[key]).point
        return out.reshape(batch + (4,))

    @cached_property
    def straightest_geodesic(self):
        """Straightest geodesics through the pair's end points (Fig. 4; Section 3)."""
        return BasicFunction(self.straightest_segment, self, "straightest", symmetric=False, f=self.exp,
                             g=self.straightest_log)

    def tangent_projection_log(self, x, y):
        """g(x, y) = y − x − ⟨y − x, n⟩ n with n the normal of x's triangle (Example 15)."""
        x, y = self._points(x, "x"), self._points(y, "y")
        d = self.positions(y) - self.positions(x)
        n = self.normal[self.split(x)[0]]
        return d - np.sum(d * n, axis=-1, keepdims=True) * n

    def tangent_projection_exp(self, x, v):
        """f(x, v): the surface point on the normal line through x + v nearest to x + v — the
        local inverse of g, where the surface is a graph over x's tangent plane."""
        x, v = self._points(x, "x"), self._vectors(v, "v")
        batch = np.broadcast_shapes(x.shape[:-1], v.shape[:-1])
        xs = np.broadcast_to(x, batch + (4,)).reshape(-1, 4)
        vs = np.broadcast_to(v, batch + (3,)).reshape(-1, 3)
        out = np.empty((len(xs), 4))
        for i, (a, w) in enumerate(zip(xs, vs)):
            normal = self.normal[int(a[0])]
            foot = self.positions(a) + w
            reach = float(np.linalg.norm(w)) + 1e-9 * self.scale
            hit = nearest_hit_on_line(self.grid, foot, normal, reach)
            if hit is None:
                raise ManifoldError("tangent projection: the normal line through x + v meets the "
                                    "surface nowhere near; the points are too far apart for this segment")
            out[i] = np.concatenate([[hit[0]], hit[1]])
        return out.reshape(batch + (4,))

    @cached_property
    def tangent_projection(self):
        """The tangent-plane pair of Example 15 on the mesh: fast and approximate."""
        return dynamical(self.tangent_projection_exp, self.tangent_projection_log, self, "tangent projection")

    def random(self, rng, size=()):
        size = (int(size),) if np.isscalar(size) else tuple(size)
        count = int(np.prod(size, dtype=int))
        weights = self.area / self.area.sum()
        triangles = rng.choice(len(self.triangles), size=count, p=weights)
        return self.surface_points(triangles, rng.dirichlet([1, 1, 1], size=count)).reshape(size + (4,))


#: Coordinates beyond this are refused: their squares would overflow.
LARGEST_COORDINATE = 1e150
#: Boundary vertices closer than this, relative to the mesh's size, are welded: the seam of a
#: mirrored half whose float32 positions differ by a rounding.
WELD = 1e-6


def _extent(vertices):
    return float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0)))


def _indices(values, name):
    """An integer index array (a copy) of `values`; ManifoldError for anything else (strings,
    fractions, NaN)."""
    try:
        array = np.array(values)
    except (TypeError, ValueError) as exc:
        raise ManifoldError(f"{name}: not an array of vertex indices ({exc})") from None
    if array.dtype.kind in "iu":
        return array.astype(np.int64)
    if array.dtype.kind == "f" and array.size and np.all(np.isfinite(array)) and np.all(array == np.round(array)):
        return array.astype(np.int64)
    if array.dtype.kind == "f" and array.size == 0:
        return array.astype(np.int64)
    raise ManifoldError(f"{name}: expected integer vertex indices, got {array.dtype} values"
                        + ("" if array.dtype.kind not in "fc" else " that are not all whole numbers"))


def _keep(recent, key, value, limit):
    """Remember `value` under `key` in the ordered dict `recent`, forgetting the oldest beyond `limit`."""
    recent[key] = value
    if len(recent) > limit:
        recent.popitem(last=False)
    return value
