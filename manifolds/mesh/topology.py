"""Mesh connectivity built once with numpy: triangulation, welding, half-edges, validation.

Half-edge h = 3 t + k runs from corner k of triangle t to corner k + 1, so a half-edge and the
corner it leaves from share an index. twin[h] is the opposite half-edge, or −1 on the boundary.
"""

import numpy as np

from ..errors import ManifoldError


def connected_labels(count, a, b):
    """Connected components of the graph on `count` nodes with edges (a[i], b[i]): each node's
    label is the smallest node of its component. Vectorised hooking and pointer jumping: every
    edge between two trees hooks the larger root under the smaller (which of several smaller
    roots does not matter), then every node jumps to its root; edges inside one tree drop out."""
    parent = np.arange(count)
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    while True:
        pa, pb = parent[a], parent[b]
        differ = pa != pb
        if not np.any(differ):
            return parent
        a, b, pa, pb = a[differ], b[differ], pa[differ], pb[differ]
        parent[np.maximum(pa, pb)] = np.minimum(pa, pb)
        while True:
            jumped = parent[parent]
            if np.array_equal(jumped, parent):
                break
            parent = jumped


def polygons_to_triangles(faces):
    """Fan-triangulate faces given as a (F, k) array or a sequence of index sequences.

    Returns (triangles (T, 3), triangle_face (T,)). Fans suit the convex faces of modelling
    meshes; for other n-gons pass a triangulation (Blender's loop_triangles) and its face map.
    """
    if isinstance(faces, np.ndarray) and faces.ndim != 2 and faces.dtype != object:
        raise ManifoldError(f"faces: expected a (F, k) index array or a sequence of index sequences, got shape "
                            f"{faces.shape}")
    if isinstance(faces, np.ndarray) and faces.ndim == 2:
        faces = _face_indices(faces, "faces")
        k = faces.shape[1]
        if k < 3:
            raise ManifoldError(f"faces: need at least 3 vertices per face, got shape {faces.shape}")
        fan = np.arange(1, k - 1)
        triangles = np.stack([np.repeat(faces[:, :1], k - 2, axis=1), faces[:, fan], faces[:, fan + 1]], axis=-1)
        return triangles.reshape(-1, 3), np.repeat(np.arange(len(faces)), k - 2)
    try:
        sizes = np.array([len(face) for face in faces], dtype=np.int64)
    except TypeError:
        raise ManifoldError("faces: expected a (F, k) index array or a sequence of index sequences") from None
    if len(sizes) == 0:
        raise ManifoldError("faces: the mesh has no faces")
    if np.any(sizes < 3):
        i = int(np.argmax(sizes < 3))
        raise ManifoldError(f"faces[{i}]: a face needs at least 3 vertices, got {int(sizes[i])}")
    flat = np.concatenate([_face_indices(face, f"faces[{i}]") for i, face in enumerate(faces)])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    face_of = np.repeat(np.arange(len(sizes)), sizes - 2)
    offset = np.arange(len(face_of)) - np.repeat(np.cumsum(sizes - 2) - (sizes - 2), sizes - 2)
    first = flat[starts[face_of]]
    second = flat[starts[face_of] + offset + 1]
    third = flat[starts[face_of] + offset + 2]
    return np.stack([first, second, third], axis=1), face_of


def _face_indices(face, name):
    """A face's vertex indices as int64; ManifoldError for strings, fractions or NaN."""
    array = np.asarray(face)
    if array.dtype.kind in "iu":
        return array.astype(np.int64, copy=False)
    if array.dtype.kind == "f" and np.all(np.isfinite(array)) and np.all(array == np.round(array)):
        return array.astype(np.int64)
    raise ManifoldError(f"{name}: expected integer vertex indices, got {array.dtype} values")


#: Odd 64-bit multipliers that mix a position's three coordinates into one sort key.
_MIX = np.array([0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9], dtype=np.uint64)


def weld_vertices(vertices, joins=None):
    """Merge vertices at identical positions (split UV seams, duplicated vertices), and the
    pairs of input vertices `joins` (k, 2) (see `close_pairs`).

    Returns (positions of the welded vertices (the first input vertex's), map from input vertex
    to welded vertex, the first input vertex of each welded one). Welded vertices keep the order
    of their first input vertex, so a mesh whose vertices move but stay apart (a sculpt stroke)
    keeps its numbering."""
    exact = np.ascontiguousarray(vertices, dtype=np.float64) + 0.0      # −0.0 becomes 0.0
    group = _same_positions(exact)
    if joins is not None and len(joins):
        label = np.arange(len(exact)) if group is None else group
        group = connected_labels(int(label.max()) + 1, label[joins[:, 0]], label[joins[:, 1]])[label]
    if group is None:
        identity = np.arange(len(vertices))
        return exact, identity, identity
    # each group by its smallest input vertex, in their order
    first = np.full(int(group.max()) + 1, len(vertices), dtype=np.int64)
    np.minimum.at(first, group, np.arange(len(vertices)))
    present = first < len(vertices)
    rank = np.full(len(first), -1, dtype=np.int64)
    rank[np.flatnonzero(present)[np.argsort(first[present])]] = np.arange(int(present.sum()))
    welded_of = rank[group]
    first = np.sort(first[present])
    return exact[first], welded_of, first


def _same_positions(exact):
    """A group label per vertex, equal for equal positions (None when all differ)."""
    bits = exact.view(np.uint64)
    key = (bits[:, 0] * _MIX[0]) ^ (bits[:, 1] * _MIX[1]) ^ (bits[:, 2] * _MIX[2])
    sorted_key = np.sort(key)
    if not np.any(sorted_key[1:] == sorted_key[:-1]):
        return None                 # distinct keys, distinct positions (equal positions give equal keys)
    order = np.lexsort(exact.T[::-1])
    ordered = exact[order]
    new_group = np.ones(len(exact), dtype=bool)
    new_group[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    group = np.empty(len(exact), dtype=np.int64)
    group[order] = np.cumsum(new_group) - 1
    return group


def close_pairs(positions, candidates, tolerance):
    """Pairs (k, 2) of the vertices `candidates` (indices into `positions`) at distinct positions
    that share a cell of a grid of `tolerance` in any of the grid's eight shifts by half a cell:
    every pair closer than half a cell in each coordinate is among them, none farther than √3
    cells."""
    candidates = np.unique(np.asarray(candidates, dtype=np.int64))
    points = np.asarray(positions, dtype=np.float64)[candidates]
    pairs = []
    for shift in range(8):
        offset = np.array([(shift >> axis) & 1 for axis in range(3)]) * 0.5
        cell = np.floor(points / tolerance + offset).astype(np.int64)
        order = np.lexsort(cell.T[::-1])
        same = np.all(cell[order][1:] == cell[order][:-1], axis=1)
        same &= np.any(points[order][1:] != points[order][:-1], axis=1)
        pairs.append(np.stack([candidates[order][:-1][same], candidates[order][1:][same]], axis=1))
    return np.concatenate(pairs)


def lonely_edge_vertices(triangles):
    """The vertices of edges that only one triangle has (the boundary of a surface that may not
    be manifold)."""
    edges = np.sort(np.stack([triangles, np.roll(triangles, -1, axis=1)], axis=2).reshape(-1, 2), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    return np.unique(unique[counts == 1])


def stable_sort(keys, bound):
    """(order, keys[order]) for non-negative integer keys below `bound`, ties in index order:
    where key and index fit one int64 together, a sort of the packed values (faster than
    argsort)."""
    count = len(keys)
    if bound <= (2 ** 63 - 1) // max(count, 1):
        packed = np.sort(keys * np.int64(count) + np.arange(count))
        return packed % count, packed // count
    order = np.argsort(keys, kind="stable")
    return order, keys[order]


class Topology:
    """Half-edge connectivity of a triangle mesh, validated.

    Raises ManifoldError for non-manifold edges (more than two faces), inconsistent winding, and
    non-manifold vertices (faces that meet only at a vertex), naming the elements.
    """

    def __init__(self, triangles, vertex_count, triangle_face, vertex_label=None):
        self.triangles = triangles
        self.vertex_label = np.arange(vertex_count) if vertex_label is None else vertex_label
        self.vertex_count = vertex_count
        self.triangle_face = triangle_face
        count = 3 * len(triangles)
        self.origin = triangles.reshape(-1)                         # half-edge start vertex
        self.target = triangles[:, [1, 2, 0]].reshape(-1)           # half-edge end vertex
        self.twin = self._pair_half_edges()
        self.triangle_of = np.arange(count) // 3
        self._check_vertices()
        # triangles meet only across edges once every vertex has one fan, so components of the
        # vertex graph (each edge once) are the triangles' components, at half the cost
        edges = np.flatnonzero((self.twin < 0) | (np.arange(count) < self.twin))
        self.component = connected_labels(vertex_count, self.origin[edges], self.target[edges])[triangles[:, 0]]

    def _face(self, half_edge):
        return int(self.triangle_face[half_edge // 3])

    def _pair_half_edges(self):
        low = np.minimum(self.origin, self.target)
        high = np.maximum(self.origin, self.target)
        key = low * np.int64(self.vertex_count) + high
        order, sorted_key = stable_sort(key, self.vertex_count ** 2)
        same = sorted_key[1:] == sorted_key[:-1]
        crowded = same[1:] & same[:-1]
        if np.any(crowded):
            halves = order[sorted_key == sorted_key[int(np.argmax(crowded))]]
            a, b = sorted((int(self.vertex_label[low[halves[0]]]), int(self.vertex_label[high[halves[0]]])))
            faces = sorted({self._face(h) for h in halves})
            raise ManifoldError(f"mesh: non-manifold edge between vertices {a} and {b}, shared by "
                                f"{len(faces)} faces {faces}; each edge may border at most two faces")
        twin = np.full(len(key), -1, dtype=np.int64)
        pairs = np.flatnonzero(same)
        first, second = order[pairs], order[pairs + 1]
        same_direction = self.origin[first] == self.origin[second]
        if np.any(same_direction):
            i = int(np.argmax(same_direction))
            raise ManifoldError(
                f"mesh: faces {self._face(first[i])} and {self._face(second[i])} are wound in opposite "
                f"directions along the edge between vertices {int(self.vertex_label[self.origin[first[i]]])} and "
                f"{int(self.vertex_label[self.target[first[i]]])} (in Blender: Mesh > Normals > Recalculate Outside)")
        twin[first], twin[second] = second, first
        return twin

    def rotate(self, corner):
        """The corner at the same vertex in the next triangle counter-clockwise, or −1 at the
        boundary (corners and outgoing half-edges share indices)."""
        corner = np.asarray(corner)
        incoming = 3 * (corner // 3) + (corner + 2) % 3
        return self.twin[incoming]

    def rotate_back(self, corner):
        """The corner at the same vertex in the next triangle clockwise, or −1 at the boundary."""
        corner = np.asarray(corner)
        opposite = self.twin[corner]
        return np.where(opposite >= 0, 3 * (opposite // 3) + (opposite + 1) % 3, -1)

    def _check_vertices(self):
        corners = np.arange(len(self.origin))
        degree = np.bincount(self.origin, minlength=self.vertex_count)
        used = degree > 0
        self.vertex_used = used
        boundary = np.zeros(self.vertex_count, dtype=bool)
        boundary[self.origin[self.twin < 0]] = True
        self.is_boundary_vertex = boundary
        # A corner per vertex from which a counter-clockwise walk covers the whole fan: on the
        # boundary, the corner whose clockwise neighbour is missing.
        start = np.full(self.vertex_count, -1, dtype=np.int64)
        start[self.origin[::-1]] = corners[::-1]
        boundary_start = corners[self.twin < 0]          # no triangle clockwise of these
        start[self.origin[boundary_start]] = boundary_start
        self.vertex_corner = start
        # one fan per vertex: that walk, made for all vertices at once, meets every corner
        short = np.flatnonzero(self._walk_lengths(start[used]) < degree[used])
        if len(short):
            v = int(np.flatnonzero(used)[short[0]])
            faces = sorted({self._face(c) for c in corners[self.origin == v]})
            raise ManifoldError(f"mesh: non-manifold vertex {int(self.vertex_label[v])}: its faces {faces} form "
                                f"{self._fan_count(v)} separate fans that meet only at the vertex")

    def _walk_lengths(self, first):
        """How many corners a counter-clockwise walk from each corner in `first` visits before
        the boundary stops it or it comes back round."""
        length = np.ones(len(first), dtype=np.int64)
        active = np.arange(len(first))
        current = first.copy()
        while len(active):
            current = self.rotate(current)
            going = (current >= 0) & (current != first[active])
            active, current = active[going], current[going]
            length[active] += 1
        return length

    def _fan_count(self, vertex):
        """The number of separate fans of corners around a vertex (for the error message)."""
        left = set(np.flatnonzero(self.origin == vertex).tolist())
        fans = 0
        while left:
            fans += 1
            seed = left.pop()
            for step in (self.rotate, self.rotate_back):
                corner = int(step(seed))
                while corner >= 0 and corner in left:
                    left.discard(corner)
                    corner = int(step(corner))
        return fans

    def fan(self, vertex):
        """The corners around `vertex`, counter-clockwise, starting at the boundary if any."""
        first = int(self.vertex_corner[vertex])
        corners = [first]
        while True:
            nxt = int(self.rotate(corners[-1]))
            if nxt < 0 or nxt == first:
                return corners
            corners.append(nxt)
