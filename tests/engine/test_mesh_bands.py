"""Geodesic bands (manifolds/mesh/bands.py): the exact distance from a curve to every vertex
within a radius, against the exact MMP oracle run from the curve's points made vertices."""

import numpy as np
import pytest

from manifolds.errors import ManifoldError
from manifolds.mesh import MeshSurface
from manifolds.mesh.bands import FALLOFFS, curve_points, distances, falloff
from manifolds.mesh.tracks import trace
from meshes import bumpy_patch, icosphere, noisy, torus
from real_data import load, oracle, points_as_vertices

#: Both are exact; the issue asks for 1e-6 (relative to the mesh's size); they agree far closer.
AGREE = 1e-6

SYNTHETIC = {"torus": torus, "bumpy patch with boundary": bumpy_patch,
             "noisy icosphere": lambda: (noisy(icosphere(3)[0], 0.02), icosphere(3)[1])}


def oracle_band(mesh, sources, radius):
    """MMP distances from the nearest source point to every vertex of the mesh."""
    vertices, triangles, ids = points_as_vertices(mesh, sources)
    exact, number = oracle(vertices, triangles)
    found, _ = exact.geodesicDistances(np.unique(number[ids]).astype(np.int32))
    return found[number[:len(mesh.vertices)]]


def check_band(mesh, points, radius, closed=False):
    track = trace(mesh, points, closed=closed)
    vertices, found = distances(mesh, points, radius, closed=closed)
    expected = oracle_band(mesh, track.nodes, radius)
    assert np.all(found < radius)
    assert np.abs(found - expected[vertices]).max() <= AGREE * mesh.scale
    # every vertex the oracle puts well inside the radius is in the band
    missed = np.setdiff1d(np.flatnonzero(expected < radius * (1 - 1e-9)), vertices)
    assert len(missed) == 0, missed[:5]
    return vertices


@pytest.mark.parametrize("name", list(SYNTHETIC))
@pytest.mark.parametrize("closed", [False, True])
def test_band_agrees_with_mmp_on_synthetic_meshes(name, closed):
    mesh = MeshSurface(*SYNTHETIC[name]())
    points = mesh.random(np.random.default_rng(4), (5,))
    band = check_band(mesh, points, 0.2 * mesh.scale, closed)
    assert 0 < len(band) < len(mesh.vertices)                                # a band, not the whole mesh


def test_band_agrees_with_mmp_on_the_bunny():
    mesh = MeshSurface(*load("bunny10k_textured.obj"))
    main = np.flatnonzero(mesh.component == np.bincount(mesh.component).argmax())
    rng = np.random.default_rng(2)
    start = mesh.surface_points(rng.choice(main, 1), rng.dirichlet([1, 1, 1], 1))
    near, _ = mesh.closest_points(mesh.positions(start) + 0.1 * mesh.scale * rng.normal(size=(3, 3)))
    near = near[mesh.component[near[:, 0].astype(int)] == mesh.component[int(start[0, 0])]]
    check_band(mesh, np.concatenate([start, near]), 0.05 * mesh.scale)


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


def test_points_added_along_the_pieces_only_bring_the_curve_closer():
    mesh = MeshSurface(*bumpy_patch())
    points = mesh.random(np.random.default_rng(6), (4,))
    radius, spacing = 0.3 * mesh.scale, 0.01 * mesh.scale
    coarse_vertices, coarse = distances(mesh, points, radius)
    fine_vertices, fine = distances(mesh, points, radius, spacing=spacing)
    common, a, b = np.intersect1d(coarse_vertices, fine_vertices, return_indices=True)
    assert np.all(fine[b] <= coarse[a] + 1e-12)
    assert np.all(fine[b] >= coarse[a] - 0.5 * spacing - 1e-12)
    track = trace(mesh, points)
    added = curve_points(mesh, track, spacing)
    assert len(added) > len(track.nodes)
    triangles, starts, ends = track.segments(mesh)
    corners = mesh.vertices[mesh.triangles[triangles]]
    pieces = np.stack([np.einsum("ni,nij->nj", starts, corners), np.einsum("ni,nij->nj", ends, corners)], axis=1)
    steps = np.linalg.norm(np.diff(mesh.positions(added[len(track.nodes):]), axis=0), axis=1)
    assert steps.min() > 0 and pieces.shape[0] == len(triangles)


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
