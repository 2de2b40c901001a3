"""Agreement with closed forms and independent implementations (scipy is a test-only dependency)."""

from math import comb

import numpy as np
import pytest

import manifolds as mf
from helpers import relative_error

scipy_linalg = pytest.importorskip("scipy.linalg")
spatial = pytest.importorskip("scipy.spatial.transform")


@pytest.fixture
def rng():
    return np.random.default_rng(1985)


def test_euclidean_de_casteljau_is_the_bernstein_form(rng):
    """Σ B_i(t) p_i to rounding, with the binomials computed here independently."""
    space = mf.Euclidean(3)
    t = np.linspace(0, 1, 101)
    for n in (1, 2, 3, 7, 12):
        controls = rng.normal(size=(n + 1, 3))
        expected = sum(comb(n, i) * t[:, None] ** i * (1 - t[:, None]) ** (n - i) * controls[i]
                       for i in range(n + 1))
        assert relative_error(mf.bezier(space.geodesic, controls, t), expected) < 1e-13


def test_sphere_segment_is_the_closed_form_slerp(rng):
    """Φ_t(x, y) = cos(tφ) x + sin(tφ) w, w the unit tangent towards y (an independent form)."""
    s2 = mf.Sphere(2)
    x, y = s2.random(rng, 50), s2.random(rng, 50)
    t = rng.uniform(0, 1, 50)
    phi = np.arccos(np.clip(np.sum(x * y, axis=1), -1, 1))
    w = y - np.sum(x * y, axis=1)[:, None] * x
    w /= np.linalg.norm(w, axis=1)[:, None]
    expected = np.cos(t * phi)[:, None] * x + np.sin(t * phi)[:, None] * w
    assert relative_error(s2.geodesic(x, y, t), expected) < 1e-12



def test_sphere_segment_is_accurate_for_nearly_equal_points(rng):
    """Below SMALL_ANGLE the series takes over: still unit length and at half the distance."""
    s2 = mf.Sphere(2)
    x = s2.random(rng, 20)
    y = s2.exp(x, s2.random_tangent(rng, x, 1e-7))
    mid = s2.geodesic(x, y, 0.5)
    assert np.abs(np.linalg.norm(mid, axis=1) - 1).max() < 1e-15
    assert np.abs(s2.dist(x, mid) / s2.dist(x, y) - 0.5).max() < 1e-8


def test_tangent_projection_segment_is_the_papers_formula(rng):
    """Φ̃_t(x, y) = (sqrt(1 − t² sin²φ) − t cos φ) x + t y (Example 15)."""
    s2 = mf.Sphere(2)
    x = s2.random(rng, 30)
    v = s2.random_tangent(rng, x)
    y = s2.exp(x, v * (rng.uniform(0, 1.5, 30) / np.linalg.norm(v, axis=1))[:, None])  # under 90°
    t = rng.uniform(0, 1, 30)
    cos = np.sum(x * y, axis=1)
    expected = (np.sqrt(1 - t ** 2 * (1 - cos ** 2)) - t * cos)[:, None] * x + t[:, None] * y
    assert relative_error(s2.tangent_projection(x, y, t), expected) < 1e-12


def test_so3_geodesic_matches_scipy_slerp(rng):
    so3 = mf.Rotations()
    x, y = so3.random(rng, 20), so3.random(rng, 20)
    t = np.linspace(0, 1, 11)
    for i in range(20):
        slerp = spatial.Slerp([0, 1], spatial.Rotation.from_matrix(np.stack([x[i], y[i]])))
        ours = so3.geodesic(np.broadcast_to(x[i], (11, 3, 3)), np.broadcast_to(y[i], (11, 3, 3)), t)
        assert relative_error(ours, slerp(t).as_matrix()) < 1e-12


def test_so3_exp_and_log_match_scipy_rotvec(rng):
    so3 = mf.Rotations()
    axis = rng.normal(size=(200, 3))
    axis /= np.linalg.norm(axis, axis=1)[:, None]
    angles = np.concatenate([rng.uniform(0, np.pi - 1e-3, 190), [0.0, 1e-9, 1e-5, 1e-3, 3.0, 3.1, 3.14, 3.141, 3.1415, 3.14159]])
    rotvec = axis * angles[:, None]
    expected = spatial.Rotation.from_rotvec(rotvec).as_matrix()
    ours = so3.exp(np.eye(3), mf.linalg.hat(rotvec))
    assert relative_error(ours, expected) < 1e-13
    assert relative_error(mf.linalg.vee(so3.log(np.eye(3), expected)), rotvec) < 1e-9


def test_spd_geodesic_matches_the_explicit_formula(rng):
    """x^{1/2} (x^{-1/2} y x^{-1/2})^t x^{1/2} with scipy's matrix square root and power."""
    spd = mf.SPD(3)
    x, y = spd.random(rng, 10), spd.random(rng, 10)
    for i in range(10):
        root = scipy_linalg.sqrtm(x[i]).real
        inv_root = np.linalg.inv(root)
        for t in (0.0, 0.3, 0.5, 1.0):
            expected = root @ scipy_linalg.fractional_matrix_power(inv_root @ y[i] @ inv_root, t).real @ root
            assert relative_error(spd.geodesic(x[i], y[i], t), expected) < 1e-10


def test_spd_exp_log_and_distance_match_scipy(rng):
    spd = mf.SPD(3)
    x, y = spd.random(rng, 10), spd.random(rng, 10)
    for i in range(10):
        root = scipy_linalg.sqrtm(x[i]).real
        inv_root = np.linalg.inv(root)
        log = root @ scipy_linalg.logm(inv_root @ y[i] @ inv_root).real @ root
        assert relative_error(spd.log(x[i], y[i]), log) < 1e-9
        assert relative_error(spd.exp(x[i], log), y[i]) < 1e-9
        dist = np.linalg.norm(scipy_linalg.logm(inv_root @ y[i] @ inv_root).real)
        assert abs(spd.dist(x[i], y[i]) - dist) < 1e-9 * max(1, dist)


def test_se3_exp_and_log_match_the_matrix_exponential(rng):
    """Example 16's closed forms against scipy's expm and logm of the 4×4 twist."""
    se3 = mf.RigidMotions()
    eye = np.eye(4)
    for _ in range(30):
        v = se3.random_tangent(rng, eye, rng.uniform(0.01, 2.5))
        expected = scipy_linalg.expm(v)
        assert relative_error(se3.exp(eye, v), expected) < 1e-12
        assert relative_error(se3.log(eye, expected), scipy_linalg.logm(expected).real) < 1e-9


def test_se3_projected_bezier_matches_polar_decomposition(rng):
    """Example 16: f_π(Σ B_i p_i), with scipy's polar decomposition as the closest rotation."""
    se3 = mf.RigidMotions()
    base = se3.random(rng)
    controls = se3.exp(base, se3.random_tangent(rng, np.broadcast_to(base, (4, 4, 4)), 0.5))
    t = np.linspace(0, 1, 25)
    ours = se3.projected_bezier(controls, t)
    for k, tk in enumerate(t):
        ambient = sum(comb(3, i) * tk ** i * (1 - tk) ** (3 - i) * controls[i] for i in range(4))
        rotation, _ = scipy_linalg.polar(ambient[:3, :3])
        assert relative_error(ours[k, :3, :3], rotation) < 1e-12
        assert relative_error(ours[k, :3, 3], ambient[:3, 3]) < 1e-12
    assert relative_error(ours[[0, -1]], controls[[0, -1]]) < 1e-12


def test_rational_basic_functions_are_harmonic_interpolation(rng):
    """Example 4: both forms equal ((1 − t) x⁻¹ + t y⁻¹)⁻¹, and keep SPD matrices SPD."""
    gl = mf.InvertibleMatrices(3)
    spd = mf.SPD(3)
    x, y = spd.random(rng, 20), spd.random(rng, 20)
    t = rng.uniform(0, 1, 20)
    harmonic = np.linalg.inv((1 - t)[:, None, None] * np.linalg.inv(x) + t[:, None, None] * np.linalg.inv(y))
    assert relative_error(gl.rational(x, y, t), harmonic) < 1e-10
    assert relative_error(gl.rational_symmetric(x, y, t), harmonic) < 1e-10
    curve = mf.bezier(gl.rational_symmetric, spd.random(rng, 4), np.linspace(0, 1, 50))
    assert np.all(spd.contains(curve, 1e-10))


def test_aitken_is_lagrange_interpolation_in_euclidean_space(rng):
    """With the linear Φ, Aitken's algorithm is Neville's scheme: the interpolating polynomial."""
    interpolate = pytest.importorskip("scipy.interpolate")
    knots = np.sort(rng.uniform(0, 1, 5))
    knots[0], knots[-1] = 0.0, 1.0
    controls = rng.normal(size=(5, 2))
    t = np.linspace(0, 1, 37)
    ours = mf.aitken(mf.Euclidean(2).geodesic, controls, t, knots)
    for axis in range(2):
        expected = interpolate.lagrange(knots, controls[:, axis])(t)
        assert relative_error(ours[:, axis], expected) < 1e-9
