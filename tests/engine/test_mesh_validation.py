"""Bad input to a mesh surface gets a ManifoldError naming the argument, the first bad index and the
broken condition, at ingestion and in every query; and what ingestion accepts: float32 seams, the
map from input faces to surface points."""

import math

import numpy as np
import pytest

import manifolds as mf
from manifolds.mesh import MeshSurface
from meshes import icosphere
from test_mesh_geodesics import grid


def raises(pattern):
    return pytest.raises(mf.ManifoldError, match=pattern)


@pytest.fixture(scope="module")
def sphere():
    return MeshSurface(*icosphere(2))


@pytest.fixture
def pair(sphere):
    return sphere.random(np.random.default_rng(4), 2)


QUERIES = {
    "path": lambda mesh, x, y: mesh.path(x, y),
    "dist": lambda mesh, x, y: mesh.dist(x, y),
    "log": lambda mesh, x, y: mesh.log(x, y),
    "straightest log": lambda mesh, x, y: mesh.straightest_log(x, y),
    "shortest Φ": lambda mesh, x, y: mesh.geodesic(x, y, 0.5),
    "locally shortest Φ": lambda mesh, x, y: mesh.locally_shortest_geodesic(x, y, 0.5),
    "straightest Φ": lambda mesh, x, y: mesh.straightest_geodesic(x, y, 0.5),
    "tangent projection Φ": lambda mesh, x, y: mesh.tangent_projection(x, y, 0.5),
}


@pytest.mark.parametrize("query", QUERIES)
@pytest.mark.parametrize("spoil, message", [
    (lambda p: p.__setitem__(2, np.nan), r"y: contains NaN or inf \(first at index \(2,\)\)"),
    (lambda p: p.__setitem__(0, np.nan), r"y: contains NaN or inf \(first at index \(0,\)\)"),
    (lambda p: p.__setitem__(0, -1.0), r"y: must satisfy triangle index an integer in 0\.\.319"),
    (lambda p: p.__setitem__(0, 320.0), r"y: must satisfy triangle index an integer"),
    (lambda p: p.__setitem__(0, 3.7), r"y: must satisfy triangle index an integer"),
    (lambda p: p.__setitem__(slice(1, 4), 1.0), r"y: must satisfy barycentric coordinates sum to 1 .*\(got 2\)"),
    (lambda p: p.__setitem__(slice(1, 4), [1.5, -0.5, 0.0]), r"y: must satisfy barycentric coordinates ≥ 0"),
], ids=["NaN barycentric", "NaN triangle", "triangle −1", "triangle out of range", "triangle 3.7",
        "barycentrics summing to 3", "negative barycentric"])
def test_every_query_names_a_bad_point(sphere, pair, query, spoil, message):
    x, y = pair[0], pair[1].copy()
    spoil(y)
    with raises(message):
        QUERIES[query](sphere, x, y)


def test_a_point_of_the_wrong_shape(sphere, pair):
    with raises(r"x: shape \(3,\) does not end with \(4,\)"):
        sphere.path(pair[0, :3], pair[1])
    with raises(r"path: x and y are one surface point each"):
        sphere.path(pair, pair)


def test_a_rounding_below_zero_is_projected_and_points_on_the_surface_kept_bit_for_bit(sphere, pair):
    x, y = pair[0].copy(), pair[1]
    x[1:] = [0.5, 0.5 + 1e-17, -1e-17]
    assert sphere.path(x, y).length == pytest.approx(sphere.path(np.array([x[0], 0.5, 0.5, 0.0]), y).length, rel=1e-14)
    assert sphere._points(pair, "points") is not None and sphere._points(pair, "points").tobytes() == pair.tobytes()


@pytest.mark.parametrize("vector, message", [
    ([np.nan, 0.0, 0.0], r"v: contains NaN or inf"),
    ([1e9, 0.0, 0.0], r"v: longer than 100 times the mesh's size"),
    ([1.0, 0.0], r"v: shape \(2,\) does not end with \(3,\)"),
])
def test_exp_names_a_bad_vector(sphere, pair, vector, message):
    with raises(message):
        sphere.exp(pair[0], np.array(vector))
    with raises(message):
        sphere.tangent_projection_exp(pair[0], np.array(vector))


def test_closest_points_take_positions_of_three_coordinates(sphere):
    with raises(r"positions: expected positions of shape \(k, 3\) or \(3,\), got \(3, 2\)"):
        sphere.closest_points(np.ones((3, 2)))
    with raises(r"positions: contains NaN"):
        sphere.closest_points([[np.nan, 0, 0]])
    points, distances = sphere.closest_points([0.0, 0.0, 2.0])
    assert points.shape == (1, 4) and distances[0] == pytest.approx(1.0, abs=0.05)


def test_ingestion_names_bad_faces_and_positions():
    vertices, faces = icosphere(1)
    with raises(r"faces: expected a \(F, k\) index array or a sequence of index sequences, got shape \(1, 80, 3\)"):
        MeshSurface(vertices, faces[None])
    with raises(r"faces\[0\]: expected integer vertex indices, got <U1 values"):
        MeshSurface(vertices, [["a", "b", "c"]] + faces[1:].tolist())
    with raises(r"faces: expected integer vertex indices, got float64 values"):
        MeshSurface(vertices, faces + 0.5)
    with raises(r"triangles: expected integer vertex indices, got float64 values that are not all whole numbers"):
        MeshSurface(vertices, triangles=np.where(faces == 3, 3.7, faces))
    with raises(r"triangle_face: expected one input face per triangle, shape \(80,\), got \(79,\)"):
        MeshSurface(vertices, triangles=faces, triangle_face=np.arange(79))
    far = vertices.copy()
    far[5, 1] = 1e300
    with raises(r"vertices\[5, 1\]: coordinate beyond ±1e\+150"):
        MeshSurface(far, faces)
    # whole numbers as floats are indices
    assert len(MeshSurface(vertices, triangles=faces.astype(float)).triangles) == 80


def _mirrored_half_sphere(n=12, m=8):
    """A UV half-sphere (x ≥ 0) in float32 and its mirror (merge off): the seam's vertices are
    cos(π/2) = a rounding away from x = 0 on each side, so the two halves' seams differ by about
    1e-7, while both halves share the poles exactly."""
    theta = np.linspace(0.0, np.pi, m + 1, dtype=np.float32)[1:-1]            # latitude rings
    phi = np.linspace(-np.pi / 2, np.pi / 2, n + 1, dtype=np.float32)           # half the longitudes
    ring = np.stack([np.outer(np.sin(theta), np.cos(phi)), np.outer(np.sin(theta), np.sin(phi)),
                     np.repeat(np.cos(theta)[:, None], n + 1, axis=1)], axis=-1).reshape(-1, 3)
    vertices = np.concatenate([ring, [[0, 0, 1], [0, 0, -1]]]).astype(np.float32)
    top, bottom = len(ring), len(ring) + 1
    index = lambda i, j: i * (n + 1) + j
    faces = [(top, index(0, j), index(0, j + 1)) for j in range(n)]
    faces += [(bottom, index(m - 2, j + 1), index(m - 2, j)) for j in range(n)]
    for i in range(m - 2):
        for j in range(n):
            faces += [(index(i, j), index(i + 1, j), index(i + 1, j + 1)), (index(i, j), index(i + 1, j + 1), index(i, j + 1))]
    faces = np.array(faces)
    mirrored = vertices * np.array([-1, 1, 1], dtype=np.float32)
    return np.concatenate([vertices, mirrored]).astype(np.float64), np.concatenate([faces, faces[:, ::-1] + len(vertices)])


def test_a_mirrored_half_with_merge_off_welds_at_its_float32_seam():
    """The seam's vertices a rounding apart are welded (relative to the mesh's size), so the poles
    are manifold (they were non-manifold vertices, two fans meeting at a point), the sphere has no
    boundary and is one component, and a path across the seam is the sphere's."""
    vertices, faces = _mirrored_half_sphere()
    seam = np.abs(vertices[:, 0]) < 1e-6
    assert 0 < np.abs(vertices[seam, 0]).max() < 1e-6
    mesh = MeshSurface(vertices, faces)
    assert not mesh.topology.is_boundary_vertex.any() and len(np.unique(mesh.component)) == 1
    assert len(mesh.vertices) == len(vertices) - np.count_nonzero(seam) // 2      # the seam and the poles, each once
    a, b = mesh.closest_points([[0.7, 0.0, 0.7], [-0.7, 0.0, 0.7]])[0]
    assert mesh.path(a, b).length == pytest.approx(mesh.path(b, a).length, rel=1e-12)
    assert mesh.path(a, b).length < 0.5 * math.pi * 1.01


def test_input_faces_map_to_surface_points():
    """A quad grid (each quad split in two) with one collapsed face: positions on a face, and a
    face's corners, become surface points of that face's triangles at those positions; a dropped
    face and a face that does not hold the vertex are errors."""
    n = 3
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0), indexing="ij")
    vertices = np.stack([x.ravel(), y.ravel(), 0.1 * x.ravel() * y.ravel()], axis=1)
    index = lambda i, j: i * (n + 1) + j
    quads = [[index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)] for i in range(n) for j in range(n)]
    quads.append([0, 0, 1])                                  # collapses: dropped
    mesh = MeshSurface(vertices, quads)
    assert mesh.dropped_faces.tolist() == [9]
    rng = np.random.default_rng(1)
    faces = rng.integers(9, size=6)
    weights = rng.dirichlet([1, 1, 1, 1], size=6)
    wanted = np.einsum("kc,kcj->kj", weights, vertices[np.array(quads[:9])[faces]])
    points = mesh.face_points(faces, wanted)
    assert np.all(mesh.triangle_face[points[:, 0].astype(int)] == faces)
    # the quads are not planar: a weighted corner position lies near, not on, the two triangles
    assert np.abs(mesh.positions(points) - wanted).max() < 0.05
    on_surface = mesh.positions(mesh.random(rng, 4))
    holders = mesh.face_of(mesh.closest_points(on_surface)[0])
    assert np.abs(mesh.positions(mesh.face_points(holders, on_surface)) - on_surface).max() < 1e-12
    corners = mesh.at_face_corners([4, 4], [quads[4][0], quads[4][2]])
    assert np.abs(mesh.positions(corners) - vertices[[quads[4][0], quads[4][2]]]).max() == 0.0
    assert np.all(mesh.triangle_face[corners[:, 0].astype(int)] == 4)
    with raises(r"face points\[0\]: input face 9 was dropped"):
        mesh.face_points([9], [[0.0, 0.0, 0.0]])
    with raises(r"face corners\[0\]: input face 4 has no corner at vertex 0"):
        mesh.at_face_corners([4], [0])
    with raises(r"face points\[0\]: no input face 12"):
        mesh.face_points([12], [[0.0, 0.0, 0.0]])
