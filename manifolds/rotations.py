"""The rotation group SO(3): points (..., 3, 3); tangent vectors are left-trivialised, i.e. skew
matrices W with the velocity x W at x. Geodesics are x exp(t log(xᵀ y)) (bi-invariant metric).

Also here: unit quaternions (w, x, y, z), Blender's order, with signs kept continuous along a
curve; the closest rotation to a matrix (Example 16's projection, for the rotation block); and
Cayley's map (Example 17).
"""

from functools import cached_property

import numpy as np

from . import tolerances
from .basic import BasicFunction, dynamical
from .decasteljau import ambient_curve
from .errors import ManifoldError, fail_where
from .linalg import hat, polar_rotation, rotation_angle, so3_exp, so3_log, solve, transpose, vee
from .space import Space, batch_shape


def orthogonality_residual(r):
    return np.abs(transpose(r) @ r - np.eye(3)).max(axis=(-2, -1))


def rotation_conditions(r):
    yield "xᵀx = I (orthogonal)", orthogonality_residual(r)
    yield "det x = +1 (det −1 is a reflection, not a rotation)", np.abs(np.linalg.det(r) - 1.0)


# -- quaternions --------------------------------------------------------------------------------
def from_quaternions(q):
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) = (w, x, y, z), normalised first
    (q and −q give the same rotation)."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=-2)


def _quaternions_with_w_up(r):
    """Unit quaternions (w, x, y, z) with w ≥ 0 of rotations (..., 3, 3), by Shepperd's method:
    the largest of |w|, |x|, |y|, |z| comes from a square root of a sum without cancellation, the
    other three from sums and differences of the off-diagonal entries divided by it."""
    r = np.asarray(r, dtype=np.float64)
    d0, d1, d2 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    trace = d0 + d1 + d2
    squares = np.stack([1 + trace, 1 + 2 * d0 - trace, 1 + 2 * d1 - trace, 1 + 2 * d2 - trace], axis=-1)
    which = np.argmax(squares, axis=-1)
    big = 0.5 * np.sqrt(np.maximum(np.take_along_axis(squares, which[..., None], -1)[..., 0], 0.0))
    sx, sy, sz = r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]
    pxy, pxz, pyz = r[..., 0, 1] + r[..., 1, 0], r[..., 0, 2] + r[..., 2, 0], r[..., 1, 2] + r[..., 2, 1]
    # each candidate is 4 × (the quaternion) × (its component `which`); divide by 4 × that component
    candidates = np.stack([
        np.stack([4 * big * big, sx, sy, sz], axis=-1),
        np.stack([sx, 4 * big * big, pxy, pxz], axis=-1),
        np.stack([sy, pxy, 4 * big * big, pyz], axis=-1),
        np.stack([sz, pxz, pyz, 4 * big * big], axis=-1),
    ], axis=-2)
    q = np.take_along_axis(candidates, which[..., None, None], -2)[..., 0, :] / (4 * big)[..., None]
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return q * np.where(q[..., :1] < 0, -1.0, 1.0)


def continuous_signs(q, axis=-2):
    """`q` (quaternions along `axis`, components last) with signs flipped so that consecutive
    quaternions have a non-negative dot product: the keys of a curve never jump between q and −q
    (Blender interpolates quaternion F-curves per channel, so a flip would spin the object)."""
    q = np.asarray(q, dtype=np.float64)
    axis = axis % q.ndim
    if axis == q.ndim - 1:
        raise ManifoldError("continuous_signs: axis must run over the quaternions, not their components")
    if q.shape[axis] < 2:
        return q.copy()
    ahead = np.take(q, np.arange(1, q.shape[axis]), axis=axis)
    behind = np.take(q, np.arange(q.shape[axis] - 1), axis=axis)
    flips = np.where(np.sum(ahead * behind, axis=-1) < 0, -1.0, 1.0)
    first = np.ones_like(np.take(flips, [0], axis=axis))
    signs = np.cumprod(np.concatenate([first, flips], axis=axis), axis=axis)
    return q * signs[..., None]


def to_quaternions(r, continuous=True, axis=-3):
    """Unit quaternions (..., 4) = (w, x, y, z) of rotations (..., 3, 3).

    With `continuous` (the default) and at least one batch axis, signs follow the curve along
    `axis` of the rotations (the one before the matrix axes by default; see continuous_signs), the
    first with w ≥ 0; otherwise every quaternion has w ≥ 0."""
    q = _quaternions_with_w_up(r)
    if not continuous or q.ndim < 2:
        return q
    return continuous_signs(q, axis=(axis % np.ndim(r)) if axis < 0 else axis)


def random_rotations(rng, size):
    return from_quaternions(rng.normal(size=batch_shape(size) + (4,)))


# -- Example 16's projection, for rotation blocks -------------------------------------------------
def closest_rotation(m, name="matrix", what="det"):
    """The nearest rotation to each (..., 3, 3) matrix, u vᵀ from m = u s vᵀ = (m mᵀ)^{-1/2} m
    (Example 16). Defined for det m > 0; refused where det m ≤ 0 (u vᵀ would be a reflection) and
    where m is so near singular (σ_max/σ_min above tolerances.CONDITION) that u vᵀ is not
    determined by m."""
    u, sigma, vt = np.linalg.svd(m)
    det = np.linalg.det(m)
    fail_where(~(det > 0), name, f"{what} must be > 0 for the closest-point projection onto SO(3) "
               "(Example 16); the rotations averaged here are too far apart", det)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = sigma[..., 0] / sigma[..., -1]
    fail_where(~(kappa <= tolerances.CONDITION), name,
               f"nearly singular (condition number above {tolerances.CONDITION:g}): its closest rotation "
               "is not determined", kappa)
    return u @ vt


class Rotations(Space):
    name = "SO(3)"
    point_shape = (3, 3)

    def conditions(self, x):
        return rotation_conditions(x)

    def project(self, x):
        return polar_rotation(x)

    def exp(self, x, v):
        return x @ so3_exp(v)

    def log(self, x, y):
        return so3_log(transpose(x) @ y, "log(x, y)")

    def dist(self, x, y):
        return rotation_angle(transpose(x) @ y)

    def tangent_to_ambient(self, x, v):
        return x @ v

    # -- Example 17: the Cayley map ---------------------------------------------------------
    def cayley_exp(self, x, v):
        """f(x, v) = x (I + v/2)(I − v/2)⁻¹, in closed form: x (I + (v + v²/2) / (1 + |w|²/4))."""
        quarter = 0.25 * np.sum(vee(v) ** 2, axis=-1)[..., None, None]
        return x @ (np.eye(3) + (v + 0.5 * (v @ v)) / (1.0 + quarter))

    def cayley_log(self, x, y):
        """g(x, y) = −2 (I − z)(I + z)⁻¹ with z = xᵀy (Example 17), by one LU solve (the factors
        commute, so it is 2 (I + z)⁻¹(z − I)); undefined for rotations by π, where I + z is
        singular. Near π, I + z has singular values 2, 2 cos(θ/2), 2 cos(θ/2): the solve's error is
        about eps / δ at θ = π − δ, where the closed form 4 vee(z) / (1 + tr z) gives eps / δ²."""
        z = transpose(x) @ y
        angle = rotation_angle(z)
        fail_where(angle > np.pi - tolerances.CUT_LOCUS, "Cayley log(x, y)",
                   "rotation by π: I + xᵀy is singular", angle)
        eye = np.eye(3)
        v = 2.0 * solve(eye + z, z - eye)
        return 0.5 * (v - transpose(v))

    @cached_property
    def cayley(self):
        """The rational basic function Φ_t(x, y) = x cay(t cay⁻¹(xᵀ y)) of Example 17."""
        return dynamical(self.cayley_exp, self.cayley_log, self, "Cayley")

    # -- Example 16: the closest-point projection of ambient curves ----------------------------
    def closest_point(self, m, name="ambient matrix"):
        """f_π(m): the nearest rotation (closest_rotation, with its det > 0 check)."""
        return closest_rotation(m, name)

    @cached_property
    def projected_chord(self):
        """Φ_t(x, y) = f_π((1 − t) x + t y): the ambient chord projected onto SO(3)."""
        return BasicFunction(lambda x, y, t: self.closest_point(
            (1.0 - np.asarray(t))[..., None, None] * x + np.asarray(t)[..., None, None] * y,
            "projected chord"), self, "projected chord", symmetric=True)

    def projected_bezier(self, points, t, knots=None):
        """Example 16 for rotations: p(t) = f_π(Σ B_i(t) p_i), or with `knots` the projected
        Lagrange interpolant f_π(Σ L_i(t) p_i), which passes through p_i at t_i. points
        ``(..., n+1, 3, 3)``; returns ``(..., T, 3, 3)``."""
        return self.closest_point(ambient_curve(self, points, t, knots),
                                  "ambient Bézier at t" if knots is None else "ambient interpolant at t")

    def random(self, rng, size=()):
        return random_rotations(rng, size)

    def random_tangent(self, rng, x, scale=1.0):
        return hat(scale * rng.normal(size=np.shape(x)[:-2] + (3,)))
