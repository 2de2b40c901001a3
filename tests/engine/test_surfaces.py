"""Canal, ruled and developable surfaces (Examples 20 and 21)."""

from math import comb

import numpy as np
import pytest

import manifolds as mf
from manifolds import surfaces
from manifolds.linalg import hat, so3_exp


@pytest.fixture
def rng():
    return np.random.default_rng(2021)


def spine(rng, k=5):
    return np.cumsum(rng.normal(size=(k, 3)) + [1.0, 0, 0], axis=0)


def test_canal_circles_have_the_right_radius_in_the_right_plane(rng):
    controls = surfaces.canal_controls(spine(rng), rng.uniform(0.2, 0.6, 5))
    vertices, curve, frames = surfaces.canal_surface(controls, samples=40, sides=24)
    centres, radii, normals = surfaces.CANAL.split(curve)
    offsets = vertices - centres[:, None, :]
    assert np.abs(np.linalg.norm(offsets, axis=2) - radii[:, None]).max() < 1e-12
    assert np.abs(np.einsum("tsi,ti->ts", offsets, normals)).max() < 1e-12
    assert vertices.shape == (40, 24, 3)


def test_circle_frame_is_transported_without_twist(rng):
    """Each frame is the previous one turned by the smallest rotation between the normals
    (Rodrigues about n_j × n_{j+1}, an independent form): continuous, and no jump."""
    controls = surfaces.canal_controls(spine(rng), 0.3)
    _, curve, u = surfaces.canal_surface(controls, samples=60, sides=8)
    normals = surfaces.CANAL.split(curve)[2]
    for j in range(len(u) - 1):
        axis = np.cross(normals[j], normals[j + 1])
        angle = np.arctan2(np.linalg.norm(axis), normals[j] @ normals[j + 1])
        turn = so3_exp(hat(axis / np.linalg.norm(axis) * angle)) if angle > 0 else np.eye(3)
        assert np.abs(turn @ u[j] - u[j + 1]).max() < 1e-9
        assert np.arccos(np.clip(u[j] @ u[j + 1], -1, 1)) <= angle + 1e-9


def test_ruling_lines_are_straight(rng):
    controls = surfaces.RULED.join([spine(rng, 4), mf.Sphere(2).random(rng, 4)])
    vertices, _ = surfaces.ruled_surface(controls, samples=30, s_range=(-0.5, 2.0), rulings=7)
    direction = vertices[:, -1] - vertices[:, 0]
    for k in range(1, 6):
        assert np.abs(np.cross(vertices[:, k] - vertices[:, 0], direction)).max() < 1e-12


def bezier_derivatives(points, t):
    """m′ and m″ of the Euclidean Bézier curve in closed form (Bernstein derivatives)."""
    n = len(points) - 1
    first = n * np.diff(points, axis=0)
    second = n * (n - 1) * np.diff(points, 2, axis=0)
    basis = mf.bernstein_basis
    return basis(n - 1, t) @ first, basis(n - 2, t) @ second


def test_tangent_developable_has_zero_gaussian_curvature(rng):
    """K = −det(m′, v, v′)² / (EG − F²)² with the rulings the builder made and exact m′, v′."""
    points = spine(rng, 5)
    t = np.linspace(0, 1, 101)
    vertices, v = surfaces.tangent_developable(points, samples=101, rulings=3)
    m_t, m_tt = bezier_derivatives(points, t)
    speed = np.linalg.norm(m_t, axis=1, keepdims=True)
    v_t = (m_tt - np.sum(m_tt * v, axis=1, keepdims=True) * v) / speed
    assert np.abs(vertices[:, 0] - mf.bezier(mf.Euclidean(3).geodesic, points, t)).max() < 1e-13
    for s in (0.1, 0.5, 1.0):
        assert np.abs(surfaces.ruled_gaussian_curvature(m_t, v, v_t, s)).max() < 1e-6
    twisted = v + 0.3 * np.cross(v, [0.0, 0.0, 1.0])
    twisted /= np.linalg.norm(twisted, axis=1, keepdims=True)
    assert np.abs(surfaces.ruled_gaussian_curvature(m_t, twisted, np.gradient(twisted, t, axis=0), 0.5)).max() > 1e-3


def test_developability_read_out(rng):
    """0 for a ruled surface with parallel rulings (a general cylinder), clearly not for one whose
    rulings turn about the spine."""
    m = spine(rng, 4)
    parallel = surfaces.RULED.join([m, np.tile([0.0, 0.0, 1.0], (4, 1))])
    assert surfaces.developability(parallel) < 1e-9
    turning = surfaces.RULED.join([m, mf.Sphere(2).random(rng, 4)])
    assert surfaces.developability(turning) > 1e-2
    assert surfaces.tangent_developability(m) < 1e-5


def test_euclidean_ruled_surface_is_the_classical_bezier_one(rng):
    """With R³ × R³ and linear segments the sweep is Σ B_i(t) (m_i + s v_i)."""
    flat = mf.Product(mf.Euclidean(3), mf.Euclidean(3))
    m, v = spine(rng, 4), rng.normal(size=(4, 3))
    vertices, _ = surfaces.ruled_surface(flat.join([m, v]), samples=11, s_range=(-1, 1), rulings=3,
                                         phi=flat.geodesic)
    t = np.linspace(0, 1, 11)
    for a, s in enumerate((-1.0, 0.0, 1.0)):
        classical = sum(comb(3, i) * t[:, None] ** i * (1 - t[:, None]) ** (3 - i) * (m[i] + s * v[i])
                        for i in range(4))
        assert np.abs(vertices[:, a] - classical).max() < 1e-13


def test_bad_canal_input_is_named():
    with pytest.raises(mf.ManifoldError, match=r"radii\[1\]: a canal surface needs radii > 0"):
        surfaces.canal_controls([[0, 0, 0], [1, 0, 0]], [0.5, 0.0])
    with pytest.raises(mf.ManifoldError, match=r"radii\[0\]: a canal surface needs radii > 0"):
        surfaces.canal_controls([[0, 0, 0], [1, 0, 0]], -1.0)
    with pytest.raises(mf.ManifoldError, match=r"spine tangents \(repeated spine points\)"):
        surfaces.canal_controls([[0, 0, 0], [0, 0, 0]], 1.0)
    with pytest.raises(mf.ManifoldError, match="need at least two control points"):
        surfaces.canal_surface(surfaces.canal_controls([[0, 0, 0], [1, 0, 0]], 1.0)[:1])


def test_grid_faces_and_uvs():
    faces = surfaces.grid_faces(3, 4, closed_columns=True)
    assert faces.shape == (8, 4) and faces.max() == 11
    assert [0, 4] == sorted(set(faces[3]) & {0, 4})      # the seam joins column 3 to column 0
    uvs = surfaces.grid_uvs(3, 4, closed_columns=True)
    assert uvs.shape == (8, 4, 2) and uvs.min() == 0 and uvs.max() == 1
    open_faces = surfaces.grid_faces(2, 3)
    assert open_faces.tolist() == [[0, 1, 4, 3], [1, 2, 5, 4]]


def test_tube_along_an_evaluated_curve(rng):
    """A spine from another curve tool: circles of the radius in the polyline's normal planes."""
    s2 = mf.Sphere(2)
    points = mf.bezier(s2.geodesic, s2.project(s2.random(rng, 4) * [1, 1, 0.2]), np.linspace(0, 1, 50))
    vertices = surfaces.canal_along(points, 0.05, sides=10)
    tangents = surfaces.spine_tangents(points)
    offsets = vertices - points[:, None, :]
    assert np.abs(np.linalg.norm(offsets, axis=2) - 0.05).max() < 1e-12
    assert np.abs(np.einsum("tsi,ti->ts", offsets, tangents)).max() < 1e-12
    with pytest.raises(mf.ManifoldError, match=r"radius\[0\]: a canal surface needs radii > 0"):
        surfaces.canal_along(points, 0.0)


def test_rulings_along_the_curve_are_an_error_where_developability_is_asked():
    m = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    along = surfaces.RULED.join([m, np.tile([1.0, 0, 0], (4, 1))])
    with pytest.raises(mf.ManifoldError, match=r"rulings at t\[0\]: v is parallel to the curve's tangent"):
        surfaces.developability(along)
