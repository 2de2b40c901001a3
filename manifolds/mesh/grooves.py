"""Grooves along a curve on a mesh (panel lines): the strip within half a width of the curve over
the surface, sunk by a profile of the exact distance from the curve.

The strip's rim, and for profiles with steps the lines where they change slope, are level lines
of the band's distance (bands.py): cut into the mesh with the curve (cut.py), they give the
profile vertices exactly where it bends, so a V has its rim and its bottom line, a flat groove
its rim and the edges of its bottom, whatever the mesh's resolution. Each vertex inside then
sinks along the normal by depth × profile(x), x its distance from the curve over half the width
(0 on the curve, 1 on the rim).
"""

import numpy as np

from ..errors import ManifoldError
from . import bands
from .cut import SNAP_DISTANCE, cut
from .tracks import trace

#: Per profile: the levels (fractions of half the width) cut into the mesh, and how deep (a
#: fraction of the depth) a vertex sinks at x.
PROFILES = {
    "V": ((1.0,), lambda x: 1.0 - x),
    "FLAT": ((0.5, 1.0), lambda x: np.minimum(1.0, 2.0 * (1.0 - x))),
    "ROUND": ((0.25, 0.5, 0.75, 1.0), lambda x: np.sqrt(np.maximum(1.0 - x * x, 0.0))),
}


#: A barycentric coordinate of a crossing below this is rounding: the crossing is on that side.
ON_EDGE = 1e-12


def profile_of(name):
    if name not in PROFILES:
        raise ManifoldError(f"groove: profile {name!r} is none of {', '.join(PROFILES)}")
    return PROFILES[name]


def level_lines(polygons, surface, tracks, width, profile="V", snap=SNAP_DISTANCE):
    """The lines to cut in with the curves (Tracks on `surface`, made from the polygon mesh
    `polygons`) for a groove `width` wide: their Tracks, the level (a distance) of each, and the
    distance from the nearest curve per mesh vertex (infinite beyond the rim and a few edges more).

    The distance is exact at the vertices and taken as linear along edges; across an edge the
    curve crosses it dips to 0 there, so the level lines are found on the mesh with the curves cut
    in (triangulated, the curves' vertices at 0), then given as points of the mesh itself. `snap`
    as the cut's (pass the one the lines will be cut in with)."""
    if not width > 0:
        raise ManifoldError(f"groove: the width must be positive (got {width})")
    levels, _ = profile_of(profile)
    half = 0.5 * width
    reach = half + 2.0 * float(surface.edge_length.max())
    welded = np.full(len(surface.vertices), np.inf)
    for track in tracks:
        inside, found = bands.track_distances(surface, track, reach)
        np.minimum.at(welded, surface.input_vertex[inside], found)
    distance = welded[surface.input_vertex]
    split = cut(polygons, surface, tracks, triangulated=True, snap=snap)
    value = distances_after_cut(split, distance, len(tracks), ())
    corners, faces = _band_triangles(polygons, surface, split, value, welded < reach)
    positions = split.vertices(polygons.vertices)
    lines, line_levels = [], []
    for level in levels:
        for crossings, closed in _level_lines(corners, value, level * half):
            points = _on_surface(surface, positions, faces, crossings)
            lines.append(trace(surface, points, closed=closed, name=f"the groove's line at {level * half:g}"))
            line_levels.append(level * half)
    return lines, np.array(line_levels), distance


def _band_triangles(polygons, surface, split, value, near_welded):
    """The triangles (n, 3) of the mesh with the curves cut in (vertex numbers of `split`) that
    have a corner in the band (`value` per vertex of split, `near_welded` per welded vertex of the
    surface), and the face of the mesh each lies in: the cut's triangles of the faces it reached,
    the surface's of the others."""
    new = np.array([split.polygons.face(f) for f in range(split.first_new_face, split.polygons.face_count)],
                   dtype=np.int64).reshape(-1, 3)
    chosen = np.isfinite(value[new]).any(axis=1) & (value[new] < np.finfo(float).max / 8).any(axis=1)
    replaced = np.zeros(polygons.face_count, dtype=bool)
    replaced[split.replaced] = True
    old = np.flatnonzero(~replaced[surface.triangle_face] & near_welded[surface.triangles].any(axis=1))
    old_corners = polygons.loop_vertex[polygons.triangle_loops(surface, old)].reshape(-1, 3)
    return (np.concatenate([new[chosen], old_corners]),
            np.concatenate([split.face_source[split.first_new_face:][chosen], surface.triangle_face[old]]))


def _level_lines(corners, value, level):
    """The polylines where `value` (per vertex, linear along edges) crosses `level` in the
    triangles `corners` (n, 3): [((crossings (m, 3): triangle row, vertex u, vertex v, s), closed)]
    with the point at (1 − s) u + s v."""
    corner_value = value[corners]
    below = corner_value < level
    crossed = np.flatnonzero(below.any(axis=1) & ~below.all(axis=1))
    crossing_of, links = {}, []
    for row in crossed.tolist():
        ends = []
        for k in range(3):
            u, v = int(corners[row, k]), int(corners[row, (k + 1) % 3])
            a, b = value[u], value[v]
            if (a < level) == (b < level):
                continue
            key = (min(u, v), max(u, v))
            if key not in crossing_of:
                s = min(max((level - value[key[0]]) / (value[key[1]] - value[key[0]]), 0.0), 1.0)
                crossing_of[key] = (row, key[0], key[1], s)
            ends.append(key)
        links.append(ends)
    return [(np.array([crossing_of[key] for key in line]), closed) for line, closed in _chains(crossing_of, links)]


def _chains(keys, links):
    """Walk the crossings linked in pairs (one pair per triangle) into polylines of their keys."""
    neighbours = {key: [] for key in keys}
    for a, b in links:
        neighbours[a].append(b)
        neighbours[b].append(a)
    seen, lines = set(), []
    ends = [key for key, near in neighbours.items() if len(near) == 1]
    for start in ends + list(neighbours):
        if start in seen:
            continue
        line, previous, current = [start], None, start
        seen.add(start)
        while True:
            following = [n for n in neighbours[current] if n != previous and n not in seen]
            if not following:
                break
            previous, current = current, following[0]
            seen.add(current)
            line.append(current)
        closed = len(line) > 2 and line[0] in neighbours[line[-1]]
        if len(line) > 1:
            lines.append((line, closed))
    return lines


def _on_surface(surface, positions, faces, crossings):
    """The crossings (rows: triangle row, u, v, s) as surface points (m, 4) of the mesh: each in
    the triangle of its face that holds it."""
    rows = crossings[:, 0].astype(np.int64)
    u, v, s = crossings[:, 1].astype(np.int64), crossings[:, 2].astype(np.int64), crossings[:, 3]
    at = (1.0 - s)[:, None] * positions[u] + s[:, None] * positions[v]
    by_face = np.argsort(surface.triangle_face, kind="stable")
    first = np.searchsorted(surface.triangle_face[by_face], faces[rows], side="left")
    last = np.searchsorted(surface.triangle_face[by_face], faces[rows], side="right")
    out = np.empty((len(at), 4))
    for i, point in enumerate(at):
        candidates = by_face[first[i]:last[i]]
        weights = [_barycentric(surface.vertices[surface.triangles[t]], point) for t in candidates.tolist()]
        best = int(np.argmax([w.min() for w in weights]))
        bary = np.where(weights[best] > ON_EDGE, weights[best], 0.0)
        out[i] = np.concatenate([[float(candidates[best])], bary / bary.sum()])
    return out


def _barycentric(corners, point):
    first, second, offset = corners[1] - corners[0], corners[2] - corners[0], point - corners[0]
    gram = np.array([[first @ first, first @ second], [first @ second, second @ second]])
    b1, b2 = np.linalg.lstsq(gram, np.array([first @ offset, second @ offset]), rcond=None)[0]
    return np.array([1.0 - b1 - b2, b1, b2])


def distances_after_cut(result, distance, curves, levels):
    """The distance from the curves per vertex of a Cut (`result`) of them with their level lines
    as guides: old vertices keep theirs (`distance`, per old vertex), the curves' own vertices are
    at 0, the level lines' at their levels, other new ones mixed from the old."""
    known = np.where(np.isfinite(distance), distance, np.finfo(float).max / 4)
    out = result.vertices(known)
    old = result.old_vertex_count
    for i, chain in enumerate(result.chains):
        new = chain[chain >= old]
        out[new] = 0.0 if i < curves else levels[i - curves]
    return out


def sink(positions, polygons, distance, width, depth, profile="V"):
    """The displacement (V, 3) of a cut mesh's vertices (at `positions`, faces `polygons`) that
    sinks those nearer the curve than half the width along their normals by depth × profile(x)."""
    _, fraction = profile_of(profile)
    x = np.minimum(np.asarray(distance, dtype=np.float64), width) / (0.5 * width)
    inside = np.flatnonzero(x < 1.0)
    displacement = np.zeros_like(positions, dtype=np.float64)
    if len(inside):
        normals = vertex_normals(positions, polygons, inside)
        displacement[inside] = -depth * fraction(np.maximum(x[inside], 0.0))[:, None] * normals
    return displacement


def vertex_normals(positions, polygons, vertices):
    """Unit area-weighted normals (k, 3) at `vertices` of the polygon mesh (its faces as fans)."""
    loop_vertex, face = polygons.loop_vertex, polygons.loop_face
    wanted = np.zeros(len(positions), dtype=bool)
    wanted[vertices] = True
    touched = np.zeros(polygons.face_count, dtype=bool)
    touched[face[(face >= 0) & wanted[loop_vertex]]] = True
    loops = np.flatnonzero((face >= 0) & touched[np.maximum(face, 0)])
    first = polygons.loop_start[face[loops]]
    following = polygons.next_loop(loops)
    fan = (loops != first) & (following != first)
    a, b, c = (positions[loop_vertex[i]] for i in (first[fan], loops[fan], following[fan]))
    face_normal = np.zeros((polygons.face_count, 3))
    np.add.at(face_normal, face[loops[fan]], np.cross(b - a, c - a))
    normals = np.zeros((len(positions), 3))
    np.add.at(normals, loop_vertex[loops], face_normal[face[loops]])
    normals = normals[vertices]
    return normals / np.maximum(np.linalg.norm(normals, axis=1), 1e-300)[:, None]
