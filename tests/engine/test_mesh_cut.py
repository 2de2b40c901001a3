"""A curve cut into a polygon mesh (manifolds/mesh/cut.py): the new edges run along the curve,
the mesh stays manifold with its area, its old vertices and every attribute interpolated without
tearing; straight cuts across a quad grid leave quads; a closed cut bounds its region."""

from collections import Counter

import numpy as np
import pytest

from manifolds.errors import ManifoldError
from manifolds.mesh import MeshSurface
from manifolds.mesh.cut import cut, cut_curve, cut_curves
from manifolds.mesh.polygons import Polygons
from manifolds.mesh.tracks import trace
from meshes import bumpy_patch, icosphere, torus

#: Every new point is a convex combination of old ones, computed once: rounding only.
ON_CURVE = 1e-9
AREA = 1e-9


def grid(n=8, quads=True):
    """A flat n × n grid on the unit square, of quads or of triangles."""
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    vertices = np.stack([x, y, np.zeros_like(x)], axis=-1).reshape(-1, 3)
    at = lambda i, j: i * (n + 1) + j
    faces = []
    for i in range(n):
        for j in range(n):
            quad = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]
            faces += [quad] if quads else [quad[:3], [quad[0], quad[2], quad[3]]]
    return vertices, np.array(faces)


MESHES = {"patch": lambda: bumpy_patch(12), "sphere": lambda: icosphere(3), "torus": lambda: torus()}


def fan_triangles(polygons):
    """The faces as fans of triangles, as index triples (for areas: the faces here are triangles,
    or planar, or the pieces of the same triangles the old faces were fanned into)."""
    return np.array([[f[0], f[i], f[i + 1]] for f in polygons.faces() for i in range(1, len(f) - 1)])


def area(vertices, triangles):
    p = vertices[triangles]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()


def signed_area_2d(uv, triangles):
    p = uv[triangles]
    a, b = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum()


def directed_edges(polygons):
    return Counter((u, v) for f in polygons.faces() for u, v in zip(f, f[1:] + f[:1]))


def distance_to_pieces(surface, track, positions):
    """The distance of each position (k, 3) to the nearest straight piece of the track."""
    triangles, starts, ends = track.segments(surface)
    corners = surface.vertices[surface.triangles[triangles]]
    a, b = np.einsum("ni,nij->nj", starts, corners), np.einsum("ni,nij->nj", ends, corners)
    ab = b - a
    s = np.clip(np.einsum("knj,nj->kn", positions[:, None] - a, ab) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
    nearest = a + s[..., None] * ab
    return np.linalg.norm(nearest - positions[:, None], axis=2).min(axis=1)


def cases():
    for name in MESHES:
        for seed in range(3):
            for closed in (False, True):
                yield name, seed, closed


@pytest.fixture(scope="module")
def meshes():
    out = {}
    for name, make in MESHES.items():
        vertices, faces = make()
        out[name] = (Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces))
    return out


@pytest.mark.parametrize("name,seed,closed", list(cases()))
def test_cut_runs_along_the_curve_and_keeps_the_mesh(meshes, name, seed, closed):
    polygons, surface = meshes[name]
    rng = np.random.default_rng(seed)
    track = trace(surface, surface.random(rng, (8,)), closed=closed)
    merged, triangulated = cut(polygons, surface, track), cut(polygons, surface, track, triangulated=True)
    old = len(polygons.vertices)
    for result in (merged, triangulated):
        new = result.polygons
        assert np.array_equal(new.vertices[:old], polygons.vertices)                 # old vertices untouched
        chain = result.chains[0]
        assert distance_to_pieces(surface, track, new.vertices[chain]).max() < ON_CURVE * surface.scale
        edges = {tuple(sorted(e)) for e in directed_edges(new)}
        assert all(tuple(sorted(e)) in edges for e in zip(chain[:-1].tolist(), chain[1:].tolist()))
        middles = new.vertices[result.edges].mean(axis=1)
        assert distance_to_pieces(surface, track, middles).max() < ON_CURVE * surface.scale
        assert max(directed_edges(new).values()) == 1                                # consistently wound
        assert len(np.unique(new.vertices, axis=0)) == len(new.vertices)              # no vertex twice
    # manifold (the surface checks edges and vertices), of the same area
    again = MeshSurface(triangulated.polygons.vertices, fan_triangles(triangulated.polygons))
    assert len(again.vertices) == len(triangulated.polygons.vertices)
    assert abs(again.area.sum() - surface.area.sum()) < AREA * surface.area.sum()
    for result in (merged, triangulated):
        new = result.polygons
        # untouched faces keep their loops, in their order
        kept = result.face_source[:result.first_new_face]
        assert not np.isin(kept, result.replaced).any()
        assert [new.face(f).tolist() for f in range(result.first_new_face)] == [polygons.face(f).tolist() for f in kept]
    assert merged.polygons.face_count <= triangulated.polygons.face_count
    assert not straight_corners(merged)


@pytest.mark.parametrize("name", list(MESHES))
def test_attributes_interpolate_per_face_without_tearing(meshes, name):
    """Positions come out of the vertex weights; a corner attribute that is a different affine
    function of position on every old face comes out as its own face's function at each new
    corner (so a seam stays a seam and a UV map never mixes across faces)."""
    polygons, surface = meshes[name]
    rng = np.random.default_rng(5)
    result = cut_curve(polygons, surface.random(rng, (6,)), surface=surface)
    new = result.polygons
    assert np.abs(result.vertices(polygons.vertices) - new.vertices).max() < 1e-12 * surface.scale
    maps = rng.normal(size=(polygons.face_count, 3, 2))
    offsets = rng.normal(size=(polygons.face_count, 2))
    corner_uv = lambda mesh, face_of_loop: (np.einsum("lj,ljk->lk", mesh.vertices[mesh.loop_vertex],
                                                       maps[face_of_loop]) + offsets[face_of_loop])
    old_uv = corner_uv(polygons, polygons.loop_face)
    expected = corner_uv(new, result.face_source[new.loop_face])
    assert np.abs(result.loops(old_uv) - expected).max() < 1e-9
    # a vertex attribute at old vertices is copied exactly
    weights = rng.uniform(size=len(polygons.vertices))
    assert np.array_equal(result.vertices(weights)[:len(polygons.vertices)], weights)
    assert np.all(result.vertices.nearest(np.arange(len(polygons.vertices))) < len(polygons.vertices))


def test_uv_island_area_unchanged():
    vertices, faces = bumpy_patch(12)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    uv = vertices[polygons.loop_vertex, :2] * [0.4, 0.3] + [0.5, 0.5]                  # one island
    for seed in range(4):
        track = trace(surface, surface.random(np.random.default_rng(seed), (8,)), closed=seed % 2 == 1)
        result = cut(polygons, surface, track, triangulated=True)
        new_uv = result.loops(uv)
        corners = np.arange(len(result.polygons.loop_vertex)).reshape(-1, 3)
        before = signed_area_2d(uv, np.arange(len(uv)).reshape(-1, 3))
        assert abs(signed_area_2d(new_uv, corners) - before) < 1e-9 * abs(before)


def test_a_straight_cut_across_a_quad_grid_leaves_quads():
    vertices, faces = grid(8)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    ends, _ = surface.closest_points(np.array([[0.0, 0.53, 0.0], [1.0, 0.53, 0.0]]))
    result = cut_curve(polygons, ends, surface=surface)
    new = result.polygons
    sizes = np.bincount(new.loop_total)
    assert sizes[4] == len(faces) + 8 and sizes.sum() == len(faces) + 8          # 8 quads crossed, each in two
    assert len(new.vertices) == len(vertices) + 9                                 # 7 inner edges and 2 boundary ones
    assert np.allclose(new.vertices[len(vertices):, 1], 0.53, atol=1e-12)
    assert len(result.edges) == 8


def straight_corners(result):
    """The corners of the new faces that are straight (v between its neighbours on one line)."""
    found = []
    vertices = result.polygons.vertices
    for f in range(result.first_new_face, result.polygons.face_count):
        face = result.polygons.face(f).tolist()
        for k, v in enumerate(face):
            a, b = vertices[v] - vertices[face[k - 1]], vertices[face[(k + 1) % len(face)]] - vertices[v]
            if a @ b > 0 and np.linalg.norm(np.cross(a, b)) <= 1e-9 * np.linalg.norm(a) * np.linalg.norm(b):
                found.append((f, v))
    return found


def test_an_edge_point_splits_the_face_beyond_at_it():
    vertices, faces = grid(4)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    ends, _ = surface.closest_points(np.array([[0.1, 0.1, 0.0], [0.1, 0.25, 0.0]]))   # ends on the edge y = 0.25
    result = cut_curve(polygons, ends, surface=surface)
    assert len(result.polygons.vertices) == len(vertices) + 2                       # no vertex twice across the edge
    beyond = np.flatnonzero(result.face_source == 1)                                 # the quad above the edge
    assert len(beyond) == 2 and all(len(result.polygons.face(f)) in (3, 4) for f in beyond)
    assert not straight_corners(result)         # a straight corner would tessellate into a triangle of no area


def test_a_closed_cut_bounds_its_region():
    vertices, faces = grid(10, quads=False)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    angles = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    ring = np.stack([0.5 + 0.3 * np.cos(angles), 0.5 + 0.3 * np.sin(angles), 0 * angles], axis=1)
    points, _ = surface.closest_points(ring)
    result = cut_curve(polygons, points, closed=True, surface=surface)
    polygon_area = 0.5 * 0.3 ** 2 * 12 * np.sin(2 * np.pi / 12)                   # straight between samples
    region = result.polygons
    inside = [[f[0], f[i], f[i + 1]] for f in (region.face(g).tolist() for g in result.region)
              for i in range(1, len(f) - 1)]
    assert abs(area(region.vertices, np.array(inside)) - polygon_area) < 1e-12
    assert result.chains[0][0] == result.chains[0][-1]


def test_curve_through_vertices_adds_no_vertex_there():
    vertices, faces = grid(4, quads=False)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    at = surface.at_vertices(np.array([0, 12]))                                  # corner to corner, along diagonals
    result = cut_curve(polygons, at, surface=surface)
    assert len(result.polygons.vertices) == len(vertices)
    assert result.edges.tolist() == [[0, 6], [6, 12]]                             # along the old diagonals
    assert result.polygons.face_count == polygons.face_count


def test_cut_needs_the_surface_of_this_mesh():
    vertices, faces = grid(4)
    other = grid(5)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(*other)
    points, _ = surface.closest_points(np.array([[0.1, 0.1, 0.0], [0.9, 0.8, 0.0]]))
    with pytest.raises(ManifoldError, match="surface"):
        cut(polygons, surface, trace(surface, points))


def test_crossing_curves_cut_at_once_share_their_crossing():
    vertices, faces = grid(8)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    first, _ = surface.closest_points(np.array([[0.0, 0.53, 0.0], [1.0, 0.47, 0.0]]))
    second, _ = surface.closest_points(np.array([[0.41, 0.0, 0.0], [0.6, 1.0, 0.0]]))
    loop, _ = surface.closest_points(np.array([[0.2, 0.2, 0], [0.8, 0.25, 0], [0.7, 0.8, 0], [0.3, 0.7, 0]]))
    result = cut_curves(polygons, [(first, False), (second, False), (loop, True)], surface=surface)
    assert len(result.chains) == 3 and result.region is None
    shared = set(result.chains[0].tolist()) & set(result.chains[1].tolist())
    assert len(shared) == 1                                                       # one vertex where they cross
    crossing = result.polygons.vertices[shared.pop()]
    tracks = [trace(surface, points, closed=closed) for points, closed in ((first, False), (second, False))]
    for track in tracks:
        assert distance_to_pieces(surface, track, crossing[None])[0] < ON_CURVE
    assert len(set(result.chains[0].tolist()) & set(result.chains[2].tolist())) == 2   # the line crosses the loop twice
    assert max(directed_edges(result.polygons).values()) == 1
    triangulated = cut_curves(polygons, [(first, False), (second, False), (loop, True)], triangulated=True,
                              surface=surface)
    again = MeshSurface(triangulated.polygons.vertices, fan_triangles(triangulated.polygons))
    assert abs(again.area.sum() - 1.0) < AREA


@pytest.mark.parametrize("name", ["bunny10k_textured.obj", "nut.ply"])
def test_cuts_on_real_meshes_keep_them_manifold_and_whole(name):
    """A scan and a CAD model (slivers, flat regions, boundaries): closed and open curves of a few
    samples, each cut merged and triangulated."""
    from real_data import load
    vertices, faces = load(name)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    main = np.flatnonzero(surface.component == np.bincount(surface.component).argmax())
    rng = np.random.default_rng(21)
    for closed in (False, True):
        start = surface.surface_points(rng.choice(main, 1), rng.dirichlet([1, 1, 1], 1))
        near, _ = surface.closest_points(surface.positions(start) + 0.08 * surface.scale * rng.normal(size=(4, 3)))
        points = np.concatenate([start, near[surface.component[near[:, 0].astype(int)] == surface.component[main[0]]]])
        track = trace(surface, points, closed=closed)
        merged, triangulated = cut(polygons, surface, track), cut(polygons, surface, track, triangulated=True)
        for result in (merged, triangulated):
            assert max(directed_edges(result.polygons).values()) == 1
            assert np.array_equal(result.polygons.vertices[:len(vertices)], polygons.vertices)
            chain = result.chains[0]
            assert distance_to_pieces(surface, track, result.polygons.vertices[chain]).max() < ON_CURVE * surface.scale
        again = MeshSurface(triangulated.polygons.vertices, fan_triangles(triangulated.polygons))
        assert abs(again.area.sum() - surface.area.sum()) < AREA * surface.area.sum()


@pytest.mark.parametrize("name", ["patch", "sphere"])
@pytest.mark.parametrize("closed", [False, True])
def test_cutting_the_same_curve_again_marks_the_edges_it_made(meshes, name, closed):
    """On a mesh whose cut leaves its surface as it was (triangles cut into triangles), the curve
    found again on the cut mesh runs along the edges the cut made: cut in once more, it splits
    nothing and its edges are those edges."""
    polygons, surface = meshes[name]
    samples = surface.random(np.random.default_rng(5), (6,))
    first = cut(polygons, surface, trace(surface, samples, closed=closed), triangulated=True)
    again = MeshSurface(first.polygons.vertices, first.polygons.faces())
    found, _ = again.closest_points(surface.positions(samples))
    second = cut(first.polygons, again, trace(again, found, closed=closed))
    assert len(second.vertex_edge) == 0 and second.polygons.face_count == first.polygons.face_count
    assert second.edges.tolist() == first.edges.tolist()


def test_a_cut_across_two_inner_diagonals_in_a_row_keeps_its_edges():
    """A hexagon fanned from one corner: a straight cut crosses two of its inner diagonals one
    after the other; both crossings are dropped (the cut goes straight on there) and the cut's
    edges are the faces' edges."""
    angles = np.arange(6) * np.pi / 3
    vertices = np.stack([np.cos(angles), np.sin(angles), np.zeros(6)], axis=1)
    polygons = Polygons.from_faces(vertices, np.array([[0, 1, 2, 3, 4, 5]]))
    surface = MeshSurface(vertices, [[0, 1, 2, 3, 4, 5]])
    points, _ = surface.closest_points(np.array([[0.75, -0.43, 0.0], [-0.6, 0.69, 0.0]]))
    result = cut(polygons, surface, trace(surface, points), dissolve=1e-9)
    sides = {tuple(sorted(e)) for e in directed_edges(result.polygons)}
    assert all(tuple(edge) in sides for edge in result.edges.tolist())
    crossed = result.chains[0]
    assert len(crossed) == 2 and result.edges.tolist() == [sorted(crossed.tolist())]


def test_a_dense_curve_leaves_no_polygon_of_many_corners():
    """Sixty samples along a wavy line through one quad: the pieces of the quad merge back into
    polygons of at most MAX_CORNERS corners."""
    from manifolds.mesh.merging import MAX_CORNERS
    vertices, faces = grid(1)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    x = np.linspace(0.05, 0.95, 60)
    points, _ = surface.closest_points(np.stack([x, 0.5 + 0.05 * np.sin(12 * x), 0 * x], axis=1))
    result = cut(polygons, surface, trace(surface, points))
    corners = [len(face) for face in result.polygons.faces()]
    assert max(corners) <= MAX_CORNERS and len(result.chains[0]) >= 60
    sides = {tuple(sorted(e)) for e in directed_edges(result.polygons)}
    assert all(tuple(edge) in sides for edge in result.edges.tolist())


@pytest.mark.parametrize("reverse", [False, True])
def test_the_region_of_a_loop_on_a_sphere_is_the_side_asked(reverse):
    """A small loop on a sphere bounds a cap and the rest: the smaller side is the cap whichever
    way the loop runs; left and right are the two sides."""
    vertices, faces = icosphere(3)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    angles = np.linspace(0, 2 * np.pi, 10, endpoint=False)[::-1 if reverse else 1]
    ring = np.stack([0.4 * np.cos(angles), 0.4 * np.sin(angles), np.full(10, 0.92)], axis=1)
    points, _ = surface.closest_points(ring)
    track = trace(surface, points, closed=True)
    regions = {side: cut(polygons, surface, track, region_side=side).region for side in ("SMALLER", "LEFT", "RIGHT")}
    count = cut(polygons, surface, track).polygons.face_count
    assert len(regions["LEFT"]) + len(regions["RIGHT"]) == count and not set(regions["LEFT"]) & set(regions["RIGHT"])
    assert regions["SMALLER"].tolist() == regions["RIGHT" if reverse else "LEFT"].tolist()
    assert len(regions["SMALLER"]) < count / 4
    with pytest.raises(ManifoldError, match="region side"):
        cut(polygons, surface, track, region_side="INSIDE")


def test_a_dense_nearly_straight_curve_is_cut_as_its_straight_pieces():
    """Samples inside a face bending by less than the dissolving distance are no vertices of the
    cut (they would make slivers only); those bending by more all are."""
    vertices, faces = grid(1)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    x = np.linspace(0.05, 0.95, 200)
    chains = []
    for wiggle in (1e-2, 1e-8):
        points, _ = surface.closest_points(np.stack([x, 0.3 + wiggle * np.sin(40 * x), 0 * x], axis=1))
        result = cut(polygons, surface, trace(surface, points), dissolve=1e-6)
        sides = {tuple(sorted(e)) for e in directed_edges(result.polygons)}
        assert all(tuple(edge) in sides for edge in result.edges.tolist())
        chains.append(len(result.chains[0]))
    assert chains[0] >= 190 and chains[1] <= 4
