"""Subdivision, tracing, Aitken, composite curves, conjugation, blending and products."""

import numpy as np
import pytest

import manifolds as mf
from cases import BY_NAME, CASES
from helpers import derivative, max_residual, relative_error


@pytest.fixture
def rng():
    return np.random.default_rng(2013)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_subdivision_polygons_end_at_the_split_point(case, rng):
    controls = case.controls(rng, 5)
    left, right = mf.subdivide(case.phi, controls, 0.3)
    point = mf.bezier(case.phi, controls, 0.3)[0]
    assert relative_error(left[0], controls[0]) < 1e-13 and relative_error(right[-1], controls[-1]) < 1e-13
    assert relative_error(left[-1], point) < 1e-12 and relative_error(right[0], point) < 1e-12


def test_euclidean_subdivision_reproduces_both_halves(rng):
    """In R^m the left polygon's curve is p(s u) and the right one's p(s + (1 − s) u)."""
    phi = mf.Euclidean(3).geodesic
    controls = rng.normal(size=(6, 3))
    left, right = mf.subdivide(phi, controls, 0.3)
    u = np.linspace(0, 1, 21)
    assert relative_error(mf.bezier(phi, left, u), mf.bezier(phi, controls, 0.3 * u)) < 1e-13
    assert relative_error(mf.bezier(phi, right, u), mf.bezier(phi, controls, 0.3 + 0.7 * u)) < 1e-13


def test_euclidean_tracing_by_subdivision_equals_direct_evaluation(rng):
    phi = mf.Euclidean(3).geodesic
    controls = rng.normal(size=(2, 4, 3))
    traced = mf.trace_by_subdivision(phi, controls, 5)
    assert traced.shape == (2, 33, 3)
    assert relative_error(traced, mf.bezier(phi, controls, np.linspace(0, 1, 33))) < 1e-13


@pytest.mark.parametrize("name", ["S2 geodesic", "SO3 geodesic", "SPD3 geodesic", "S2 tangent projection"])
def test_tracing_by_subdivision_is_nested_and_close_to_direct_evaluation(name, rng):
    """Junction points stay fixed when subdividing further (so they lie on the limit curve), stay
    on the manifold, and approximate the direct curve at the same dyadic parameters."""
    case = BY_NAME[name]
    controls = case.controls(rng, 4)
    coarse = mf.trace_by_subdivision(case.phi, controls, 3)
    fine = mf.trace_by_subdivision(case.phi, controls, 4)
    assert relative_error(fine[::2], coarse) < 1e-12
    assert max_residual(case.space, fine) < 1e-10
    direct = mf.bezier(case.phi, controls, np.linspace(0, 1, 17))
    assert relative_error(fine, direct) < 0.05


def test_tracing_survives_a_large_control_polygon(rng):
    """A cubic whose control polygon spans almost half the sphere: subdivision keeps every Φ call
    on short arcs and the result on the sphere."""
    s2 = mf.Sphere(2)
    controls = s2.from_directions([[1, 0, 0], [0, 1, 0.05], [-1, 0.05, 0.1], [0, -1, 0.2]])
    traced = mf.trace_by_subdivision(s2.geodesic, controls, 7)
    assert traced.shape == (129, 3)
    assert max_residual(s2, traced) < 1e-12
    assert s2.dist(traced[:-1], traced[1:]).max() < 0.1


@pytest.mark.parametrize("name", ["S2 geodesic", "SO3 geodesic", "SPD3 geodesic", "R+ geodesic"])
def test_aitken_interpolates_the_control_points(name, rng):
    case = BY_NAME[name]
    controls = case.controls(rng, 4)
    knots = np.array([0.0, 0.2, 0.7, 1.0])
    through = mf.aitken(case.phi, controls, knots, knots)
    assert relative_error(through, controls) < 1e-10
    assert max_residual(case.space, mf.aitken(case.phi, controls, np.linspace(0, 1, 50), knots)) < 1e-10


@pytest.mark.parametrize("name", ["S2 geodesic", "SO3 geodesic", "SE3 geodesic", "SPD3 geodesic"])
def test_c1_join_matches_velocities_at_the_junction(name, rng):
    """Reflecting the last handle through the junction (exp of minus log) gives a C¹ spline."""
    case = BY_NAME[name]
    space, phi = case.space, case.phi
    first = case.controls(rng, 4)
    second = case.controls(rng, 4)
    second[0] = first[-1]
    joined = mf.c1_segments(phi, np.stack([first, second]))
    assert relative_error(joined[0], first) < 1e-14
    out_of_first = derivative(lambda t: mf.bezier(phi, joined[0], t), 1.0)
    into_second = derivative(lambda t: mf.bezier(phi, joined[1], t), 0.0)
    assert relative_error(out_of_first, into_second) < 1e-6
    kinked = derivative(lambda t: mf.bezier(phi, np.stack([first, second])[1], t), 0.0)
    assert relative_error(out_of_first, kinked) > 1e-3
    assert max_residual(space, joined) < 1e-10


def test_composite_curve_is_one_polyline_without_repeated_junctions(rng):
    case = BY_NAME["S2 geodesic"]
    segments = np.stack([case.controls(rng, 4) for _ in range(3)])
    segments[1, 0], segments[2, 0] = segments[0, -1], segments[1, -1]
    line = mf.composite(case.phi, segments, 10)
    assert line.shape == (3 * 9 + 1, 3)
    assert relative_error(line[9], segments[0, -1]) < 1e-12
    assert relative_error(line[18], segments[1, -1]) < 1e-12
    assert np.all(case.space.dist(line[:-1], line[1:]) > 0)


def test_stereographic_curve_is_conjugate_to_the_euclidean_one(rng):
    """Theorem 10 b: H(p(t)) = p'(t) for H the stereographic projection (Example 12)."""
    s2 = mf.Sphere(2)
    case = BY_NAME["S2 stereographic"]
    controls = case.controls(rng, 5)
    t = np.linspace(0, 1, 40)
    on_sphere = mf.bezier(s2.stereographic_segment, controls, t)
    in_plane = mf.bezier(mf.Euclidean(2).geodesic, s2.stereographic(controls), t)
    assert relative_error(s2.stereographic(on_sphere), in_plane) < 1e-12


def test_conjugate_of_dynamical_is_dynamical(rng):
    """Theorem 10 a: the conjugate carries (f', g') and Φ'_t = f'(x, t g'(x, y))."""
    s2 = mf.Sphere(2)
    phi = s2.stereographic_segment
    x, y = BY_NAME["S2 stereographic"].controls(rng, 2, batch=(6,)).swapaxes(0, 1)
    assert phi.dynamical
    assert relative_error(phi.f(x, 0.4 * phi.g(x, y)), phi(x, y, 0.4)) < 1e-12


def test_blend_is_a_basic_function(rng):
    """Theorem 10 c: Ψ_0 = x, Ψ_1 = y, Ψ_t(x, x) = x, and blending a Φ with itself gives Φ."""
    s2 = mf.Sphere(2)
    psi = mf.blend(s2.geodesic, s2.geodesic, s2.tangent_projection)
    x, y = BY_NAME["S2 tangent projection"].controls(rng, 2, batch=(8,)).swapaxes(0, 1)
    assert relative_error(psi(x, y, 0.0), x) < 1e-12 and relative_error(psi(x, y, 1.0), y) < 1e-12
    assert relative_error(psi(x, x, 0.37), x) < 1e-12
    assert max_residual(s2, mf.bezier(psi, np.stack([x[:4], y[:4]], 1).reshape(-1, 3)[:5], np.linspace(0, 1, 20))) < 1e-10
    same = mf.blend(s2.geodesic, s2.geodesic, s2.geodesic)
    assert relative_error(same(x, y, 0.37), s2.geodesic(x, y, 0.37)) < 1e-12
    with pytest.raises(ValueError, match="same space"):
        mf.blend(s2.geodesic, s2.geodesic, mf.Sphere(2).geodesic)


def test_product_splits_joins_and_acts_factorwise(rng):
    product = mf.Product(mf.Euclidean(3), mf.PositiveReals(), mf.Sphere(2))
    x = product.random(rng, (4, 2))
    assert x.shape == (4, 2, 7)
    m, r, n = product.split(x)
    assert m.shape == (4, 2, 3) and r.shape == (4, 2) and n.shape == (4, 2, 3)
    assert np.array_equal(product.join([m, r, n]), x)
    y = product.random(rng, (4, 2))
    t = np.full((4, 2), 0.3)
    expected = [f.geodesic(a, b, t) for f, a, b in zip(product.factors, product.split(x), product.split(y))]
    assert relative_error(product.split(product.geodesic(x, y, t))[2], expected[2]) < 1e-14
    mixed = product.combine(product.factors[0].geodesic, product.factors[1].geodesic,
                            product.factors[2].tangent_projection)
    assert mixed.dynamical and not mixed.symmetric


def test_half_circle_segment_runs_on_the_circle_over_the_diameter(rng):
    """Example 5: |Φ_t(x, y) − (x + y)/2| = |x − y|/2, from x at t = 0 to y at t = 1."""
    r2 = mf.Euclidean(2)
    x, y = rng.normal(size=(2, 30, 2))
    t = rng.uniform(0, 1, 30)
    point = r2.half_circle(x, y, t)
    assert relative_error(np.linalg.norm(point - (x + y) / 2, axis=1), np.linalg.norm(x - y, axis=1) / 2) < 1e-13
    assert relative_error(r2.half_circle(x, y, 0.0), x) < 1e-14 and relative_error(r2.half_circle(x, y, 1.0), y) < 1e-14


def test_polygon_samples_each_segment(rng):
    case = BY_NAME["SO3 geodesic"]
    controls = case.controls(rng, 4)
    poly = mf.polygon(case.phi, controls, 9)
    assert poly.shape == (3, 9, 3, 3)
    for i in range(3):
        assert relative_error(poly[i, 0], controls[i]) < 1e-13 and relative_error(poly[i, -1], controls[i + 1]) < 1e-12
