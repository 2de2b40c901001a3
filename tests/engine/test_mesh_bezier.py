"""The de Casteljau engine, unchanged, on meshes: shortest, straightest and tangent projection."""

import contextlib

import numpy as np
import pytest

import manifolds as mf
from manifolds.mesh import MeshSurface
from meshes import icosphere

T = np.linspace(0, 1, 17)


@pytest.fixture(scope="module")
def sphere():
    return MeshSurface(*icosphere(3))


@pytest.fixture
def controls(sphere):
    """Four control points a fifth of the sphere's size apart, on one side of it."""
    rng = np.random.default_rng(17)
    centre = np.array([0.3, 0.5, 0.8])
    positions = centre / np.linalg.norm(centre) + 0.25 * rng.normal(size=(4, 3))
    points, _ = sphere.closest_points(positions)
    return points


def positions(mesh, points):
    return mesh.positions(points)


@contextlib.contextmanager
def counted(shortest):
    """While it lasts, record for each locally shortest path asked of `shortest` whether it is
    searched for from scratch (no guide), and for each pair shot whether a straight path was
    found."""
    searched, shot, search, shoot = [], [], type(shortest).path, type(shortest).shoot

    def path(a, b, guide=None, exact=True):
        if not exact:
            searched.append(guide is None)
        return search(shortest, a, b, guide, exact)

    shortest.path = path
    shortest.shoot = lambda a, b: (found := shoot(shortest, a, b), shot.extend(p is not None for p in found))[0]
    try:
        yield searched, shot
    finally:
        del shortest.path, shortest.shoot


@pytest.mark.parametrize("variant", ["geodesic", "straightest_geodesic", "tangent_projection"])
def test_curves_start_and_end_at_the_control_points_and_stay_on_the_surface(sphere, controls, variant):
    phi = getattr(sphere, variant)
    curve = mf.bezier(phi, controls, T)
    assert curve.shape == (17, 4)
    assert np.all(sphere.contains(curve, 1e-12))
    assert np.abs(positions(sphere, curve[[0, -1]]) - positions(sphere, controls[[0, -1]])).max() < 1e-9
    steps = np.linalg.norm(np.diff(positions(sphere, curve), axis=0), axis=1)
    assert steps.max() < 0.2   # a curve, not scattered points


def test_shortest_curve_is_symmetric_under_reversal(sphere, controls):
    forward = mf.bezier(sphere.geodesic, controls, T)
    backward = mf.bezier(sphere.geodesic, controls[::-1], 1 - T)
    assert np.abs(positions(sphere, forward) - positions(sphere, backward)).max() < 1e-9


def test_subdivision_traces_the_same_curve_closely(sphere, controls):
    traced = mf.trace_by_subdivision(sphere.geodesic, controls, 4)
    direct = mf.bezier(sphere.geodesic, controls, T)
    assert np.abs(positions(sphere, traced[[0, -1]]) - positions(sphere, direct[[0, -1]])).max() < 1e-9
    assert np.abs(positions(sphere, traced) - positions(sphere, direct)).max() < 0.02


@pytest.mark.parametrize("kind", ["geodesic", "locally_shortest_geodesic"])
def test_phi_gives_its_end_points_as_given(sphere, controls, kind):
    """Φ_0(x, y) = x and Φ_1(x, y) = y bit for bit (not re-expressed in the path's end triangles),
    so the levels above the control polygon reuse its legs at t = 0 and 1."""
    sphere.forget_paths()
    ends = getattr(sphere, kind)(controls[:-1], controls[1:], np.array([[0.0], [1.0]]))
    assert ends[0].tobytes() == controls[:-1].tobytes() and ends[1].tobytes() == controls[1:].tobytes()


def test_a_locally_shortest_cubic_searches_only_its_control_polygon(sphere, controls):
    """A cubic of locally shortest paths searches from scratch only for its three control-polygon
    legs: 2 + 1 new paths per inner parameter, each warm-started or shot with the others of its
    level."""
    with counted(sphere.shortest_paths) as (searched, shot):
        sphere.forget_paths()
        mf.bezier(sphere.locally_shortest_geodesic, controls, T)
    assert sum(searched) == 3 and len(searched) + sum(shot) == 3 + 3 * (len(T) - 2) and sum(shot) > 0


def test_an_exact_cubic_searches_each_level_at_once(sphere, controls, monkeypatch):
    """An exact cubic runs one exact search per level of the de Casteljau triangle, for the pairs
    of that level it has not met (the legs once, then 2 and 1 per inner parameter). Its control
    polygon's legs are the locally shortest ones too, and none of its paths is longer than the
    locally shortest path between the same points."""
    solver, batches = sphere.exact_geodesics, []
    solve = type(solver).solve_many
    monkeypatch.setattr(solver, "solve_many", lambda a, b: (batches.append(len(a)), solve(solver, a, b))[1])
    sphere.forget_paths()
    mf.bezier(sphere.geodesic, controls, T)
    assert batches == [3, 2 * (len(T) - 2), len(T) - 2]
    exact = dict(sphere._recent[True])
    for key, path in exact.items():
        a, b = (np.frombuffer(end) for end in key)
        assert path.length <= sphere.path(a, b, exact=False).length * (1 + 1e-12)


def test_a_part_of_a_shortest_path_is_taken_from_it(sphere, controls):
    """The path from Φ_t(x, y) to y, and from x to Φ_t(x, y), is the part of the path from x to
    y (no search): its length is (1 − t), or t, times the whole, a fresh global search agrees,
    its pieces meet, and it starts along the whole path's direction there."""
    sphere.forget_paths()
    x, y = controls[0], controls[2]
    whole = sphere.path(x, y)
    middle = sphere.geodesic(x, y, 0.3)
    for a, b, share in ((middle, y, 0.7), (x, middle, 0.3)):
        shared = sphere._shared_path(a, b, True)
        assert shared is not None and shared[0] is sphere._recent[True][(x.tobytes(), y.tobytes())]
        part = sphere.shortest_paths.part(*shared)
        assert part.length == pytest.approx(share * whole.length, rel=1e-12)
        assert part.length == pytest.approx(sphere.path(a, b).length, rel=1e-12)
        assert np.abs(sphere.positions(part.point_at(0.0)) - sphere.positions(a)).max() < 1e-12
        assert np.abs(sphere.positions(part.point_at(1.0)) - sphere.positions(b)).max() < 1e-12
        ends = sphere.positions(np.concatenate([part.triangles[:, None], part.end], axis=1))
        starts = sphere.positions(np.concatenate([part.triangles[:, None], part.start], axis=1))
        assert np.abs(ends[:-1] - starts[1:]).max(initial=0.0) < 1e-12
        assert part.bends == whole.bends == 0
    assert np.abs(sphere.shortest_paths.part(whole, 0.0, 0.5).first_direction - whole.first_direction).max() < 1e-12


def test_a_subdivision_on_a_smooth_sphere_searches_little_besides_the_control_polygon(sphere, controls):
    """Locally shortest: a subdivision's new pairs lie on one leg of the polygon before (its part) or on two legs
    that meet, local pairs that are shot together: on a smooth sphere nearly all are found
    straight, so little besides the control polygon's three legs is searched for; the curve is
    the one found without shooting (each such pair warm-started or searched for), to 1e-12."""
    shortest = sphere.shortest_paths
    with counted(shortest) as (searched, shot):
        sphere.forget_paths()
        traced = mf.trace_by_subdivision(sphere.locally_shortest_geodesic, controls, 4)
    assert sum(shot) > 30 and sum(searched) - 3 <= 0.05 * len(shot), (sum(shot), len(shot), sum(searched))
    shortest.shoot = lambda a, b: [None] * len(a)
    try:
        sphere.forget_paths()
        searched_everywhere = mf.trace_by_subdivision(sphere.locally_shortest_geodesic, controls, 4)
    finally:
        del shortest.shoot
    assert np.abs(positions(sphere, traced) - positions(sphere, searched_everywhere)).max() < 1e-12


def test_paths_found_without_a_search_are_as_short_as_one_on_a_smooth_sphere():
    """Every locally shortest path that a curve finds without a search from scratch (direct evaluation and subdivision),
    warm-started from a nearby one, shot with the others of its level, or taken as a part of
    one found before, is as short as the exact path between the same points, to 1e-4
    (none tries the other side of the mesh's cone vertices). Before, a warm start joined to a
    short guide could come back to a triangle and hold the path round a vertex: up to 3.8 times
    too long here."""
    sphere = MeshSurface(*icosphere(4))
    centre = np.array([0.3, 0.5, 0.8])
    points = centre / np.linalg.norm(centre) + 0.25 * np.random.default_rng(5).normal(size=(4, 3))
    controls, _ = sphere.closest_points(points)
    shortest = sphere.shortest_paths
    locally = shortest.locally
    search, walk, shoot, part = type(shortest).path, type(locally).straight_sleeve, type(shortest).shoot, type(shortest).part
    ratios = {"warm": [], "shot": [], "part": []}
    walked = []

    def path(a, b, guide=None, exact=True):
        found = search(shortest, a, b, guide, exact)
        if guide is not None:
            ratios["warm"].append(found.length / search(shortest, a, b).length)
        return found

    def shot(sources, targets):
        found = shoot(shortest, sources, targets)
        ratios["shot"].extend(p.length / search(shortest, a, b).length
                              for a, b, p in zip(sources, targets, found) if p is not None)
        return found

    def part_of(path, low, high):
        found = part(shortest, path, low, high)
        ratios["part"].append(found.length / search(shortest, path.point_at(low), path.point_at(high)).length)
        return found

    def straight_sleeve(*args, **options):
        sleeve = walk(locally, *args, **options)
        walked.append(sleeve is not None)
        return sleeve

    shortest.path, locally.straight_sleeve, shortest.shoot, shortest.part = path, straight_sleeve, shot, part_of
    try:
        mf.trace_by_subdivision(sphere.locally_shortest_geodesic, controls, 5)
        sphere.forget_paths()
        mf.bezier(sphere.locally_shortest_geodesic, controls, np.linspace(0, 1, 33))
    finally:
        del shortest.path, locally.straight_sleeve, shortest.shoot, shortest.part
    counts = {kind: len(found) for kind, found in ratios.items()}
    assert counts["warm"] >= 3 and counts["shot"] > 100 and counts["part"] > 50 and sum(walked) >= 5, (counts, sum(walked))
    assert max(ratios["warm"] + ratios["shot"] + ratios["part"]) < 1 + 1e-4


def test_mesh_curves_follow_the_smooth_sphere(sphere, controls):
    """On a fine icosphere the geodesic Bézier is close to the sphere's own (Example 15)."""
    s2 = mf.Sphere(2)
    on_mesh = positions(sphere, mf.bezier(sphere.geodesic, controls, T))
    smooth = mf.bezier(s2.geodesic, s2.project(positions(sphere, controls)), T)
    assert np.abs(on_mesh - smooth).max() < 0.02


@pytest.mark.parametrize("kind", ["geodesic", "locally_shortest_geodesic", "straightest_geodesic"])
def test_aitken_runs_every_geodesic_past_its_ends(sphere, controls, kind):
    """Aitken's algorithm asks Φ_t for t outside [0, 1]: a shortest path goes on straightest past
    its ends, at its own speed; the interpolating curve passes through every control point."""
    phi = getattr(sphere, kind)
    through = mf.aitken(phi, controls, np.linspace(0, 1, 4))
    assert np.abs(positions(sphere, through) - positions(sphere, controls)).max() < 1e-9
    if kind != "straightest_geodesic":
        x, y = controls[0], controls[1]
        path = sphere.path(x, y, exact=kind == "geodesic")
        # through each end the geodesic goes on straight at the same speed: Φ_{1±ε} lie ε·L from y
        # on either side of it, and Φ_{±ε} from x
        for end, at in ((y, 1.0), (x, 0.0)):
            after, before = (positions(sphere, phi(x, y, at + step)) - positions(sphere, end) for step in (1e-6, -1e-6))
            assert np.linalg.norm(after) == pytest.approx(1e-6 * path.length, rel=1e-6)
            assert np.linalg.norm(after + before) < 1e-9 * path.length


def test_control_points_on_different_components_are_an_error():
    vertices, faces = icosphere(1)
    mesh = MeshSurface(np.concatenate([vertices, vertices + 3]), np.concatenate([faces, faces + len(vertices)]))
    controls = mesh.at_vertices(np.array([0, 1, len(vertices) + 2]))
    with pytest.raises(mf.ManifoldError, match="different connected component"):
        mf.bezier(mesh.geodesic, controls, T)
