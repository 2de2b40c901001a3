"""What the motion tools need from the engine (issue 22 §1): SE(3) with the screw and the
SO(3) × R³ geometry, Cayley's map for the rotation part (Example 17), the closest-point
projection (Example 16), interpolation through key poses, quaternion channels without flips, and
4×4 transforms split into motion and stretch. scipy is the independent oracle."""

import numpy as np
import pytest

import manifolds as mf
from cases import rotation_about
from helpers import derivative, relative_error
from manifolds.linalg import hat, so3_exp

spatial = pytest.importorskip("scipy.spatial.transform")
scipy_linalg = pytest.importorskip("scipy.linalg")

SO3, SE3, PRODUCT = mf.Rotations(), mf.RigidMotions(), mf.RigidMotions("product")


def raises(pattern):
    return pytest.raises(mf.ManifoldError, match=pattern)


@pytest.fixture
def rng():
    return np.random.default_rng(1617)


def near(space, rng, count, spread=0.6):
    base = np.broadcast_to(space.random(rng), (count,) + space.point_shape)
    return space.exp(base, space.random_tangent(rng, base, spread))


def rotation_block_is_a_rotation(x, tol=1e-12):
    q = x[..., :3, :3]
    return (np.abs(np.swapaxes(q, -1, -2) @ q - np.eye(3)).max() < tol
            and np.abs(np.linalg.det(q) - 1).max() < tol and np.abs(x[..., 3, :] - [0, 0, 0, 1]).max() == 0)


# -- the SO(3) × R³ product ------------------------------------------------------------------
def test_product_geodesic_is_slerp_and_a_straight_line(rng):
    x, y = PRODUCT.random(rng, 10), PRODUCT.random(rng, 10)
    t = np.linspace(0, 1, 9)
    for i in range(10):
        curve = PRODUCT.geodesic(np.broadcast_to(x[i], (9, 4, 4)), np.broadcast_to(y[i], (9, 4, 4)), t)
        slerp = spatial.Slerp([0, 1], spatial.Rotation.from_matrix(np.stack([x[i, :3, :3], y[i, :3, :3]])))
        assert relative_error(curve[:, :3, :3], slerp(t).as_matrix()) < 1e-12
        line = (1 - t)[:, None] * x[i, :3, 3] + t[:, None] * y[i, :3, 3]
        assert relative_error(curve[:, :3, 3], line) < 1e-14
        assert rotation_block_is_a_rotation(curve)


def test_screw_and_product_geodesics_differ_unless_rotation_and_translation_commute(rng):
    """The screw motion's origin moves on a helix; with a pure translation the two agree."""
    x, y = SE3.random(rng), SE3.random(rng)
    t = np.linspace(0, 1, 7)
    pair = np.broadcast_to(x, (7, 4, 4)), np.broadcast_to(y, (7, 4, 4))
    assert relative_error(SE3.geodesic(*pair, t), PRODUCT.geodesic(*pair, t)) > 1e-3
    shifted = x.copy()
    shifted[:3, 3] += rng.normal(size=3)
    pair = np.broadcast_to(x, (7, 4, 4)), np.broadcast_to(shifted, (7, 4, 4))
    assert relative_error(SE3.geodesic(*pair, t), PRODUCT.geodesic(*pair, t)) < 1e-13


# -- Cayley's map for the rotation part ----------------------------------------------------------
@pytest.mark.parametrize("space", [SE3, PRODUCT], ids=["screw", "product"])
def test_cayley_motion_is_the_papers_formula(space, rng):
    """Example 17: the rotation x_q (I + v/2)(I − v/2)⁻¹ with v = t · (−2)(I − z)(I + z)⁻¹, by
    scipy's inverse; the translation on the straight line; the rotation block stays in SO(3)."""
    x, y = near(space, rng, 2, 0.8)
    t = np.linspace(0, 1, 11)
    curve = space.cayley(np.broadcast_to(x, (11, 4, 4)), np.broadcast_to(y, (11, 4, 4)), t)
    z = x[:3, :3].T @ y[:3, :3]
    eye = np.eye(3)
    v = -2 * (eye - z) @ scipy_linalg.inv(eye + z)
    for k, tk in enumerate(t):
        rotation = x[:3, :3] @ (eye + tk * v / 2) @ scipy_linalg.inv(eye - tk * v / 2)
        assert relative_error(curve[k, :3, :3], rotation) < 1e-12
    assert relative_error(curve[:, :3, 3], (1 - t)[:, None] * x[:3, 3] + t[:, None] * y[:3, 3]) < 1e-14
    assert rotation_block_is_a_rotation(curve)
    assert relative_error(curve[:, :3, :3], SO3.cayley(np.broadcast_to(x[:3, :3], (11, 3, 3)),
                                                       np.broadcast_to(y[:3, :3], (11, 3, 3)), t)) < 1e-14


def test_cayley_motion_refuses_a_half_turn():
    y = np.eye(4)
    y[:3, :3] = rotation_about([0, 0, 1], np.pi)
    with raises(r"Cayley log\(x, y\).*rotation by π"):
        mf.bezier(PRODUCT.cayley, np.stack([np.eye(4), y]), [0.5])


# -- Example 16: the closest-point projection ------------------------------------------------------
def test_closest_rotation_is_the_polar_factor(rng):
    m = np.eye(3) + 0.4 * rng.normal(size=(20, 3, 3))
    m = m[np.linalg.det(m) > 0]
    ours = mf.closest_rotation(m)
    for i in range(len(m)):
        assert relative_error(ours[i], scipy_linalg.polar(m[i])[0]) < 1e-12


def test_closest_rotation_refuses_reflections_and_near_singular_blocks():
    with raises(r"matrix\[1\]: det must be > 0 for the closest-point projection"):
        mf.closest_rotation(np.stack([np.eye(3), np.diag([1.0, 1.0, -0.5])]))
    with raises(r"matrix: nearly singular \(condition number above 1e\+12\)"):
        mf.closest_rotation(np.diag([1.0, 1.0, 1e-14]))


@pytest.mark.parametrize("space", [SO3, SE3], ids=["SO(3)", "SE(3)"])
def test_projected_interpolant_passes_through_every_key_pose(space, rng):
    """f_π(Σ L_i(t) p_i) at key frames t_i (not uniform) returns p_i: Aitken's interpolation
    in the ambient space, projected. The interpolant overshoots between uneven keys, so poses far
    apart make its rotation block a reflection somewhere: refused, naming the parameter."""
    poses = near(space, rng, 5, 0.15)
    frames = np.array([1.0, 13.0, 20.0, 41.0, 60.0])
    t = np.concatenate([frames, np.linspace(1, 60, 40)])
    curve = space.projected_bezier(poses, t, knots=frames)
    assert relative_error(curve[:5], poses) < 1e-12
    block = curve[..., :3, :3] if space is SE3 else curve
    assert np.abs(np.swapaxes(block, -1, -2) @ block - np.eye(3)).max() < 1e-12
    assert np.abs(np.linalg.det(block) - 1).max() < 1e-12
    far = np.stack([np.eye(3), rotation_about([1, 0, 0], 2.5), rotation_about([0, 1, 0], 2.5), np.eye(3), np.eye(3)])
    if space is SE3:
        far = mf.rigid.assemble(far, rng.normal(size=(5, 3)))
    with raises(r"ambient interpolant at t\[\d+\]: det .*must be > 0"):
        space.projected_bezier(far, t, knots=frames)


def test_projected_bezier_of_rotations_matches_scipy(rng):
    controls = near(SO3, rng, 4, 0.5)
    t = np.linspace(0, 1, 13)
    ours = SO3.projected_bezier(controls, t)
    ambient = np.einsum("ti,ijk->tjk", mf.bernstein_basis(3, t), controls)
    for k in range(len(t)):
        assert relative_error(ours[k], scipy_linalg.polar(ambient[k])[0]) < 1e-12


# -- interpolation through key poses with every option -------------------------------------------
@pytest.mark.parametrize("phi", [SE3.geodesic, PRODUCT.geodesic, SE3.cayley, PRODUCT.cayley, SE3.projected_chord],
                         ids=["screw", "product", "Cayley (screw)", "Cayley (product)", "projected chord"])
def test_aitken_motions_hit_their_key_frames(phi, rng):
    """Keyed poses at their frames equal the control poses; rotations stay orthonormal, det +1."""
    poses = near(phi.space, rng, 5, 0.4)
    frames = np.array([0.0, 10.0, 24.0, 30.0, 48.0])
    curve = mf.aitken(phi, poses, np.arange(49.0), frames)
    assert relative_error(curve[frames.astype(int)], poses) < 1e-10
    assert rotation_block_is_a_rotation(curve, 1e-12)


@pytest.mark.parametrize("space", [SE3, PRODUCT], ids=["screw", "product"])
def test_c1_chain_of_motions_has_equal_velocities_at_its_joins(space, rng):
    """The splines module's C¹ chain through many key poses on either geometry (Theorem 8 c)."""
    poses = near(space, rng, 7, 0.5)
    segments = mf.splines.spline_segments(space, poses, "C1", degree=3)

    def piece(j):
        return lambda t: mf.bezier(space.geodesic, segments[j], t)

    for j in range(len(segments) - 1):
        assert relative_error(derivative(piece(j), 1.0), derivative(piece(j + 1), 0.0)) < 1e-6


# -- quaternions ---------------------------------------------------------------------------------
def test_quaternions_match_scipy_and_convert_back(rng):
    r = SO3.random(rng, 500)
    axes = rng.normal(size=(50, 3))
    near_half_turn = so3_exp(hat((np.pi - 1e-9) * axes / np.linalg.norm(axes, axis=1)[:, None]))  # w ≈ 5e-10
    r = np.concatenate([r, near_half_turn, np.eye(3)[None]])
    ours = mf.to_quaternions(r, continuous=False)
    theirs = spatial.Rotation.from_matrix(r).as_quat()[:, [3, 0, 1, 2]]       # scipy is (x, y, z, w)
    theirs *= np.where(theirs[:, :1] < 0, -1, 1)
    assert np.abs(ours - theirs).max() < 1e-13
    assert np.all(ours[:, 0] >= 0)
    assert np.abs(mf.from_quaternions(ours) - r).max() < 1e-14


def test_quaternion_keys_never_flip_along_a_curve(rng):
    """A motion turning 3 full times: w ≥ 0 flips sign between frames wherever the angle passes π
    (the non-vacuous part), the continuous keys never do and still give the same rotations."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angles = np.linspace(0, 6 * np.pi, 1000)[:, None]
    r = so3_exp(hat(angles * axis)) @ SO3.random(rng)
    batch = np.stack([r, r[::-1] @ SO3.random(rng)])                      # two curves at once
    keys = mf.to_quaternions(batch)
    assert np.all(np.sum(keys[:, 1:] * keys[:, :-1], axis=-1) > 0)
    assert np.abs(mf.from_quaternions(keys) - batch).max() < 1e-14
    flipping = mf.to_quaternions(batch, continuous=False)
    assert np.sum(np.sum(flipping[:, 1:] * flipping[:, :-1], axis=-1) < 0) >= 6


def test_location_and_quaternion_channels_round_trip(rng):
    poses = SE3.random(rng, (3, 20))
    location, quaternion = SE3.to_location_quaternion(poses)
    assert np.all(np.sum(quaternion[:, 1:] * quaternion[:, :-1], axis=-1) >= 0)
    assert relative_error(SE3.from_location_quaternion(location, 2.0 * quaternion), poses) < 1e-14
    with raises(r"quaternion\[0\]: a zero quaternion is no rotation"):
        SE3.from_location_quaternion(np.zeros((1, 3)), np.zeros((1, 4)))


# -- scene transforms ----------------------------------------------------------------------------
def test_split_affine_recovers_location_rotation_and_scale(rng):
    """Blender's matrix_world = T R S: the motion is T R and the stretch diag(scale)."""
    motions = SE3.random(rng, 10)
    scales = np.exp(rng.normal(size=(10, 3)))
    m = motions.copy()
    m[:, :3, :3] = motions[:, :3, :3] * scales[:, None, :]
    found, stretch = SE3.split_affine(m)
    assert relative_error(found, motions) < 1e-13
    assert relative_error(stretch, np.eye(3) * scales[:, None, :]) < 1e-13
    # with shear (a non-uniform scale under a rotation) the stretch is symmetric positive definite
    sheared = m.copy()
    sheared[:, :3, :3] = m[:, :3, :3] @ SO3.random(rng, 10)
    found, stretch = SE3.split_affine(sheared)
    rebuilt = found.copy()
    rebuilt[:, :3, :3] = found[:, :3, :3] @ stretch
    assert relative_error(rebuilt, sheared) < 1e-13
    assert np.all(mf.SPD(3).contains(stretch))


def test_split_affine_refuses_mirrors_and_flat_scales():
    mirrored = np.diag([1.0, -1.0, 1.0, 1.0])
    with raises(r"transforms\[1\]: det of the 3×3 block must be > 0: a mirrored transform"):
        SE3.split_affine(np.stack([np.eye(4), mirrored]))
    with raises(r"transforms: nearly singular"):
        SE3.split_affine(np.diag([1.0, 1.0, 1e-14, 1.0]))
    projective = np.eye(4)
    projective[3, 0] = 0.1
    with raises(r"last row must be \(0, 0, 0, 1\)"):
        SE3.split_affine(projective)


# -- manifolds.motions: what the bake evaluates -----------------------------------------------------
KEY_FRAMES = np.array([0.0, 7.0, 15.0, 20.0, 33.0, 40.0])       # uneven, as keyed by hand


def one_sided_velocities(geometry, poses, frame, h=1e-4):
    """Velocity just before and just after `frame` by second-order one-sided differences, in the
    ambient 4×4 coordinates (so geometries with different tangent conventions compare alike)."""
    frames = frame + h * np.arange(-2, 3)
    a = mf.motions.evaluate_motion(poses, KEY_FRAMES, frames, geometry, "C1")
    return (3 * a[2] - 4 * a[1] + a[0]) / (2 * h), (-3 * a[2] + 4 * a[3] - a[4]) / (2 * h)


@pytest.mark.parametrize("geometry", mf.motions.GEOMETRIES)
def test_c1_motion_passes_every_key_pose_with_continuous_velocity(geometry, rng):
    """The C¹ chain hits each key pose at its frame and leaves it at the velocity it arrived with,
    in frame time with uneven key spacing; for Cayley and the projection only because the handle's
    turn is rescaled. Differences of order h² = 1e-8 times the curve's acceleration (about 0.01)
    stay below 1e-8; a velocity mismatch of the size rescaling corrects (|a|²/6 · |v| ≈ 1e-4) fails."""
    poses = near(SE3, rng, len(KEY_FRAMES), 0.5)
    at_keys = mf.motions.evaluate_motion(poses, KEY_FRAMES, KEY_FRAMES, geometry, "C1")
    assert relative_error(at_keys, poses) < 1e-13
    for frame in KEY_FRAMES[1:-1]:
        before, after = one_sided_velocities(geometry, poses, frame)
        assert np.abs(after).max() > 1e-2                           # moving, not vacuous
        assert np.abs(before - after).max() < 1e-8
    frames = np.linspace(0, 40, 401)
    assert rotation_block_is_a_rotation(mf.motions.evaluate_motion(poses, KEY_FRAMES, frames, geometry, "C1"))


@pytest.mark.parametrize("geometry", mf.motions.GEOMETRIES)
def test_interpolating_motion_hits_key_frames_and_bezier_its_ends(geometry, rng):
    poses = near(SE3, rng, len(KEY_FRAMES), 0.4)
    through = mf.motions.evaluate_motion(poses, KEY_FRAMES, KEY_FRAMES, geometry, "INTERPOLATE")
    assert relative_error(through, poses) < 1e-10
    bezier = mf.motions.evaluate_motion(poses, KEY_FRAMES, KEY_FRAMES, geometry, "BEZIER")
    assert relative_error(bezier[[0, -1]], poses[[0, -1]]) < 1e-13
    assert relative_error(bezier[1:-1], poses[1:-1]) > 1e-3      # a Bézier curve misses inner controls


def test_motion_geometries_are_the_spaces_curves(rng):
    """Each geometry's Bézier motion is the engine's own construction on the matching space."""
    poses = near(SE3, rng, 4, 0.4)
    t = np.linspace(0, 1, 9)
    for geometry, expected in (("SCREW", mf.bezier(SE3.geodesic, poses, t)),
                               ("PRODUCT", mf.bezier(PRODUCT.geodesic, poses, t)),
                               ("CAYLEY", mf.bezier(PRODUCT.cayley, poses, t)),
                               ("PROJECTION", PRODUCT.projected_bezier(poses, t))):
        got = mf.motions.evaluate_motion(poses, [0.0, 1.0, 2.0, 3.0], 3 * t, geometry, "BEZIER")
        assert relative_error(got, expected) < 1e-14


def test_motion_errors_name_the_input(rng):
    poses = near(SE3, rng, 3, 0.3)
    with raises("geometry: expected one of"):
        mf.motions.evaluate_motion(poses, [0, 1, 2], [0.5], "SLERP")
    with raises("evaluation: expected one of"):
        mf.motions.evaluate_motion(poses, [0, 1, 2], [0.5], "SCREW", "SPLINE")
    with raises(r"key frames: must be strictly increasing"):
        mf.motions.evaluate_motion(poses, [0, 2, 2], [0.5])
    with raises(r"frames: parameters must lie in \[0, 2\]"):
        mf.motions.evaluate_motion(poses, [0, 1, 2], [3.0])
    with raises("key poses: need at least two"):
        mf.motions.evaluate_motion(poses[:1], [0], [0.0])
    half_turning = np.stack([np.eye(4)] * 2)                 # 3.1 rad in one frame: handles of 1.03 rad
    half_turning[1, :3, :3] = so3_exp(hat([0, 0, 3.1]))
    with raises(r"key poses \(leaving\)\[0\]: the key poses turn too fast for a C¹ chain"):
        mf.motions.evaluate_motion(half_turning, [0, 1], [0.5], "PROJECTION", "C1")
    with raises(r"key poses \(arriving\)\[1\]: the key poses turn too fast for a C¹ chain"):
        mf.motions.evaluate_motion(half_turning, [0, 1], [0.5], "CAYLEY", "C1")
    assert rotation_block_is_a_rotation(mf.motions.evaluate_motion(half_turning, [0, 1], [0.5], "SCREW", "C1"))
