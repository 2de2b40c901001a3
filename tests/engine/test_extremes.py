"""Extreme and malformed input (issue 22 §0): each gets a correct result, checked against an
independent reference (closed forms, scipy, the 40-digit judge of reference.py), or a ManifoldError
that names the input."""

import numpy as np
import pytest

import manifolds as mf
import reference
from cases import CASES, rotation_about
from helpers import relative_error
from manifolds.linalg import hat, so3_exp, vee

EPS = np.finfo(float).eps
S2, SO3, SE3, SPD3 = mf.Sphere(2), mf.Rotations(), mf.RigidMotions(), mf.SPD(3)


def raises(pattern):
    return pytest.raises(mf.ManifoldError, match=pattern)


@pytest.fixture
def rng():
    return np.random.default_rng(2213)


def spd_with_condition(rng, kappa, count, n=3):
    """Random SPD(n) matrices with condition number exactly kappa (before rounding): eigenvalues
    1 and kappa and log-uniform between, times a random scale, in a random frame."""
    q, _ = np.linalg.qr(rng.normal(size=(count, n, n)))
    w = np.exp(rng.uniform(0, np.log(kappa), (count, n)))
    w[:, 0], w[:, 1] = 1.0, kappa
    w *= np.exp(rng.normal(size=(count, 1)))
    return (q * w[:, None, :]) @ np.swapaxes(q, -1, -2)


# -- SPD: the conditioning bound and accuracy up to it -------------------------------------------
def test_spd_refuses_condition_numbers_beyond_the_bound(rng):
    bound = mf.tolerances.SPD_CONDITION
    assert np.all(SPD3.contains(spd_with_condition(rng, bound / 10, 20)))
    bad = spd_with_condition(rng, bound * 10, 2)
    assert not np.any(SPD3.contains(bad))
    with raises(r"control points\[0\]: must satisfy condition number λ_max/λ_min ≤ 1e\+08"):
        mf.bezier(SPD3.geodesic, bad, [0.5])


@pytest.mark.parametrize("kappa", [1e2, 1e5, 1e8])
def test_spd_distance_and_geodesic_against_40_digits(kappa, rng):
    """Up to the bound the error in the affine-invariant distance is a few eps · κ: what rounding
    a matrix of condition κ to float64 causes (its small eigenvalues are known to eps · λ_max), κ
    the largest of the inputs' and the result's."""
    x, y = spd_with_condition(rng, kappa, 4), spd_with_condition(rng, kappa, 4)
    for i in range(4):
        expected = reference.spd_distance(x[i], y[i])
        tol = 16 * EPS * kappa * max(1.0, expected)
        assert abs(SPD3.dist(x[i], y[i]) - expected) < tol
        assert abs(SPD3.dist(y[i], x[i]) - expected) < tol
        for t in (0.3, 1.25):   # inside the segment and beyond it (Aitken)
            exact = reference.spd_geodesic(x[i], y[i], t)
            ours = SPD3.geodesic(x[i], y[i], t)
            tol = 16 * EPS * max(kappa, np.linalg.cond(exact)) * max(1.0, expected)
            assert reference.spd_distance(ours, exact) < tol


def test_spd_distance_is_symmetric_and_finite_up_to_the_bound(rng):
    """The failure of the issue: at condition 1e9 to 1e12, dist(x, y) = 28.7 but dist(y, x) = nan.
    Up to the bound 1e8, 40 random pairs give finite, symmetric distances and geodesics."""
    kappa = mf.tolerances.SPD_CONDITION
    x, y = spd_with_condition(rng, kappa, 40), spd_with_condition(rng, kappa, 40)
    forward, backward = SPD3.dist(x, y), SPD3.dist(y, x)
    assert np.all(np.isfinite(forward)) and np.all(np.isfinite(backward))
    assert np.abs(forward - backward).max() < 16 * EPS * kappa * forward.max()
    assert np.all(np.isfinite(SPD3.geodesic(x, y, 0.5)))


def test_spd_exp_of_log_at_the_bound(rng):
    """exp(x, log(x, y)) returns y about as well as the 40-digit exp of the 40-digit log does once
    that log is rounded to float64: a tangent vector of size d at x of condition κ is itself only
    known to about eps · κ · d, which exp amplifies; ours is within a factor 16 of that floor."""
    kappa = mf.tolerances.SPD_CONDITION
    x, y = spd_with_condition(rng, kappa, 4), spd_with_condition(rng, kappa, 4)
    ours = max(SPD3.dist(SPD3.exp(x[i], SPD3.log(x[i], y[i])), y[i]) for i in range(4))
    floor = max(SPD3.dist(reference.spd_exp(x[i], reference.spd_log(x[i], y[i])), y[i]) for i in range(4))
    assert ours < 16 * floor + 1e-12


def test_spd_determinant_interpolates_geometrically(rng):
    """det γ(t) = det(x)^{1−t} det(y)^t along the affine-invariant geodesic."""
    x, y = SPD3.random(rng, 10), SPD3.random(rng, 10)
    t = np.linspace(-0.5, 1.5, 9)[:, None]
    curve = SPD3.geodesic(x[None], y[None], t)
    expected = (1 - t) * np.linalg.slogdet(x)[1] + t * np.linalg.slogdet(y)[1]
    assert np.abs(np.linalg.slogdet(curve)[1] - expected).max() < 1e-12


def test_spd_maps_refuse_matrices_that_are_not_positive_definite():
    """Raw calls (no check) get a ManifoldError, not numpy's LinAlgError."""
    bad = np.diag([1.0, -1.0, 1.0])
    for call in (lambda: SPD3.geodesic(np.eye(3), bad, 0.5), lambda: SPD3.dist(bad, np.eye(3)),
                 lambda: SPD3.log(np.eye(3), bad), lambda: SPD3.exp(bad, np.eye(3))):
        with raises(r"not numerically positive definite"):
            call()


def test_aitken_overflow_on_spd_names_the_level_and_parameter(rng):
    """Degree 6, uniform knots: level parameters reach ±6 and the matrices leave float64."""
    controls = SPD3.random(rng, 7)
    with raises(r"Aitken's algorithm .* failed at level \d of 6 of the de Casteljau triangle at "
                r"t = [\d.e+-]+ \(Φ's parameter [\d.e+-]+\): geodesic\(x, y\)"):
        mf.aitken(SPD3.geodesic, controls, np.linspace(0, 1, 50))


def test_overflow_without_an_exception_is_reported(rng):
    """R+ under Aitken extrapolation overflows to inf (no exception inside Φ): the level and t
    are still named."""
    rplus = mf.PositiveReals()
    with raises(r"at level \d of 3 .* at t = .*not representable in float64"):
        mf.aitken(rplus.geodesic, [1e-300, 1e300, 1e-300, 1e300], np.linspace(0, 1, 7),
                  [0.0, 0.001, 0.002, 1.0])


# -- flat spaces at the ends of float64 ----------------------------------------------------------
def test_positive_reals_across_the_whole_float_range():
    """1e-300 and 1e300 (y / x overflows): x^{1−t} y^t = 10^{600 t − 300}, and the distance
    600 ln 10, to rounding of the logarithms (relative eps · |log x| ≈ 1.6e-13)."""
    rplus = mf.PositiveReals()
    t = np.linspace(0, 1, 11)
    curve = mf.bezier(rplus.geodesic, [1e-300, 1e300], t)
    assert relative_error(np.log10(curve), 600 * t - 300) < 1e-13
    assert curve[0] == 1e-300 and curve[-1] == 1e300
    assert abs(rplus.dist(1e-300, 1e300) - 600 * np.log(10)) < 1e-12
    assert relative_error(rplus.log(1e-300, 1e300), 1e-300 * 600 * np.log(10)) < 1e-13
    assert relative_error(rplus.exp(1e-300, rplus.log(1e-300, 1e300)), 1e300) < 1e-12


def test_euclidean_bezier_at_the_largest_doubles():
    """Controls ±1e308 (y − x overflows): the Bézier curve is 1e308 · Σ B_i(t) c_i."""
    r3 = mf.Euclidean(3)
    signs = np.array([[1.0, -1.0, 1.0], [-1.0, -1.0, 1.0], [1.0, 1.0, -1.0], [-1.0, 1.0, 1.0]])
    t = np.linspace(0, 1, 17)
    curve = mf.bezier(r3.geodesic, 1e308 * signs, t)
    assert np.all(np.isfinite(curve))
    assert relative_error(curve / 1e308, mf.bernstein_basis(3, t) @ signs) < 1e-14
    assert abs(r3.dist(np.full(3, 1e200), np.zeros(3)) / (1e200 * np.sqrt(3)) - 1) < 1e-15


# -- input that is not what it should be ---------------------------------------------------------
@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_complex_input_is_refused_on_every_space(case, rng):
    controls = case.controls(rng, 3)
    with raises(r"control points: complex numbers .* are not coordinates of a real manifold"):
        mf.bezier(case.phi, controls + 0j, [0.5])
    assert np.all(case.space.contains(controls + 0j))          # imaginary parts 0: still points
    assert not np.any(case.space.contains(controls + 1e-3j))


def test_complex_parameters_are_refused():
    with raises(r"t: complex numbers"):
        mf.bezier(S2.geodesic, S2.from_directions([[1, 0, 0], [0, 1, 0]]), [0.5 + 0j])


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_an_empty_batch_of_curves_gives_an_empty_result(case, rng):
    controls = case.controls(rng, 4)[None][:0]                # (0, 4, *S)
    assert mf.bezier(case.phi, controls, np.linspace(0, 1, 5)).shape == (0, 5) + case.space.point_shape
    assert mf.polygon(case.phi, controls, 3).shape == (0, 3, 3) + case.space.point_shape
    left, _ = mf.subdivide(case.phi, controls)
    assert left.shape == controls.shape


def test_product_with_empty_or_misshapen_arrays():
    product = mf.Product(mf.Euclidean(3), mf.Sphere(2))
    with raises(r"control points: need at least two control points .* got shape \(0, 6\)"):
        mf.bezier(product.geodesic, np.zeros((0, 6)), [0.5])
    with raises(r"points: shape \(0,\) does not end with \(6,\)"):
        product.split(np.zeros(0))
    with raises(r"factor 1: shape \(2,\) does not end with \(3,\)"):
        product.join([np.zeros(3), np.zeros(2)])
    assert product.split(np.zeros((0, 6)))[1].shape == (0, 3)


@pytest.mark.parametrize("depth, message", [(np.nan, "expected a whole number, got nan"),
                                            ("3", "expected a whole number, got '3'"),
                                            (2.5, "expected a whole number, got 2.5"),
                                            (True, "expected a whole number, got True"),
                                            (-1, "must be between 0 and 24, got -1"),
                                            (25, "must be between 0 and 24, got 25")])
def test_subdivision_depth_must_be_a_whole_number_in_range(depth, message):
    controls = S2.from_directions([[1, 0, 0], [1, 1, 0], [0, 1, 1]])
    with raises("depth: " + message):
        mf.trace_by_subdivision(S2.geodesic, controls, depth)
    assert mf.trace_by_subdivision(S2.geodesic, controls, 3.0).shape == (9, 3)   # 3.0 is 3


@pytest.mark.parametrize("samples", [-3, 1, np.nan, "x"])
def test_polygon_and_composite_samples(samples):
    controls = S2.from_directions([[1, 0, 0], [1, 1, 0], [0, 1, 1]])
    with raises(r"samples: "):
        mf.polygon(S2.geodesic, controls, samples)
    with raises(r"samples: "):
        mf.composite(S2.geodesic, np.stack([controls, controls[::-1]]), samples)


@pytest.mark.parametrize("make", [lambda: mf.Sphere(-1), lambda: mf.Sphere(0), lambda: mf.Sphere(2.5),
                                  lambda: mf.Euclidean(0), lambda: mf.SPD(0), lambda: mf.SPD("3"),
                                  lambda: mf.InvertibleMatrices(-2), lambda: mf.RigidMotions("affine")])
def test_spaces_of_no_dimension_are_refused(make):
    with raises(r"dimension|size|metric"):
        make()


# -- Aitken's knots ------------------------------------------------------------------------------
def test_aitken_refuses_knots_closer_than_the_spacing_bound():
    controls = S2.from_directions([[1, 0, 0], [1, 1, 0], [0, 1, 1]])
    with raises(r"knots: knots\[0\] = 0 and knots\[1\] = 1e-300 are 1e-300 apart, under 1e-09 of the span 1"):
        mf.aitken(S2.geodesic, controls, [0.5], [0.0, 1e-300, 1.0])


def test_aitken_with_close_knots_stays_on_the_sphere():
    """Knots 1e-6 of the span apart: level parameters reach 1e6, and the extrapolated geodesic
    still returns unit vectors (the two slerp weights would lose their balance there)."""
    controls = S2.from_directions([[1, 0, 0], [1, 1, 0], [0, 1, 1]])
    curve = mf.aitken(S2.geodesic, controls, np.linspace(0, 1, 21), [0.0, 1e-6, 1.0])
    assert np.abs(np.linalg.norm(curve, axis=-1) - 1).max() < 1e-12
    assert relative_error(curve[[0, -1]], controls[[0, -1]]) < 1e-12


def test_sphere_segment_beyond_its_ends_is_the_extended_great_circle(rng):
    """Φ_t for t outside [0, 1] is cos(tφ) x + sin(tφ) u (u the unit tangent towards y)."""
    x, y = S2.random(rng, 20), S2.random(rng, 20)
    t = rng.choice([-1e6, -3.0, 1.5, 40.0, 1e6], 20)
    phi = np.arccos(np.clip(np.sum(x * y, axis=1), -1, 1))
    u = y - np.sum(x * y, axis=1)[:, None] * x
    u /= np.linalg.norm(u, axis=1)[:, None]
    expected = np.cos(t * phi)[:, None] * x + np.sin(t * phi)[:, None] * u
    # t φ is known to eps · |t| radians: the comparison is at that scale
    assert np.abs(S2.geodesic(x, y, t) - expected).max() < 1e-14 * np.abs(t).max() + 1e-14
    assert np.abs(np.linalg.norm(S2.geodesic(x, y, t), axis=1) - 1).max() < 1e-15


# -- SO(3) and SE(3) closed forms ----------------------------------------------------------------
ANGLES = np.concatenate([np.geomspace(1e-8, 3.14, 120), [1.17e-4, 1e-3, 1e-2, 0.999999, 1.0, 1.000001]])


@pytest.mark.parametrize("name", ["sin_over", "one_minus_cos_over_square", "minus_sin_over_cube",
                                  "inverse_jacobian_coefficient"])
def test_rotation_coefficients_against_40_digits(name):
    """Relative error of a few ulps at every angle, at and across the series switch. The closed
    forms used from 1 rad cancel at most a factor 12 (1 − 0.5 cot 0.5 = 0.085); the old switch at
    1e-4 gave a relative error of 4.35 at 1.17e-4 for inverse_jacobian_coefficient."""
    ours = getattr(mf.linalg, name)(ANGLES)
    expected = np.array([reference.coefficient(name, a) for a in ANGLES])
    assert np.max(np.abs(ours - expected) / np.abs(expected)) < 40 * EPS


def test_se3_log_translation_just_above_the_old_series_switch(rng):
    """log's translation H⁻¹ b against a solve with H built from the 40-digit coefficients, at
    rotation angles 1e-8 … π: relative to |b|, a few eps (the issue measured 5e-9 near 1e-4)."""
    worst = 0.0
    for angle in np.concatenate([np.geomspace(1e-8, 3.1, 40), [1.17e-4, 2e-4, 1e-3]]):
        axis = rng.normal(size=3)
        h = hat(angle * axis / np.linalg.norm(axis))
        b = 10 * rng.normal(size=3)
        x = np.eye(4)
        x[:3, :3], x[:3, 3] = so3_exp(h), b
        v = SE3.log(np.eye(4), x)
        w = v[:3, :3]
        theta = np.linalg.norm(vee(w))
        big_h = (np.eye(3) + reference.coefficient("one_minus_cos_over_square", theta) * w
                 + reference.coefficient("minus_sin_over_cube", theta) * (w @ w))
        worst = max(worst, np.abs(v[:3, 3] - np.linalg.solve(big_h, b)).max() / np.linalg.norm(b))
    assert worst < 20 * EPS


@pytest.mark.parametrize("delta", [1e-2, 1e-4, 1e-5, 3e-6, 1.5e-6])
def test_cayley_log_near_a_half_turn(delta, rng):
    """At angle π − δ, Cayley's log −2 (I − z)(I + z)⁻¹ has a relative error of about eps / δ
    (I + z has singular values 2, δ, δ); the closed form 4 vee(z) / (1 + tr z) had eps / δ²."""
    for _ in range(5):
        axis = rng.normal(size=3)
        z = so3_exp(hat((np.pi - delta) * axis / np.linalg.norm(axis)))
        expected = vee(reference.cayley_log(z))
        ours = vee(SO3.cayley_log(np.eye(3), z))
        assert np.linalg.norm(ours - expected) / np.linalg.norm(expected) < 8 * EPS / delta
        # the Cayley segment's midpoint: a rotation by 2 arctan(tan((π − δ)/2) / 2) about the axis
        mid = SO3.cayley(np.eye(3), z, 0.5)
        angle = 2 * np.arctan(0.5 * reference.half_angle_tangent(np.pi - delta) / 2)
        assert relative_error(mid, so3_exp(hat(angle * axis / np.linalg.norm(axis)))) < 8 * EPS / delta


# -- invertible matrices: Example 4 by a solve, and a scale-free invertibility test ------------
def _with_condition(rng, kappa, count, n=3):
    u, _ = np.linalg.qr(rng.normal(size=(count, n, n)))
    v, _ = np.linalg.qr(rng.normal(size=(count, n, n)))
    return (u * np.geomspace(1.0, 1.0 / kappa, n)[None, None, :]) @ v


@pytest.mark.parametrize("kappa", [1e2, 1e5, 1e7])
def test_rational_segment_against_40_digits(kappa, rng):
    """x ((1 − t) y + t x)⁻¹ y with an LU solve: relative error a few eps · κ(m); the adjugate
    gave about eps · κ² (1.2e-8 at κ = 7.7e4)."""
    gl = mf.InvertibleMatrices(3)
    x = _with_condition(rng, kappa, 4)
    y = x + 1e-2 * rng.normal(size=x.shape) * np.abs(x).max(axis=(1, 2))[:, None, None]
    for i in range(4):
        kappa_m = np.linalg.cond(0.6 * y[i] + 0.4 * x[i])
        expected = reference.rational(x[i], y[i], 0.4)
        assert relative_error(gl.rational(x[i], y[i], 0.4), expected) < 8 * EPS * kappa_m


def test_invertibility_is_scale_free(rng):
    """diag(1, 5e-4, 5e-4, 5e-4, 5e-4) has condition 2e3: invertible (det / max|entry|⁵ = 6e-14
    called it singular); 1e-10 · I is as invertible as I; a rank-deficient matrix is not."""
    gl5 = mf.InvertibleMatrices(5)
    assert gl5.contains(np.diag([1.0, 5e-4, 5e-4, 5e-4, 5e-4]))
    assert gl5.contains(1e-10 * np.eye(5))
    assert not gl5.contains(np.diag([1.0, 1.0, 1.0, 1.0, 1e-14]))
    spd5 = mf.SPD(5)
    x, y = spd5.random(rng, 250), spd5.random(rng, 250)
    curve = mf.bezier(gl5.rational, np.stack([x, y], axis=1), np.linspace(0, 1, 5))
    assert np.all(spd5.contains(curve, 1e-9))


# -- SE(3) distances -----------------------------------------------------------------------------
def test_screw_length_is_not_a_metric_but_the_product_distance_is(rng):
    """|log(x⁻¹ y)| breaks the triangle inequality on some random triples (the issue found 126 of
    4000); SO(3) × R³'s sqrt(θ² + |Δb|²) never does."""
    x, y, z = (SE3.random(rng, 4000) for _ in range(3))
    screw = SE3.dist
    assert np.sum(screw(x, z) > screw(x, y) + screw(y, z) + 1e-9) >= 5
    product = mf.RigidMotions("product").dist
    assert np.all(product(x, z) <= product(x, y) + product(y, z) + 1e-12)
    expected = np.sqrt(SO3.dist(x[:, :3, :3], y[:, :3, :3]) ** 2 + np.sum((x[:, :3, 3] - y[:, :3, 3]) ** 2, axis=1))
    assert relative_error(product(x, y), expected) < 1e-14


# -- subdivision on curved spaces ----------------------------------------------------------------
def test_splitting_is_exact_only_in_flat_space(rng):
    """In R³ the two halves of a split are the curve's two halves. On S² they are not: they are off
    by an amount that grows with the cube of the control points' spread (8× per doubling), up to
    about 2e-4 of the radius for control points about 0.15 rad from their centre (the README's
    figures)."""
    t = np.linspace(0, 1, 101)
    r3 = mf.Euclidean(3)
    c = rng.normal(size=(4, 3))
    left, right = mf.subdivide(r3.geodesic, c, 0.5)
    assert relative_error(mf.bezier(r3.geodesic, left, t), mf.bezier(r3.geodesic, c, t / 2)) < 1e-14
    assert relative_error(mf.bezier(r3.geodesic, right, t), mf.bezier(r3.geodesic, c, 0.5 + t / 2)) < 1e-14

    def gap(c):
        left, right = mf.subdivide(S2.geodesic, c, 0.5)
        return max(S2.dist(mf.bezier(S2.geodesic, left, t), mf.bezier(S2.geodesic, c, t / 2)).max(),
                   S2.dist(mf.bezier(S2.geodesic, right, t), mf.bezier(S2.geodesic, c, 0.5 + t / 2)).max())

    worst = 0.0
    for _ in range(10):
        base = np.broadcast_to(S2.random(rng), (4, 3))
        v = S2.random_tangent(rng, base, 1.0)
        small, large = gap(S2.exp(base, 0.05 * v)), gap(S2.exp(base, 0.1 * v))
        assert small > 1e-9 and 7 < large / small < 9
        worst = max(worst, large)
    assert worst < 5e-4
