"""Bad input gets a ManifoldError that names the input and the broken condition."""

import numpy as np
import pytest

import manifolds as mf
from cases import rotation_about

S2, SO3, SE3, SPD3 = mf.Sphere(2), mf.Rotations(), mf.RigidMotions(), mf.SPD(3)
T = np.linspace(0, 1, 5)
GOOD_S2 = S2.from_directions([[1, 0, 0], [1, 1, 0], [0, 1, 1]])


def raises(pattern):
    return pytest.raises(mf.ManifoldError, match=pattern)


def test_fewer_than_two_control_points():
    with raises(r"control points: need at least two control points"):
        mf.bezier(S2.geodesic, GOOD_S2[:1], T)
    with raises(r"control points: need at least two"):
        mf.bezier(S2.geodesic, GOOD_S2[0], T)


def test_wrong_point_shape():
    with raises(r"control points: shape \(3, 2\) does not end with \(3,\), the shape of a point of S\^2"):
        mf.bezier(S2.geodesic, np.ones((3, 2)), T)
    with raises(r"shape \(4, 3\) does not end with \(3, 3\).*SO\(3\)"):
        mf.bezier(SO3.geodesic, np.ones((4, 3)), T)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nan_and_inf(bad):
    points = GOOD_S2.copy()
    points[1, 2] = bad
    with raises(r"control points: contains NaN or inf \(first at index \(1, 2\)\)"):
        mf.bezier(S2.geodesic, points, T)
    with raises(r"t: contains NaN or inf"):
        mf.bezier(S2.geodesic, GOOD_S2, [0.0, bad])


def test_non_numeric_input():
    with raises(r"control points: not a numeric array"):
        mf.bezier(S2.geodesic, [["a", "b", "c"]] * 2, T)


def test_points_off_the_sphere():
    points = GOOD_S2 * np.array([[1.0], [1.1], [1.0]])
    with raises(r"control points\[1\]: must satisfy \|x\| = 1 \(tolerance 1e-06\) \(got 0\.1"):
        mf.bezier(S2.geodesic, points, T)


def test_points_within_tolerance_are_projected():
    points = GOOD_S2 * (1 + 1e-7)
    curve = mf.bezier(S2.geodesic, points, T)
    assert np.abs(np.linalg.norm(curve, axis=-1) - 1).max() < 1e-15


def test_antipodal_points_on_the_sphere():
    with raises(r"log\(x, y\).*antipodal points"):
        S2.log(np.array([0, 0, 1.0]), np.array([0, 0, -1.0]))
    with raises(r"geodesic\(x, y\).*antipodal points"):
        mf.bezier(S2.geodesic, [[0, 0, 1.0], [0, 0, -1.0]], T)


def test_tangent_projection_needs_points_within_ninety_degrees():
    with raises(r"Φ = tangent projection failed at level 1 of 1 .*: tangent projection\[0, 0\]: points 90° or more apart"):
        mf.bezier(S2.tangent_projection, [[1, 0, 0], [-0.6, 0.8, 0]], T)


def test_stereographic_projection_of_the_north_pole():
    with raises(r"stereographic projection\[0, 0\]: undefined at the north pole"):
        mf.bezier(S2.stereographic_segment, [[0, 0, 1.0], [1, 0, 0]], T)


def test_zero_direction():
    with raises(r"directions\[1\]: a zero vector has no direction"):
        S2.from_directions([[1, 0, 0], [0, 0, 0]])


def test_rotation_with_det_minus_one():
    points = np.stack([np.eye(3), np.diag([1.0, 1.0, -1.0])])
    with raises(r"control points\[1\]: must satisfy det x = \+1 \(det −1 is a reflection"):
        mf.bezier(SO3.geodesic, points, T)


def test_matrix_that_is_not_orthogonal():
    points = np.stack([np.eye(3), np.eye(3) * 1.01])
    with raises(r"control points\[1\]: must satisfy xᵀx = I \(orthogonal\)"):
        mf.bezier(SO3.geodesic, points, T)


def test_rotation_by_pi_has_no_unique_geodesic():
    with raises(r"log\(x, y\): rotation by π"):
        SO3.log(np.eye(3), rotation_about([0, 1, 0], np.pi))
    with raises(r"Cayley log\(x, y\).*rotation by π"):
        mf.bezier(SO3.cayley, np.stack([np.eye(3), rotation_about([0, 1, 0], np.pi)]), T)


def test_motion_with_a_wrong_last_row():
    x = np.eye(4)
    x[3, 0] = 0.5
    with raises(r"control points\[1\]: must satisfy last row = \(0, 0, 0, 1\)"):
        mf.bezier(SE3.geodesic, np.stack([np.eye(4), x]), T)


def test_se3_projection_with_non_positive_determinant():
    """Rotations far apart make the ambient Bézier's rotation block singular or a reflection."""
    def motion(q):
        m = np.eye(4)
        m[:3, :3] = q
        return m

    controls = np.stack([motion(np.eye(3)), motion(rotation_about([1, 0, 0], np.pi)),
                         motion(rotation_about([0, 1, 0], np.pi)), motion(np.eye(3))])
    with raises(r"ambient Bézier at t\[1\]: det of the rotation block must be > 0"):
        SE3.projected_bezier(controls, T)


def test_spd_not_symmetric():
    x = np.eye(3)
    x[0, 1] = 0.3
    with raises(r"control points\[1\]: must satisfy x = xᵀ \(symmetric\)"):
        mf.bezier(SPD3.geodesic, np.stack([np.eye(3), x]), T)


def test_spd_not_positive_definite():
    with raises(r"control points\[0\]: must satisfy all eigenvalues > 0 \(positive definite\)"):
        mf.bezier(SPD3.geodesic, np.stack([np.diag([1.0, 0.0, 2.0]), np.eye(3)]), T)
    with raises(r"control points\[1\]: must satisfy all eigenvalues > 0"):
        mf.bezier(SPD3.geodesic, np.stack([np.eye(3), np.diag([1.0, -1.0, 2.0])]), T)


def test_positive_reals_reject_zero_and_negative():
    with raises(r"control points\[1\]: must satisfy x > 0"):
        mf.bezier(mf.PositiveReals().geodesic, [1.0, -2.0], T)


def test_singular_matrix_for_rational_segment():
    gl = mf.InvertibleMatrices(2)
    with raises(r"control points\[1\]: must satisfy det x ≠ 0"):
        mf.bezier(gl.rational, np.stack([np.eye(2), np.zeros((2, 2))]), T)
    with raises(r"rational segment.*not in a convex subset"):
        mf.bezier(gl.rational, np.stack([np.eye(2), -np.eye(2)]), T)


def test_aitken_knots_not_strictly_increasing():
    with raises(r"knots: must be strictly increasing, but knots\[1\] = 0.5 >= knots\[2\] = 0.5"):
        mf.aitken(S2.geodesic, GOOD_S2, T * 0.0 + 0.5, [0.0, 0.5, 0.5])
    with raises(r"knots: expected 3 knots for 3 control points"):
        mf.aitken(S2.geodesic, GOOD_S2, T, [0.0, 1.0])


def test_parameters_outside_the_interval():
    with raises(r"t: parameters must lie in \[0, 1\], got range \[-0.1, 1\]"):
        mf.bezier(S2.geodesic, GOOD_S2, [-0.1, 1.0])
    with raises(r"t: parameters must lie in \[0, 2\]"):
        mf.aitken(S2.geodesic, GOOD_S2, [3.0], [0.0, 1.0, 2.0])


def test_segments_that_do_not_share_end_points():
    segments = np.stack([GOOD_S2, GOOD_S2])
    with raises(r"segments: segment 0 ends .* away from where segment 1 starts"):
        mf.composite(S2.geodesic, segments, 10)
    with raises(r"segments: a C¹ join needs degree ≥ 2"):
        mf.c1_segments(S2.geodesic, segments[:, :2])


def test_product_factor_errors_name_the_factor():
    product = mf.Product(mf.Euclidean(3), mf.PositiveReals(), mf.Sphere(2))
    point = product.join([np.zeros(3), 2.0, np.array([0, 0, 1.0])])
    bad = product.join([np.zeros(3), -1.0, np.array([0, 0, 1.0])])
    with raises(r"control points\[1\]: must satisfy factor 1 \(R\+\): x > 0"):
        mf.bezier(product.geodesic, np.stack([point, bad]), T)


def test_subdivision_depth_out_of_range():
    with raises(r"depth: must be between 0 and 24"):
        mf.trace_by_subdivision(S2.geodesic, GOOD_S2, 30)
