"""Geodesic bands (manifolds/mesh/bands.py): the exact distance from a curve to every vertex
within a radius. Where the surface unfolds into the plane (a flat patch, a polyhedral cylinder)
against the closed form, the plane distance to the unfolded polyline; on curved meshes against the
exact MMP oracle run from the curve's points made vertices, which bounds the distance to the
continuous curve from above, and from below less half their spacing."""

import numpy as np
import pytest

from manifolds.errors import ManifoldError
from manifolds.mesh import MeshSurface, strips
from manifolds.mesh.bands import FALLOFFS, distances, falloff
from manifolds.mesh.tracks import trace
from meshes import bumpy_patch, icosphere, noisy, torus
from real_data import load, oracle, points_as_vertices

#: The issue's agreement with MMP, relative to the mesh's size.
AGREE = 1e-6
#: The oracle's points along the curve are at most this fraction of a typical edge apart.
ORACLE_SPACING = 1 / 16

SYNTHETIC = {"torus": torus, "bumpy patch with boundary": bumpy_patch,
             "noisy icosphere": lambda: (noisy(icosphere(3)[0], 0.02), icosphere(3)[1])}


def strip_error(mesh, track):
    """How far above the distance to the continuous curve the band may be (strips.py): a piece's
    far pseudo-source bends its rays by |AB|²/(8R), and its distance R rounds by a few ulps."""
    triangles, starts, ends = track.segments(mesh)
    corners = mesh.vertices[mesh.triangles[triangles]]
    longest = np.linalg.norm(np.einsum("ni,nij->nj", ends - starts, corners), axis=1).max()
    return longest * (1 / (8 * strips.FAR) + 16 * np.finfo(float).eps * strips.FAR)


def oracle_band(mesh, sources):
    """MMP distances from the nearest source point to every vertex of the mesh."""
    vertices, triangles, ids = points_as_vertices(mesh, sources)
    exact, number = oracle(vertices, triangles)
    found, _ = exact.geodesicDistances(np.unique(number[ids]).astype(np.int32))
    return found[number[:len(mesh.vertices)]]


def along_pieces(mesh, track, spacing):
    """Points along every piece of the track at most `spacing` apart, then its nodes (inserted
    last, so that no point falls on an edge the oracle's splitting made between two nodes)."""
    triangles, starts, ends = track.segments(mesh)
    corners = mesh.vertices[mesh.triangles[triangles]]
    lengths = np.linalg.norm(np.einsum("ni,nij->nj", ends - starts, corners), axis=1)
    inner = []
    for triangle, start, end, length in zip(triangles.tolist(), starts, ends, lengths):
        steps = max(int(np.ceil(length / spacing)), 1)
        fraction = (np.arange(1, steps) / steps)[:, None]
        inner.append(np.column_stack([np.full(steps - 1, float(triangle)), (1 - fraction) * start + fraction * end]))
    return np.concatenate(inner + [track.nodes])


def check_band(mesh, points, radius, closed=False):
    track = trace(mesh, points, closed=closed)
    vertices, found = distances(mesh, points, radius, closed=closed)
    spacing = ORACLE_SPACING * mesh.typical_edge
    to_points = oracle_band(mesh, along_pieces(mesh, track, spacing))
    tolerance = AGREE * mesh.scale
    assert np.all(found < radius)
    # no farther than points of the curve, no nearer than them less half their spacing
    assert np.all(found <= to_points[vertices] + tolerance)
    assert np.all(found >= to_points[vertices] - 0.5 * spacing - tolerance)
    # every vertex the oracle puts well inside the radius is in the band
    missed = np.setdiff1d(np.flatnonzero(to_points < radius - 0.5 * spacing - tolerance), vertices)
    assert len(missed) == 0, missed[:5]
    return vertices, found, track


@pytest.mark.parametrize("name", list(SYNTHETIC))
@pytest.mark.parametrize("closed", [False, True])
def test_band_lies_within_mmp_of_the_curves_points_on_synthetic_meshes(name, closed):
    mesh = MeshSurface(*SYNTHETIC[name]())
    points = mesh.random(np.random.default_rng(4), (5,))
    band, found, track = check_band(mesh, points, 0.2 * mesh.scale, closed)
    assert 0 < len(band) < len(mesh.vertices)                                # a band, not the whole mesh
    # nearer than the curve's nodes wherever the nearest point lies inside a piece
    at_nodes = oracle_band(mesh, track.nodes)[band]
    assert np.all(found <= at_nodes + AGREE * mesh.scale)
    assert np.any(found < at_nodes - 1e-3 * mesh.typical_edge)


def test_band_lies_within_mmp_of_the_curves_points_on_the_bunny():
    mesh = MeshSurface(*load("bunny10k_textured.obj"))
    main = np.flatnonzero(mesh.component == np.bincount(mesh.component).argmax())
    rng = np.random.default_rng(2)
    start = mesh.surface_points(rng.choice(main, 1), rng.dirichlet([1, 1, 1], 1))
    near, _ = mesh.closest_points(mesh.positions(start) + 0.1 * mesh.scale * rng.normal(size=(3, 3)))
    near = near[mesh.component[near[:, 0].astype(int)] == mesh.component[int(start[0, 0])]]
    check_band(mesh, np.concatenate([start, near]), 0.05 * mesh.scale)


def polyline_distance(points, polyline, closed):
    """The plane distance from each of `points` (n, 2) to a polyline (k, 2)."""
    ends = np.roll(polyline, -1, axis=0)
    starts, ends = (polyline, ends) if closed else (polyline[:-1], ends[:-1])
    along = ends - starts
    t = np.clip(np.einsum("nkj,kj->nk", points[:, None] - starts, along) / (along * along).sum(axis=1), 0, 1)
    nearest = starts + t[..., None] * along
    return np.linalg.norm(points[:, None] - nearest, axis=2).min(axis=1)


@pytest.mark.parametrize("closed", [False, True])
def test_band_on_a_flat_patch_is_the_plane_distance_to_the_polyline(closed):
    vertices, triangles = bumpy_patch(24, seed=1)
    rng = np.random.default_rng(0)
    inner = np.abs(vertices[:, :2]).max(axis=1) < 0.99
    vertices[:, 2] = 0.0
    vertices[inner, :2] += rng.uniform(-0.02, 0.02, (inner.sum(), 2))       # an irregular triangulation
    mesh = MeshSurface(vertices, triangles)
    points, _ = mesh.closest_points(np.column_stack([rng.uniform(-0.7, 0.7, (6, 2)), np.zeros(6)]))
    # the patch is convex: its geodesics are straight, the curve the polyline of its samples
    found_at, found = distances(mesh, points, 0.3, closed=closed)
    expected = polyline_distance(vertices[:, :2], mesh.positions(points)[:, :2], closed)
    error = strip_error(mesh, trace(mesh, points, closed=closed))
    assert np.abs(found - expected[found_at]).max() <= error
    assert np.array_equal(found_at, np.flatnonzero(expected < 0.3 - error)) or (
        np.abs(expected[np.setxor1d(found_at, np.flatnonzero(expected < 0.3))] - 0.3).max() <= error)


def polyhedral_cylinder(sides=20, rows=12, radius=1.0, height=2.0):
    """An open prism of `sides` flat quads round (triangulated), with its unrolling: (vertices,
    triangles, each vertex's (x, z) in the plane, the unrolled perimeter)."""
    angle = 2 * np.pi * np.arange(sides) / sides
    z = np.linspace(0, height, rows + 1)
    vertices = np.array([(radius * np.cos(a), radius * np.sin(a), h) for a in angle for h in z])
    width = 2 * radius * np.sin(np.pi / sides)
    plane = np.array([(i * width, h) for i in range(sides) for h in z])
    index = lambda i, j: (i % sides) * (rows + 1) + j
    triangles = [t for i in range(sides) for j in range(rows) for t in
                 ((index(i, j), index(i + 1, j), index(i + 1, j + 1)), (index(i, j), index(i + 1, j + 1), index(i, j + 1)))]
    return vertices, np.array(triangles), plane, sides * width


def test_band_on_a_polyhedral_cylinder_is_the_distance_in_its_unrolling():
    vertices, triangles, plane, perimeter = polyhedral_cylinder()
    mesh = MeshSurface(vertices, triangles)
    rng = np.random.default_rng(7)
    sides = 20
    width = perimeter / sides
    unrolled = np.column_stack([rng.uniform(0.3, 0.6, 5) * perimeter, rng.uniform(0.6, 1.4, 5)])
    column, t = np.divmod(unrolled[:, 0] / width, 1.0)
    angle = 2 * np.pi * np.stack([column, column + 1]) / sides
    ring = (1 - t) * np.stack([np.cos(angle[0]), np.sin(angle[0])]) + t * np.stack([np.cos(angle[1]), np.sin(angle[1])])
    points, _ = mesh.closest_points(np.column_stack([ring.T, unrolled[:, 1]]))     # on the prism's faces
    radius = 0.5
    found_at, found = distances(mesh, points, radius)
    # the unrolled strip is convex and the curve short of half the perimeter: no path wraps round
    expected = np.min([polyline_distance(plane + [shift, 0.0], unrolled, False)
                       for shift in (-perimeter, 0.0, perimeter)], axis=0)
    assert np.abs(found - expected[found_at]).max() <= strip_error(mesh, trace(mesh, points))
    assert np.all(expected[found_at] < radius + 1e-12)


def test_a_band_from_one_vertex_is_its_distance_field():
    mesh = MeshSurface(*torus())
    at = mesh.at_vertices(np.array([7]))
    vertices, found = distances(mesh, at, 0.3 * mesh.scale)
    assert found[list(vertices).index(7)] == 0.0
    neighbours = np.unique(mesh.triangles[np.any(mesh.triangles == 7, axis=1)])
    neighbours = neighbours[neighbours != 7]
    straight = np.linalg.norm(mesh.vertices[neighbours] - mesh.vertices[7], axis=1)
    by_vertex = dict(zip(vertices.tolist(), found.tolist()))
    assert np.allclose([by_vertex[v] for v in neighbours], straight, rtol=0, atol=1e-12)   # edges are shortest here


def test_a_curve_along_an_edge_measures_from_both_sides():
    vertices, triangles = bumpy_patch(8, seed=1)
    vertices[:, 2] = 0.0
    mesh = MeshSurface(vertices, triangles)
    ends = mesh.at_vertices(np.array([30, 31]))                # neighbours along a grid line
    found_at, found = distances(mesh, ends, 0.6)
    expected = polyline_distance(vertices[:, :2], vertices[[30, 31], :2], False)
    assert np.abs(found - expected[found_at]).max() <= 1e-12 + strip_error(mesh, trace(mesh, ends))
    assert np.all(np.isin(np.flatnonzero(expected < 0.6 - 1e-9), found_at))


def test_falloff_runs_from_one_on_the_curve_to_zero_at_the_radius():
    d = np.linspace(0, 2, 41)
    for kind in FALLOFFS:
        w = falloff(d, 1.5, kind)
        assert w[0] == 1.0 and np.all(w[d >= 1.5] == 0.0) and np.all(np.diff(w) <= 1e-15)
    with pytest.raises(ManifoldError, match="falloff"):
        falloff(d, 1.0, "CUBIC")


def test_bad_radius_is_an_error():
    mesh = MeshSurface(*torus())
    with pytest.raises(ManifoldError, match="radius"):
        distances(mesh, mesh.at_vertices(np.array([0])), 0.0)
