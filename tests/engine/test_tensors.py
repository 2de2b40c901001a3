"""Diffusion tensors as ellipsoids (issue 22 §2, Fig. 3, Examples 4 and 18): tensors from object
transforms and back to ellipsoids, fractional anisotropy, curves of tensors that stay positive
definite, whose determinants follow the geodesic's geometric interpolation (Example 18) and whose
inverses follow the Euclidean curve of the inverses (Example 4's harmonic mean), and tensor
fields read from .npy files."""

import numpy as np
import pytest

import manifolds as mf
from manifolds import tensors as tn

SPD3 = mf.SPD(3)


def raises(pattern):
    return pytest.raises(mf.ManifoldError, match=pattern)


@pytest.fixture
def rng():
    return np.random.default_rng(1896)


def anisotropic(rng, count, spread=2.0):
    """Tensors R diag(exp(spread · normal)) Rᵀ: condition numbers up to about e^{4 spread}."""
    rotations = mf.Rotations().random(rng, count)
    values = np.exp(spread * rng.normal(size=(count, 3)))
    return (rotations * values[:, None, :]) @ np.swapaxes(rotations, 1, 2), rotations, values


def test_object_transforms_give_their_tensors_and_back(rng):
    tensors, rotations, values = anisotropic(rng, 50, 0.5)
    maps = rotations * values[:, None, :]                          # R S, as matrix_world's 3×3 block
    assert np.abs(tn.tensors_of_maps(maps) - tensors).max() < 1e-12 * np.abs(tensors).max()
    back = tn.ellipsoid_maps(tensors)
    assert np.all(np.linalg.det(back) > 0)
    assert np.abs(back @ np.swapaxes(back, 1, 2) - tensors @ tensors).max() < 1e-11 * np.abs(tensors).max() ** 2
    with raises(r"ellipsoid transforms\[1\]: a scale of 0 along some axis"):
        tn.tensors_of_maps(np.stack([np.eye(3), np.diag([1.0, 1.0, 0.0])]))


def test_fractional_anisotropy_is_the_textbook_formula(rng):
    tensors, _, values = anisotropic(rng, 200)
    l1, l2, l3 = values.T
    textbook = np.sqrt(0.5) * np.sqrt((l1 - l2) ** 2 + (l2 - l3) ** 2 + (l3 - l1) ** 2) / np.linalg.norm(values, axis=1)
    assert np.abs(tn.fractional_anisotropy(tensors) - textbook).max() < 1e-12
    assert tn.fractional_anisotropy(2.5 * np.eye(3)) < 1e-15
    assert tn.fractional_anisotropy(np.diag([1.0, 1e-6, 1e-6])) == pytest.approx(1.0, abs=2e-6)


@pytest.mark.parametrize("segment", tn.SEGMENTS)
def test_curves_of_tensors_stay_positive_definite(segment, rng):
    controls, _, _ = anisotropic(rng, 5, 1.5)                      # condition numbers up to about 1e4
    curve, centres = tn.tensor_curve(controls, rng.normal(size=(5, 3)), 101, segment)
    assert np.abs(curve - np.swapaxes(curve, 1, 2)).max() == 0
    assert np.all(np.linalg.eigvalsh(curve)[:, 0] > 0)
    assert np.abs(curve[[0, -1]] - controls[[0, -1]]).max() < 1e-10 * np.abs(controls).max()
    assert centres.shape == (101, 3)


def test_determinants_follow_the_geodesic_geometrically(rng):
    """det is a homomorphism to R+ taking the affine-invariant geodesic to the geometric mean
    det(x)^{1−t} det(y)^t, so every de Casteljau level is linear in log det: log det p(t) is the
    Bézier (or Lagrange) curve of the log dets of the control tensors."""
    controls, _, _ = anisotropic(rng, 6, 1.0)
    log_dets = np.log(np.linalg.det(controls))
    t = np.linspace(0, 1, 41)
    curve, _ = tn.tensor_curve(controls, np.zeros((6, 3)), 41, "GEODESIC", "BEZIER")
    assert np.abs(np.log(np.linalg.det(curve)) - mf.bernstein_basis(5, t) @ log_dets).max() < 1e-11
    # Aitken extrapolates each level beyond its segment: fewer, closer tensors keep it inside SPD(3)
    near, _, _ = anisotropic(rng, 4, 0.4)
    through, _ = tn.tensor_curve(near, np.zeros((4, 3)), 31, "GEODESIC", "INTERPOLATE")
    lagrange = mf.lagrange_basis(np.linspace(0, 1, 4), np.linspace(0, 1, 31)) @ np.log(np.linalg.det(near))
    assert np.abs(np.log(np.linalg.det(through)) - lagrange).max() < 1e-9
    assert np.abs(through[::10] - near).max() < 1e-9 * np.abs(near).max()


def test_rational_curve_is_the_harmonic_one(rng):
    """Example 4's Φ_t = ((1 − t) x⁻¹ + t y⁻¹)⁻¹: the curve's inverse is the Euclidean Bézier curve
    of the control tensors' inverses, and its determinants do not follow the geodesic's."""
    controls, _, _ = anisotropic(rng, 4, 0.8)
    t = np.linspace(0, 1, 21)
    curve, _ = tn.tensor_curve(controls, np.zeros((4, 3)), 21, "RATIONAL")
    expected = mf.bernstein_basis(3, t) @ np.linalg.inv(controls).reshape(4, 9)
    assert np.abs(np.linalg.inv(curve).reshape(21, 9) - expected).max() < 1e-10 * np.abs(expected).max()
    geometric = mf.bernstein_basis(3, t) @ np.log(np.linalg.det(controls))
    assert np.abs(np.log(np.linalg.det(curve)) - geometric).max() > 1e-2


def test_tensor_fields_are_read_and_checked(tmp_path, rng):
    field, _, _ = anisotropic(rng, 12, 0.5)
    path = tmp_path / "field.npy"
    np.save(path, field)
    assert np.abs(tn.read_field(str(path)) - field).max() < 1e-15 * np.abs(field).max() + 1e-15
    assert np.array_equal(tn.chosen(field, [3, 0, 11]), field[[3, 0, 11]])
    with raises(r"tensor indices\[1\]: must lie in 0 … 11 \(got 12\)"):
        tn.chosen(field, [0, 12])
    with raises("choose two or more tensors"):
        tn.chosen(field, [4])
    broken = field.copy()
    broken[5] = -broken[5]
    np.save(tmp_path / "broken.npy", broken)
    with raises(r"tensor field .*broken.npy\[5\]"):
        tn.read_field(str(tmp_path / "broken.npy"))
    np.save(tmp_path / "flat.npy", field.reshape(12, 9))
    with raises(r"expected an N × 3 × 3 array of tensors, got shape \(12, 9\)"):
        tn.read_field(str(tmp_path / "flat.npy"))
    with raises("cannot be read as a .npy array"):
        tn.read_field(str(tmp_path / "missing.npy"))
    np.save(tmp_path / "objects.npy", np.array([{"a": 1}], dtype=object))
    with raises("cannot be read as a .npy array"):
        tn.read_field(str(tmp_path / "objects.npy"))


def test_tensor_curve_errors_name_the_input(rng):
    controls, _, _ = anisotropic(rng, 3, 0.5)
    with raises("segment: expected one of GEODESIC, RATIONAL"):
        tn.tensor_curve(controls, np.zeros((3, 3)), 5, "LOG_EUCLIDEAN")
    with raises("evaluation: expected one of"):
        tn.tensor_curve(controls, np.zeros((3, 3)), 5, "GEODESIC", "SUBDIVISION")
    with raises("need two or more"):
        tn.tensor_curve(controls, np.zeros((2, 3)), 5)
