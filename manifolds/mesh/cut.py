"""A curve cut into a polygon mesh: new vertices where the curve crosses edges and where its
points lie inside faces, the faces it crosses split so that a chain of new edges runs along it,
and for every new vertex and corner the old ones it interpolates.

The curve comes as a Track (tracks.py): straight pieces inside single triangles of the mesh's
MeshSurface. Each triangle a piece crosses, or whose edge holds a point of the cut, is
triangulated with the cut's points as vertices and its pieces as edges (constrained.py); the
triangles of each old face are then merged back into as few simple polygons as the cut allows
(merging.py), so a quad cut from edge to edge becomes two quads or a triangle and a pentagon, and
a face the cut only touches gains one corner. Faces the cut does not reach keep their loops.

Points are identified by what holds them, so none is made twice: an old vertex by its index, a
point on an edge by the edge's two vertices and its place along it, a point inside by its
triangle and barycentrics. A new vertex on an edge interpolates the edge's two ends, one inside a
triangle its three corners; a new corner interpolates the corners of its own old face at those
vertices, so a UV map that was continuous stays so, and a seam stays a seam (polygons.py).
"""

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ManifoldError
from .constrained import COINCIDENT, arrange, triangulate
from .merging import merge
from .polygons import Interpolation, Polygons, _ranges
from .surface import MeshSurface
from .tracks import Track, trace

#: A barycentric coordinate this small is 0: the point lies on the edge (or at the vertex).
SNAP = 1e-12
#: A curve point this close to an edge or vertex of its triangle (relative to the mesh's size) is
#: on it. Float32 input (Blender's) passes more: a curve evaluated again on a mesh it was cut into
#: runs along its new edges only up to their rounding.
SNAP_DISTANCE = 1e-12
#: A corner whose two edges turn by less than this (the sine of the angle) is as good as straight:
#: a merged polygon has none (Blender's tessellation, in float32, would clip it as a sliver of no
#: area from both sides), but at a cut point on a diagonal inside its old face that is dropped.
NEARLY_STRAIGHT = 1e-5
#: A cut point on a diagonal inside an old face this close (relative to the mesh's size) to the
#: line of its neighbours along the cut is dropped: the cut goes straight on there. Float32 input
#: (Blender's) bends its geodesics by rounding at such diagonals: its callers pass more.
DISSOLVE = 1e-12


@dataclass
class Cut:
    """A mesh with a curve cut into it.

    polygons: the new mesh; its first V vertices are the old ones, unchanged, the new ones follow.
    vertices, loops: how each new vertex and loop takes its attributes from the old ones
    (Interpolation). face_source (F',): the old face each new face is (part of).
    replaced (k,): the old faces the cut split or gave a corner, whose pieces are the new faces
    from `first_new_face` on; the old faces the cut missed come first, in their order.
    vertex_edge (N, 2): for each new vertex (index V + i) the old vertices of the edge it lies on,
    or −1, −1 inside a face. chains: the vertices along each curve, one array per curve
    (a closed curve's first vertex repeated at its end). edges (E, 2): the new mesh's edges along
    the curve. region: for a closed curve, the new faces on its left (counter-clockwise round
    it, seen along the normals), or None."""
    polygons: Polygons
    vertices: Interpolation
    loops: Interpolation
    face_source: np.ndarray
    replaced: np.ndarray
    first_new_face: int
    vertex_edge: np.ndarray
    chains: list
    edges: np.ndarray
    region: np.ndarray = None

    @property
    def old_vertex_count(self):
        return len(self.vertices) - len(self.vertex_edge)


#: Which side of a closed curve is its region.
REGION_SIDES = ("SMALLER", "LEFT", "RIGHT")


def cut(polygons, surface, tracks, triangulated=False, dissolve=DISSOLVE, snap=SNAP_DISTANCE, guides=(),
        region_side="LEFT"):
    """Cut `tracks` (a Track on `surface`, the MeshSurface made from `polygons`, or a list of
    them: the strokes of a drawing, which may cross) into the mesh. `triangulated`: leave the split
    faces as triangles instead of merging them into polygons. `dissolve`: how far (relative to the
    mesh's size) a cut point on a face's inner diagonal may be off the line of its neighbours
    along the cut and still be dropped. `snap`: how close (relative to the mesh's size) a curve
    point is on an edge or at a vertex. Where the curve runs along edges of the mesh (cut in
    before), those edges are the cut there: nothing is split, and they are marked like the rest.
    `guides`: more Tracks cut in with them (a groove's level lines) whose edges are not the cut's
    `edges` and bound no region; their chains follow the tracks' in `chains`. `region_side`: the
    region of a single closed curve is the faces on its left (counter-clockwise round it, seen
    along the normals), on its right, or on the side of smaller area (REGION_SIDES)."""
    if region_side not in REGION_SIDES:
        raise ManifoldError(f"cut: region side {region_side!r} is none of {', '.join(REGION_SIDES)}")
    if len(surface.input_vertex) != len(polygons.vertices):
        raise ManifoldError(f"cut: the surface was made from a mesh of {len(surface.input_vertex)} vertices, "
                            f"this one has {len(polygons.vertices)}")
    tracks = [tracks] if isinstance(tracks, Track) else list(tracks)
    if not tracks:
        raise ManifoldError("cut: no curves")
    points = _Points(polygons, surface, snap * surface.scale)
    stroke_pieces = []                                  # per track: (triangles, ids at start and end of each piece)
    for track in tracks + list(guides):
        triangles, starts, ends = _straightened(surface, *_along_edges(points, *track.segments(surface)),
                                                dissolve * surface.scale)
        ids = [(points.add(t, a), points.add(t, b)) for t, a, b in zip(triangles.tolist(), starts, ends)]
        stroke_pieces.append((triangles.tolist(), ids))
    pieces, along_sides = {}, []                        # triangle → [(global id, global id)]; pieces on a side
    for triangles, ids in stroke_pieces:
        for t, (a, b) in zip(triangles, ids):
            if a == b or (a, b) in pieces.get(t, []):
                continue
            side = _common_side(points, t, a, b)
            if side is None:
                pieces.setdefault(t, []).append((a, b))
            else:
                along_sides.append((t, side, a, b))
    atoms, chain_of_piece = {}, {}
    for t in sorted(set(points.local) | set(pieces)):
        atoms[t], runs = _split_triangle(points, t, pieces.get(t, []))
        chain_of_piece.update({(t, a, b): run for (a, b), run in runs.items()})
    for t, side, a, b in along_sides:                   # after every point on the sides is known
        chain_of_piece[(t, a, b)] = _along_side(points, t, side, a, b)
    cut_edges = {(min(u, v), max(u, v)) for run in chain_of_piece.values() for u, v in zip(run[:-1], run[1:])}
    chains = [_chain(triangles, ids, chain_of_piece) for triangles, ids in stroke_pieces]
    result = _rebuild(polygons, surface, points, atoms, cut_edges, chains, triangulated, dissolve * surface.scale)
    if guides:
        cut_edges = {(min(u, v), max(u, v)) for chain in result.chains[:len(tracks)]
                     for u, v in zip(chain[:-1].tolist(), chain[1:].tolist()) if u != v}
    result.edges = np.array(sorted(cut_edges), dtype=np.int64).reshape(-1, 2)
    _check_edges(result)
    if len(tracks) == 1 and tracks[0].closed:
        left = _left_of(result.polygons, result.chains[:1], cut_edges)
        if region_side == "LEFT":
            result.region = left
        else:
            right = _left_of(result.polygons, [chain[::-1] for chain in result.chains[:1]], cut_edges)
            smaller = _area(result.polygons, left) <= _area(result.polygons, right)
            result.region = right if region_side == "RIGHT" or not smaller else left
    return result


def _check_edges(result):
    """Every cut edge is an edge of the new faces, or of old faces where the curve ran along old
    edges (the cut is made before the mesh is written, so a cut that went wrong stops here, with
    the mesh as it was)."""
    polygons = result.polygons

    def sides_of(faces):
        found = set()
        for f in faces:
            face = polygons.face(f).tolist()
            found.update((min(u, v), max(u, v)) for u, v in zip(face, face[1:] + face[:1]))
        return found

    sides = sides_of(range(result.first_new_face, polygons.face_count))
    missing = [tuple(edge) for edge in result.edges.tolist() if tuple(edge) not in sides]
    if missing:                                   # along old edges: look at the old faces there
        loops = np.flatnonzero(np.isin(polygons.loop_vertex, np.unique(missing)))
        touching = np.unique(np.searchsorted(polygons.loop_start, loops, side="right") - 1)
        sides = sides_of(touching[touching >= 0].tolist())
        missing = [edge for edge in missing if edge not in sides]
    if missing:
        raise ManifoldError(f"cut: {len(missing)} edges along the curve are missing from the cut faces (between "
                            f"vertices {missing[0][0]} and {missing[0][1]}); the mesh is left as it was")


class _Points:
    """The cut's points: old vertices by index, new ones numbered from V on, each new one with its
    old vertices and weights, and per triangle the points it holds with their barycentrics."""

    def __init__(self, polygons, surface, snap):
        self.surface = surface
        self.snap = snap
        self._heights = None
        self.old = len(polygons.vertices)
        self.corner_loops = {}
        self.polygons = polygons
        self.weights = []                   # per new point: (old vertices (3,), weights (3,))
        self.edge = []                      # per new point: (a, b) of its edge, or (−1, −1)
        self.home = []                      # per new point: (surface triangle, barycentric) holding it
        self.on_edges = {}                  # (a, b), a < b → [(s from a, id)]
        self.inside = {}                    # triangle → ([barycentric], [id])
        self.local = {}                     # triangle → {id: barycentric}

    def corners(self, t):
        """The loops (3,) and old vertices (3,) of triangle t's corners."""
        if t not in self.corner_loops:
            loops = self.polygons.triangle_loops(self.surface, [t])[0]
            self.corner_loops[t] = (loops, self.polygons.loop_vertex[loops])
        return self.corner_loops[t]

    def add(self, t, bary):
        """The id of the point at barycentrics `bary` of triangle t (made if new), recorded in
        every triangle holding it."""
        bary = self.snapped(t, bary)
        support = np.flatnonzero(bary > 0)
        _, corner = self.corners(t)
        if len(support) == 1:
            vertex = int(corner[support[0]])
            self._hold(t, vertex, bary)
            return vertex
        if len(support) == 3:
            held = self.inside.setdefault(t, ([], []))            # (barycentrics, ids) of its inner points
            if held[0]:
                gaps = np.abs(np.array(held[0]) - bary).max(axis=1)
                nearest = int(np.argmin(gaps))
                if gaps[nearest] <= COINCIDENT:
                    return held[1][nearest]
            found = self._new(corner, bary, (-1, -1), (t, bary))
            held[0].append(bary)
            held[1].append(found)
            self._hold(t, found, bary)
            return found
        k = int(next(k for k in range(3) if bary[k] == 0)) + 1     # the side from corner k to k + 1
        k %= 3
        found = self._on_edge(t, k, bary)
        twin = int(self.surface.topology.twin[3 * t + k])
        if twin >= 0:                                              # the same point seen from across
            other, j = twin // 3, twin % 3
            across = np.zeros(3)
            across[j], across[(j + 1) % 3] = bary[(k + 1) % 3], bary[k]
            self._on_edge(other, j, across)
        return found

    def snapped(self, t, bary):
        """A curve point's barycentrics in triangle t, snapped onto a side nearer than `snap`."""
        return _snapped(bary, self.heights(t), self.snap)

    def heights(self, t):
        """The heights of triangle t (3,) over the sides opposite its corners."""
        if self._heights is None:                 # every triangle's at once: one numpy round
            opposite = self.surface.edge_length.reshape(-1, 3)[:, [1, 2, 0]]
            self._heights = 2.0 * self.surface.area[:, None] / np.maximum(opposite, 1e-300)
        return self._heights[t]

    def _on_edge(self, t, k, bary):
        _, corner = self.corners(t)
        a, b = int(corner[k]), int(corner[(k + 1) % 3])
        s = float(bary[(k + 1) % 3])                               # from a towards b
        key, s = ((a, b), s) if a < b else ((b, a), 1.0 - s)
        for other, found in self.on_edges.get(key, []):
            if abs(other - s) <= COINCIDENT:
                break
        else:
            weights = np.array([1.0 - s, s, 0.0])
            found = self._new(np.array([key[0], key[1], key[0]]), weights, key, (t, bary))
            self.on_edges.setdefault(key, []).append((s, found))
        self._hold(t, found, bary)
        return found

    def _new(self, vertices, weights, edge, home):
        self.weights.append((np.asarray(vertices, dtype=np.int64), np.asarray(weights, dtype=np.float64)))
        self.edge.append(edge)
        self.home.append(home)
        return self.old + len(self.weights) - 1

    def _hold(self, t, point, bary):
        self.local.setdefault(t, {}).setdefault(point, bary)

    def positions(self, vertices):
        if not self.weights:
            return np.zeros((0, 3))
        index = np.array([w[0] for w in self.weights])
        weight = np.array([w[1] for w in self.weights])
        return np.einsum("nk,nkj->nj", weight, vertices[index])


def _snapped(bary, heights=None, snap=0.0):
    """Barycentrics with those of points (nearly) on a side made 0: below SNAP, or nearer the
    side than `snap` (its `heights` given), and the rest scaled to sum to 1."""
    bary = np.asarray(bary, dtype=np.float64)
    near = bary <= SNAP if heights is None else (bary <= SNAP) | (bary * heights <= snap)
    near[np.argmax(bary)] = False              # in a triangle narrower than `snap`: at its nearest corner
    bary = np.where(near, 0.0, bary)
    total = bary.sum()
    if total <= 0:
        raise ManifoldError("cut: a curve point with no positive barycentric coordinate")
    return bary / total


def _along_edges(points, triangles, starts, ends):
    """The pieces (triangles (m,), start and end barycentrics (m, 3)), snapped, with consecutive
    pieces along one edge of the mesh joined: a curve cut in before runs along its new edges (up
    to rounding), and its points in the middle of such a run would split those edges again for
    nothing."""
    joined_triangles, joined_starts, joined_ends, joined_edges = [], [], [], []
    surface = points.surface
    for t, a, b in zip(np.asarray(triangles).tolist(), starts, ends):
        a, b = points.snapped(t, a), points.snapped(t, b)
        both = (a == 0.0) & (b == 0.0)
        edge = None
        if both.any():
            j = int(np.argmax(both))
            edge = frozenset(surface.triangles[t, [(j + 1) % 3, (j + 2) % 3]].tolist())
        if edge is not None and joined_edges and joined_edges[-1] == edge:
            joined_ends[-1] = _in_triangle(surface, t, b, joined_triangles[-1])
            continue
        joined_triangles.append(t)
        joined_starts.append(a)
        joined_ends.append(b)
        joined_edges.append(edge)
    return (np.array(joined_triangles, dtype=np.int64), np.array(joined_starts).reshape(-1, 3),
            np.array(joined_ends).reshape(-1, 3))


def _straightened(surface, triangles, starts, ends, tolerance):
    """The pieces with consecutive ones in one triangle joined where the point between them is
    inside it and within `tolerance` of the line joining their other ends: a dense curve's
    samples bending by less than the input's rounding would make only slivers."""
    if len(triangles) < 2:
        return triangles, starts, ends
    corners = surface.vertices[surface.triangles[triangles]]
    keep_triangles, keep_starts, keep_ends = [int(triangles[0])], [starts[0]], [ends[0]]
    for k in range(1, len(triangles)):
        t = int(triangles[k])
        joined = (t == keep_triangles[-1] and np.all(keep_ends[-1] > 0)
                  and _off_line(keep_starts[-1] @ corners[k], keep_ends[-1] @ corners[k], ends[k] @ corners[k])
                  <= tolerance)
        if joined:
            keep_ends[-1] = ends[k]
            continue
        keep_triangles.append(t)
        keep_starts.append(starts[k])
        keep_ends.append(ends[k])
    return (np.array(keep_triangles, dtype=np.int64), np.array(keep_starts).reshape(-1, 3),
            np.array(keep_ends).reshape(-1, 3))


def _in_triangle(surface, source, bary, target):
    """Barycentrics in triangle `target` of a point on a side of `source` that both share."""
    out = np.zeros(3)
    for k in np.flatnonzero(bary > 0).tolist():
        out[int(np.flatnonzero(surface.triangles[target] == surface.triangles[source, k])[0])] = bary[k]
    return out


def _common_side(points, t, a, b):
    """The corner of triangle t opposite a side holding both points a and b, or None."""
    held = points.local[t]
    both = (held[a] == 0.0) & (held[b] == 0.0)
    return int(np.argmax(both)) if both.any() else None


def _along_side(points, t, corner, a, b):
    """The cut's points from a to b along the side of triangle t opposite `corner`, in order."""
    _, corners = points.corners(t)
    first, second = int(corners[(corner + 1) % 3]), int(corners[(corner + 2) % 3])
    key = (min(first, second), max(first, second))
    along = sorted([(0.0, key[0]), (1.0, key[1])] + points.on_edges.get(key, []))
    ids = [found for _, found in along]
    i, j = ids.index(a), ids.index(b)
    return ids[i:j + 1] if i <= j else ids[j:i + 1][::-1]


def _split_triangle(points, t, pieces):
    """Triangle t triangulated with every cut point it holds as a vertex and its pieces as chains
    of edges: (triangles as global id triples, counter-clockwise as the triangle is wound; for
    each piece (a, b) the global ids along it). Crossings of pieces become new points inside."""
    _, corner = points.corners(t)
    held = points.local.get(t, {})
    ids = [int(c) for c in corner]
    local_bary = list(np.eye(3))
    index = {v: k for k, v in enumerate(ids)}
    for point, bary in held.items():
        if point not in index:
            index[point] = len(ids)
            ids.append(point)
            local_bary.append(bary)
    layout = [bary[1:] for bary in local_bary]         # the triangle as (0, 0), (1, 0), (0, 1): affine
    segments = [(index[a], index[b]) for a, b in pieces]
    crossings, runs = arrange(np.array(layout), segments, 1.0)
    for x, y in crossings.tolist():
        bary = _snapped(np.array([1.0 - x - y, x, y]))
        point = points.add(t, bary)
        index[point] = len(ids)
        ids.append(point)
        local_bary.append(bary)
        layout.append(bary[1:])
    sides = [[], [], []]
    for i in range(3, len(ids)):
        bary = local_bary[i]
        for k in range(3):
            if bary[(k + 2) % 3] == 0.0:
                sides[k].append(i)
    for k in range(3):
        sides[k].sort(key=lambda i: local_bary[i][(k + 1) % 3])
    constraints = [(run[i], run[i + 1]) for run in runs for i in range(len(run) - 1)]
    local = triangulate(np.array(layout), sides, constraints, 1.0)
    out_runs = {}
    for (a, b), run in zip(pieces, runs):
        out_runs[(a, b)] = [ids[i] for i in run]
    return [tuple(ids[i] for i in triangle) for triangle in local], out_runs


def _chain(triangles, node_ids, runs):
    """The vertices along one curve, piece after piece."""
    chain = []
    for t, (a, b) in zip(triangles, node_ids):
        run = runs.get((t, a, b), [a, b]) if a != b else [a]
        for v in run:
            if not chain or chain[-1] != v:
                chain.append(v)
    return np.array(chain, dtype=np.int64)


def _rebuild(polygons, surface, points, atoms, cut_edges, chains, triangulated, dissolve):
    """The new mesh: old faces the cut missed, then the pieces of those it reached (cut_edges
    and chains updated where points are dissolved)."""
    old_count = points.old
    touched_triangles = np.array(sorted(atoms), dtype=np.int64)
    replaced = np.unique(surface.triangle_face[touched_triangles]) if len(atoms) else np.zeros(0, dtype=np.int64)
    on_cut = lambda u, v: (min(u, v), max(u, v)) in cut_edges
    positions = np.concatenate([polygons.vertices, points.positions(polygons.vertices)])
    inner = _on_inner_diagonals(points, surface)

    def straight(u, w, v):
        """Whether the corner at w, between u and v, is as good as straight (and not a point to
        be dropped): it turns by less than NEARLY_STRAIGHT, or w is off the line u–v by no more
        than the dissolving distance (where the input's rounding could turn the corner the
        other way: a dense curve's gently bending chain)."""
        off = _off_line(positions[u], positions[w], positions[v])
        if w in inner and off <= dissolve:
            return False
        return off <= dissolve or _straight(positions[u], positions[w], positions[v])
    new_faces, face_source = [], []
    for face in replaced.tolist():
        face_atoms = []
        for t in _triangles_of(surface, face):
            t = int(t)
            if t in atoms:
                face_atoms.extend(atoms[t])
            else:
                face_atoms.append(tuple(int(v) for v in points.corners(t)[1]))
        pieces = [list(a) for a in face_atoms] if triangulated else merge(face_atoms, on_cut, straight)[0]
        new_faces.extend(pieces)
        face_source.extend([face] * len(pieces))
    if not triangulated:
        new_faces, chains = _dissolve(points, surface, new_faces, chains, cut_edges, dissolve)
    # a face the cut only passed at a corner comes back as it was: not replaced
    same = [_same_loop(pieces, polygons.face(face).tolist()) for pieces, face in zip(new_faces, face_source)]
    alone = np.bincount(np.array(face_source, dtype=np.int64), minlength=polygons.face_count) == 1
    unchanged = {face for face, equal in zip(face_source, same) if equal and alone[face]}
    if unchanged:
        new_faces = [f for f, source in zip(new_faces, face_source) if source not in unchanged]
        face_source = [source for source in face_source if source not in unchanged]
        replaced = np.array([f for f in replaced.tolist() if f not in unchanged], dtype=np.int64)
    kept = np.ones(polygons.face_count, dtype=bool)
    kept[replaced] = False
    kept_faces = np.flatnonzero(kept)
    kept_loop = np.ones(len(polygons.loop_vertex), dtype=bool)
    kept_loop[_ranges(polygons.loop_start[replaced], polygons.loop_total[replaced])] = False
    kept_loops = np.flatnonzero(kept_loop)
    total = np.concatenate([polygons.loop_total[kept_faces], [len(f) for f in new_faces]]).astype(np.int64)
    loop_vertex = np.concatenate([polygons.loop_vertex[kept_loops],
                                  np.array([v for f in new_faces for v in f], dtype=np.int64)])
    start = np.concatenate([[0], np.cumsum(total)[:-1]]).astype(np.int64)
    new_count = len(points.weights)
    vertices = np.concatenate([polygons.vertices, points.positions(polygons.vertices)])
    result_polygons = Polygons.trusted(vertices, start, total, loop_vertex)
    vertex_rows = np.array([w[0] for w in points.weights], dtype=np.int64).reshape(-1, 3)
    vertex_weights = np.array([w[1] for w in points.weights]).reshape(-1, 3)
    vertex_source = np.concatenate([np.arange(old_count), -1 - np.arange(new_count)])
    # the loops: copies of the kept faces' loops, then per corner of a new face the loop of its
    # old face at an old vertex, or the mix of that face's loops a new vertex stands for
    loop_source = [kept_loops]
    rows, weights = [], []
    for face, corners in zip(face_source, new_faces):
        at = {int(v): int(l) for v, l in zip(polygons.face(face), range(polygons.loop_start[face],
                                                                          polygons.loop_start[face]
                                                                          + polygons.loop_total[face]))}
        sources = []
        for v in corners:
            if v < old_count:
                sources.append(at[v])
                continue
            old_vertices, w = points.weights[v - old_count]
            sources.append(-1 - len(rows))
            rows.append([at[int(o)] for o in old_vertices])
            weights.append(w)
        loop_source.append(np.array(sources, dtype=np.int64))
    loop_source = np.concatenate(loop_source)
    loops = Interpolation(loop_source, np.array(rows, dtype=np.int64).reshape(-1, 3),
                          np.array(weights).reshape(-1, 3))
    return Cut(result_polygons, Interpolation(vertex_source, vertex_rows, vertex_weights), loops,
               np.concatenate([kept_faces, np.array(face_source, dtype=np.int64)]), replaced, len(kept_faces),
               np.array(points.edge, dtype=np.int64).reshape(-1, 2), chains, np.zeros((0, 2), dtype=np.int64))


def _triangles_of(surface, face):
    """The surface triangles of an input face: looked up by bisection where the triangles come
    in the order of their faces (Blender's loop triangles, fans of polygons), else by the
    surface's index of them."""
    order = surface.triangle_face
    if _in_face_order(surface):
        return np.arange(np.searchsorted(order, face, "left"), np.searchsorted(order, face, "right"))
    return surface._triangles_of_face(face, "face")


def _in_face_order(surface):
    found = surface.__dict__.get("_cut_in_face_order")
    if found is None:
        found = surface.__dict__["_cut_in_face_order"] = bool(np.all(np.diff(surface.triangle_face) >= 0))
    return found


def _straight(a, b, c):
    """Whether the corner at b, from a on to c, turns by less than NEARLY_STRAIGHT (plain floats:
    called once per corner of every merged polygon)."""
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = a.tolist(), b.tolist(), c.tolist()
    fx, fy, fz, sx, sy, sz = bx - ax, by - ay, bz - az, cx - bx, cy - by, cz - bz
    if fx * sx + fy * sy + fz * sz <= 0:
        return False
    turn = math.hypot(fy * sz - fz * sy, fz * sx - fx * sz, fx * sy - fy * sx)
    return turn <= NEARLY_STRAIGHT * math.hypot(fx, fy, fz) * math.hypot(sx, sy, sz)


def _off_line(a, b, c):
    """How far b is from the segment a–c (infinite where it is not between them)."""
    ac = c - a
    length = float(ac @ ac)
    s = float((b - a) @ ac) / length if length > 0 else -1.0
    return float(np.linalg.norm(a + s * ac - b)) if 0.0 < s < 1.0 else np.inf


def _on_inner_diagonals(points, surface):
    """The new points on a diagonal inside an old face (an edge between two triangles of it)."""
    twin, triangle_face = surface.topology.twin, surface.triangle_face
    found = set()
    for i, (t, bary) in enumerate(points.home):
        zero = np.flatnonzero(bary == 0)
        if len(zero) != 1:
            continue
        across = int(twin[3 * t + (int(zero[0]) + 1) % 3])
        if across >= 0 and triangle_face[across // 3] == triangle_face[t]:
            found.add(points.old + i)
    return found


def _same_loop(first, second):
    """Whether two vertex loops are the same up to where they start."""
    if len(first) != len(second) or not first:
        return False
    try:
        k = second.index(first[0])
    except ValueError:
        return False
    return second[k:] + second[:k] == list(first)


def _dissolve(points, surface, faces, chains, cut_edges, tolerance):
    """Drop the new points where the cut crosses a diagonal inside an old face (one the face was
    fanned into triangles by, not one of its edges) straight on: on each side of the cut they are
    a corner between two cut edges in line, so a quad cut from edge to edge stays two quads.
    Renumbers the remaining new points; returns (faces, chains), cut_edges updated in place."""
    old = points.old
    twin, triangle_face = surface.topology.twin, surface.triangle_face
    positions = None
    neighbours = {}
    for chain in chains:
        for i in range(1, len(chain) - 1):
            neighbours.setdefault(int(chain[i]), []).append((int(chain[i - 1]), int(chain[i + 1])))
    holders = {}
    for f, face in enumerate(faces):
        for i, v in enumerate(face):
            if v >= old:
                holders.setdefault(v, []).append((face[i - 1], face[(i + 1) % len(face)]))
    drop = set()
    for p, seen in neighbours.items():
        if p < old or len(seen) != 1 or len(holders.get(p, ())) != 2:
            continue
        t, bary = points.home[p - old]
        zero = np.flatnonzero(bary == 0)
        if len(zero) != 1:
            continue
        k = (int(zero[0]) + 1) % 3
        across = int(twin[3 * t + k])
        if across < 0 or triangle_face[across // 3] != triangle_face[t]:
            continue                                      # an edge of the old face: the corner stays
        u, w = seen[0]
        if any({a, b} != {u, w} for a, b in holders[p]):
            continue
        if positions is None:
            positions = np.concatenate([points.polygons.vertices, points.positions(points.polygons.vertices)])
        if _off_line(positions[u], positions[p], positions[w]) <= tolerance:
            drop.add(p)
    if not drop:
        return faces, chains
    # the cut edges through dropped points go; the kept points either side of a run of them
    # (two diagonals crossed in a row) are joined
    for chain in chains:
        before, skipped = None, False
        for v in chain.tolist():
            if v in drop:
                skipped = True
                continue
            if before is not None and skipped:
                cut_edges.add((min(before, v), max(before, v)))
            before, skipped = v, False
    for edge in [e for e in cut_edges if e[0] in drop or e[1] in drop]:
        cut_edges.discard(edge)
    kept = [i for i in range(len(points.weights)) if old + i not in drop]
    number = {old + i: old + j for j, i in enumerate(kept)}
    renumber = lambda v: number.get(v, v)
    points.weights = [points.weights[i] for i in kept]
    points.edge = [points.edge[i] for i in kept]
    points.home = [points.home[i] for i in kept]
    faces = [[renumber(v) for v in face if v not in drop] for face in faces]
    chains = [np.array([renumber(int(v)) for v in chain if int(v) not in drop], dtype=np.int64) for chain in chains]
    edges = {(renumber(u), renumber(v)) for u, v in cut_edges}
    cut_edges.clear()
    cut_edges.update(edges)
    return faces, chains


def _area(polygons, faces):
    """The total area of the polygons' `faces` (each as a fan)."""
    total = 0.0
    for f in np.asarray(faces).tolist():
        corners = polygons.vertices[polygons.face(f)]
        total += 0.5 * float(np.linalg.norm(np.cross(corners[1:-1] - corners[0], corners[2:] - corners[0]).sum(axis=0)))
    return total


def _left_of(polygons, chains, cut_edges):
    """The faces on the left of a closed cut: those with a cut edge in the cut's direction, and
    every face reached from them without crossing the cut."""
    loop_next = polygons.next_loop(np.arange(len(polygons.loop_vertex)))
    tail, head = polygons.loop_vertex, polygons.loop_vertex[loop_next]
    face = polygons.loop_face
    by_edge = {}
    for f, u, v in zip(face.tolist(), tail.tolist(), head.tolist()):
        by_edge[(u, v)] = f
    seeds = []
    for chain in chains:
        for u, v in zip(chain[:-1].tolist(), chain[1:].tolist()):
            if (u, v) in by_edge:
                seeds.append(by_edge[(u, v)])
    inside = np.zeros(polygons.face_count, dtype=bool)
    stack = list(set(seeds))
    inside[stack] = True
    while stack:
        f = stack.pop()
        for u, v in zip(polygons.face(f).tolist(), np.roll(polygons.face(f), -1).tolist()):
            if (min(u, v), max(u, v)) in cut_edges:
                continue
            g = by_edge.get((v, u))
            if g is not None and not inside[g]:
                inside[g] = True
                stack.append(g)
    return np.flatnonzero(inside)


def cut_curve(polygons, points, closed=False, triangulated=False, surface=None):
    """Cut the curve through surface points `points` (k, 4) into the polygon mesh (`surface`: its
    MeshSurface, made from `polygons` when not given): consecutive samples are joined along the
    surface as in tracks.trace."""
    return cut_curves(polygons, [(points, closed)], triangulated, surface)


def cut_curves(polygons, curves, triangulated=False, surface=None, dissolve=DISSOLVE, snap=SNAP_DISTANCE):
    """Cut several curves, [(surface points (k, 4), closed)], into the mesh at once (they may
    cross: their crossings become vertices of both)."""
    if surface is None:
        surface = MeshSurface(polygons.vertices, polygons.faces())
    tracks = [trace(surface, points, closed=closed, name=f"curve {i}") for i, (points, closed) in enumerate(curves)]
    return cut(polygons, surface, tracks, triangulated=triangulated, dissolve=dissolve, snap=snap)
