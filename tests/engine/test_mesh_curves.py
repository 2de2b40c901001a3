"""Curves on meshes as the Blender tools build them: binding control points, splines of every
layout with each geodesic, the normal offset, smooth normals, errors."""

import numpy as np
import pytest

import manifolds as mf
from manifolds.mesh import MeshSurface, curves
from meshes import icosphere, torus


@pytest.fixture(scope="module")
def sphere():
    return MeshSurface(*icosphere(3))


@pytest.fixture
def positions(sphere):
    rng = np.random.default_rng(8)
    centre = np.array([0.2, -0.4, 0.9])
    return centre / np.linalg.norm(centre) + 0.2 * rng.normal(size=(7, 3))


def test_vertex_normals_of_a_sphere_are_radial(sphere):
    radial = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    assert np.abs(sphere.vertex_normals - radial).max() < 2e-2     # area weights on uneven triangles
    at_vertices = sphere.at_vertices(np.arange(10))
    assert np.abs(sphere.normals_at(at_vertices) - sphere.vertex_normals[sphere.input_vertex[:10]]).max() < 1e-12
    points, _ = sphere.closest_points(np.array([[0.3, 0.3, 0.9]]))
    normal = sphere.normals_at(points)[0]
    assert abs(np.linalg.norm(normal) - 1) < 1e-12 and normal @ sphere.normal[int(points[0, 0])] > 0.99


def test_bind_keeps_surface_points_that_still_match_and_rebinds_the_rest(sphere, positions):
    points = curves.bind(sphere, positions)
    on_surface = sphere.positions(points)
    again = curves.bind(sphere, on_surface, points)
    assert np.array_equal(again, points)            # nothing moved: the stored points stay
    moved = on_surface.copy()
    moved[2] += 0.05
    rebound = curves.bind(sphere, moved, points)
    assert np.array_equal(rebound[[0, 1, 3]], points[[0, 1, 3]])
    expected, _ = sphere.closest_points(moved[2:3])
    assert np.abs(sphere.positions(rebound[2]) - sphere.positions(expected[0])).max() < 1e-12
    # stored points from another mesh (triangle indices out of range) rebind from the positions
    stale = points.copy()
    stale[:, 0] = len(sphere.triangles) + 5
    assert np.abs(sphere.positions(curves.bind(sphere, on_surface, stale)) - on_surface).max() < 1e-9


@pytest.mark.parametrize("geodesic", curves.GEODESICS)
@pytest.mark.parametrize("layout", ["SINGLE", "C0", "C1"])
def test_curves_of_every_kind_lie_on_the_surface_and_start_at_the_first_control(sphere, positions, geodesic, layout):
    controls = curves.bind(sphere, positions if layout != "SINGLE" else positions[:4])
    out, points, polygon = curves.evaluate_curve(sphere, controls, geodesic, layout, 3, samples=17)
    assert np.all(sphere.contains(points, 1e-12))
    assert np.abs(out - sphere.positions(points)).max() == 0.0
    assert np.abs(out[0] - sphere.positions(controls[0])).max() < 1e-9
    assert np.abs(out[-1] - sphere.positions(controls[-1])).max() < 1e-9
    assert len(out) == (17 if layout == "SINGLE" else 33)
    assert polygon.shape == ((1, 4, 3) if layout == "SINGLE" else (2, 4, 3))


def test_offset_lifts_along_the_normal(sphere, positions):
    controls = curves.bind(sphere, positions[:4])
    flat, points, _ = curves.evaluate_curve(sphere, controls, samples=9)
    lifted, _, _ = curves.evaluate_curve(sphere, controls, samples=9, offset=0.05)
    assert np.abs(np.linalg.norm(lifted - flat, axis=1) - 0.05).max() < 1e-12
    outward = np.sum((lifted - flat) * flat, axis=1)
    assert np.all(outward > 0)


def test_a_closed_c1_chain_on_a_torus_returns_to_its_start():
    surface = MeshSurface(*torus(48, 24))
    angles = np.linspace(0, 2 * np.pi, 7)[:-1]
    ring = np.stack([1.4 * np.cos(angles), 1.4 * np.sin(angles), np.zeros(6)], axis=1)
    controls = curves.bind(surface, ring)
    out, _, _ = curves.evaluate_curve(surface, controls, layout="C1", degree=3, cyclic=True, samples=9)
    assert np.abs(out[0] - out[-1]).max() < 1e-9
    assert np.abs(np.hypot(out[:, 0], out[:, 1]) - 1.4).max() < 0.05     # along the outer equator


def test_errors(sphere, positions):
    controls = curves.bind(sphere, positions[:4])
    with pytest.raises(mf.ManifoldError, match="at least two"):
        curves.evaluate_curve(sphere, controls[:1])
    with pytest.raises(mf.ManifoldError, match="geodesic"):
        curves.evaluate_curve(sphere, controls, geodesic="STRAIGHT")
    with pytest.raises(mf.ManifoldError, match="multiple of 3"):
        curves.evaluate_curve(sphere, controls[:3], layout="C0")
    vertices, faces = icosphere(1)
    two = MeshSurface(np.concatenate([vertices, vertices + 3.0]), np.concatenate([faces, faces + len(vertices)]))
    points = curves.bind(two, np.array([vertices[0], vertices[5] + 3.0]))
    with pytest.raises(mf.ManifoldError, match="different connected component"):
        curves.evaluate_curve(two, points)


def test_fingerprints_tell_meshes_apart():
    vertices, faces = icosphere(1)
    same = curves.fingerprint(vertices.copy(), faces.copy())
    assert curves.fingerprint(vertices, faces) == same
    moved = vertices.copy()
    moved[3, 0] += 1e-9
    assert curves.fingerprint(moved, faces) != same
    assert curves.fingerprint(vertices, faces[::-1]) != same


def _stroke(vertices, centre, radius=0.25, height=0.05):
    """A sculpt-like dab: the vertices near `centre` pushed out radially."""
    weight = np.exp(-np.sum((vertices - centre) ** 2, axis=1) / radius ** 2)
    weight[weight < 1e-3] = 0.0                       # a brush's finite reach
    return vertices * (1 + height * weight)[:, None]


@pytest.fixture(scope="module")
def sculpted():
    """A noisy icosphere and a cubic curve on it, evaluated once (its paths remembered)."""
    vertices, triangles = icosphere(4)
    rng = np.random.default_rng(12)
    vertices = vertices * (1 + 0.01 * rng.normal(size=len(vertices)))[:, None]
    surface = MeshSurface(vertices, triangles)
    controls = curves.bind(surface, np.array([[0.9, 0.3, 0.3], [0.7, 0.6, 0.4], [0.5, 0.8, 0.1], [0.3, 0.9, -0.2]]))
    curve = curves.evaluate_curve(surface, controls, samples=24)[0]
    return vertices, triangles, surface, controls, curve


def test_a_stroke_away_from_a_curve_keeps_its_paths_and_its_shape(sculpted):
    """After a stroke on the far side, the new surface reuses the connectivity and path graph and
    keeps every remembered path; the curve evaluated on it equals one on a fresh set-up."""
    vertices, triangles, surface, controls, curve = sculpted
    moved = _stroke(vertices, np.array([-1.0, -0.2, 0.0]))
    assert 10 < np.count_nonzero(np.any(moved != vertices, axis=1)) < len(vertices) // 2
    after = MeshSurface(moved, triangles, like=surface)
    assert after.topology is surface.topology
    assert after.shortest_paths.graph.diagonal_end is surface.shortest_paths.graph.diagonal_end
    assert after.shortest_paths.mesh is after and surface.shortest_paths.mesh is surface
    assert len(after._recent[True]) == len(surface._recent[True]) > 50
    fresh = MeshSurface(moved, triangles)
    # the shared search graph is measured on the moved surface, when a search first needs it
    assert after.shortest_paths.graph.diagonal_length is None
    after.shortest_paths.path(*after.at_vertices([0, 1]), exact=False)
    assert np.array_equal(after.shortest_paths.graph.diagonal_length, fresh.shortest_paths.graph.diagonal_length)
    assert not np.array_equal(after.shortest_paths.graph.diagonal_length, surface.shortest_paths.graph.diagonal_length)
    kept = curves.evaluate_curve(after, curves.bind(after, surface.positions(controls), controls), samples=24)[0]
    assert np.abs(kept - curve).max() == 0.0
    assert np.abs(curves.evaluate_curve(fresh, controls, samples=24)[0] - kept).max() < 1e-9


def test_a_stroke_across_a_curve_drops_the_paths_it_reaches(sculpted):
    """A stroke over the curve's middle: the paths it can reach are recomputed, the others kept,
    and the curve agrees with one on a fresh set-up of the sculpted mesh."""
    vertices, triangles, surface, controls, curve = sculpted
    moved = _stroke(vertices, curve[len(curve) * 2 // 3], radius=0.06)
    after = MeshSurface(moved, triangles, like=surface)
    assert 0 < len(after._recent[True]) < len(surface._recent[True])
    rebound = curves.bind(after, surface.positions(controls), controls)
    result = curves.evaluate_curve(after, rebound, samples=24)[0]
    fresh = MeshSurface(moved, triangles)
    expected = curves.evaluate_curve(fresh, curves.bind(fresh, surface.positions(controls)), samples=24)[0]
    assert np.abs(result - expected).max() < 1e-9
    assert np.abs(result - curve).max() > 1e-3                  # the stroke did change the curve


def test_a_new_connectivity_starts_afresh(sculpted):
    vertices, triangles, surface, _, _ = sculpted
    flipped = triangles.copy()
    flipped[:, [1, 2]] = flipped[:, [2, 1]]                     # the same mesh wound the other way
    after = MeshSurface(vertices, flipped, like=surface)
    assert after.topology is not surface.topology and len(after._recent[True]) == 0


def test_unreached_paths_are_those_whose_ellipse_misses_the_change():
    """A straight path of length 2 from (−1, 0, 0) to (1, 0, 0): a change at its middle or just
    off it reaches it, one farther out than the ellipse |a − x| + |x − b| ≤ 2 + 2·reach does not."""
    from manifolds.mesh.paths import unreached
    ends = np.array([[[-1.0, 0, 0], [1.0, 0, 0]]])
    lengths = np.array([2.0])
    for point, reach, kept in (((0, 0, 0), 0.01, False), ((0, 0.1, 0), 0.01, False), ((0, 0.5, 0), 0.1, True),
                               ((3, 0, 0), 0.5, True), ((1.1, 0, 0), 0.15, False)):
        assert unreached(ends, lengths, (np.array([point], dtype=float), reach))[0] == kept
