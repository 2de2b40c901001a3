"""The rotation group SO(3): points (..., 3, 3); tangent vectors are left-trivialised, i.e. skew
matrices W with the velocity x W at x. Geodesics are x exp(t log(xᵀ y)) (bi-invariant metric)."""

from functools import cached_property

import numpy as np

from . import tolerances
from .basic import dynamical
from .errors import fail_where
from .linalg import hat, polar_rotation, rotation_angle, so3_exp, so3_log, transpose, vee
from .space import Space, batch_shape


def orthogonality_residual(r):
    return np.abs(transpose(r) @ r - np.eye(3)).max(axis=(-2, -1))


def rotation_conditions(r):
    yield "xᵀx = I (orthogonal)", orthogonality_residual(r)
    yield "det x = +1 (det −1 is a reflection, not a rotation)", np.abs(np.linalg.det(r) - 1.0)


def random_rotations(rng, size):
    q = rng.normal(size=batch_shape(size) + (4,))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=-2)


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
        """g(x, y) = −2 (I − z)(I + z)⁻¹ with z = xᵀy, in closed form: w = 4 vee(skew z) / (1 + tr z);
        undefined for rotations by π, where 1 + tr z = 0."""
        z = transpose(x) @ y
        denominator = 1.0 + np.trace(z, axis1=-2, axis2=-1)
        fail_where(denominator <= 4.0 * np.sin(0.5 * tolerances.CUT_LOCUS) ** 2, "Cayley log(x, y)",
                   "rotation by π: I + xᵀy is singular", denominator)
        return hat(4.0 * vee(z) / denominator[..., None])

    @cached_property
    def cayley(self):
        """The rational basic function Φ_t(x, y) = x cay(t cay⁻¹(xᵀ y)) of Example 17."""
        return dynamical(self.cayley_exp, self.cayley_log, self, "Cayley")

    def random(self, rng, size=()):
        return random_rotations(rng, size)

    def random_tangent(self, rng, x, scale=1.0):
        return hat(scale * rng.normal(size=np.shape(x)[:-2] + (3,)))
