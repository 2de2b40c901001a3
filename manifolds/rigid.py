"""Rigid motions SE(3) as 4×4 matrices [[q, b], [0, 1]] (Example 16).

Tangent vectors are left-trivialised twists [[h, u], [0, 0]] (h skew) with velocity x V at x.
Two Bézier constructions: the group de Casteljau with the closed-form exp and log, and the
closest-point projection of the ambient Bézier curve in R^{4×4}.
"""

from functools import cached_property

import numpy as np

from .basic import BasicFunction
from .decasteljau import bernstein_basis, validate_controls, validate_parameters
from .errors import fail_where
from .linalg import (hat, inverse_jacobian_coefficient, minus_sin_over_cube, one_minus_cos_over_square,
                     polar_rotation, so3_exp, so3_log, transpose, vee)
from .rotations import random_rotations, rotation_conditions
from .space import Space

BOTTOM = np.array([0.0, 0.0, 0.0, 1.0])


def _left_jacobian(h):
    """H = I + (1 − cos θ)/θ² h + (θ − sin θ)/θ³ h² of Example 16 (θ = |h|)."""
    theta = np.linalg.norm(vee(h), axis=-1)
    b, c = one_minus_cos_over_square(theta), minus_sin_over_cube(theta)
    return np.eye(3) + b[..., None, None] * h + c[..., None, None] * (h @ h)


def _inverse_left_jacobian(h):
    """H⁻¹ = I − h/2 + d h² in closed form (d from inverse_jacobian_coefficient)."""
    d = inverse_jacobian_coefficient(np.linalg.norm(vee(h), axis=-1))
    return np.eye(3) - 0.5 * h + d[..., None, None] * (h @ h)


def _assemble(q, b, last_row):
    out = np.zeros(q.shape[:-2] + (4, 4))
    out[..., :3, :3] = q
    out[..., :3, 3] = b
    out[..., 3, :] = last_row
    return out


def group_exp(v):
    """Exp of twists: [[exp h, H u], [0, 1]]."""
    h, u = v[..., :3, :3], v[..., :3, 3]
    return _assemble(so3_exp(h), np.einsum("...ij,...j->...i", _left_jacobian(h), u), BOTTOM)


def group_log(x, name="log"):
    """Log of motions: [[log q, H⁻¹ b], [0, 0]] (H from log q)."""
    h = so3_log(x[..., :3, :3], name)
    return _assemble(h, np.einsum("...ij,...j->...i", _inverse_left_jacobian(h), x[..., :3, 3]), 0.0)


def inverse(x):
    qt = transpose(x[..., :3, :3])
    return _assemble(qt, -np.einsum("...ij,...j->...i", qt, x[..., :3, 3]), BOTTOM)


class RigidMotions(Space):
    name = "SE(3)"
    point_shape = (4, 4)

    def conditions(self, x):
        yield "last row = (0, 0, 0, 1)", np.abs(x[..., 3, :] - BOTTOM).max(axis=-1)
        yield from rotation_conditions(x[..., :3, :3])

    def project(self, x):
        return _assemble(polar_rotation(x[..., :3, :3]), x[..., :3, 3], BOTTOM)

    def exp(self, x, v):
        return x @ group_exp(v)

    def log(self, x, y):
        return group_log(inverse(x) @ y, "log(x, y)")

    def dist(self, x, y):
        """|log(x⁻¹ y)| = sqrt(|h|² + |u|²) for the left-invariant metric (SE(3) has no
        bi-invariant one)."""
        v = group_log(inverse(x) @ y, "dist(x, y)")
        return np.sqrt(np.sum(vee(v[..., :3, :3]) ** 2, axis=-1) + np.sum(v[..., :3, 3] ** 2, axis=-1))

    def tangent_to_ambient(self, x, v):
        return x @ v

    @cached_property
    def projected_chord(self):
        """Φ_t(x, y) = f_π((1 − t) x + t y): the ambient chord projected onto SE(3)."""
        return BasicFunction(lambda x, y, t: self.closest_point(
            (1.0 - np.asarray(t))[..., None, None] * x + np.asarray(t)[..., None, None] * y),
            self, "projected chord", symmetric=True)

    def closest_point(self, m, name="ambient matrix"):
        """f_π: the nearest motion to [[m_q, m_b], [·, ·]], via the SVD of m_q (needs det m_q > 0)."""
        det = np.linalg.det(m[..., :3, :3])
        fail_where(det <= 0, name, "det of the rotation block must be > 0 for the closest-point "
                   "projection onto SE(3); the control rotations are too far apart", det)
        return _assemble(polar_rotation(m[..., :3, :3]), m[..., :3, 3], BOTTOM)

    def projected_bezier(self, points, t):
        """Example 16: p(t) = f_π(Σ B_i(t) p_i). points ``(..., n+1, 4, 4)``; returns ``(..., T, 4, 4)``."""
        controls = validate_controls(self.geodesic, points)
        t = validate_parameters(t)
        n = controls.shape[-3] - 1
        ambient = np.einsum("ti,...ijk->...tjk", bernstein_basis(n, t), controls)
        return self.closest_point(ambient, "ambient Bézier at t")

    def random(self, rng, size=()):
        q = random_rotations(rng, size)
        return _assemble(q, rng.normal(size=q.shape[:-2] + (3,)), BOTTOM)

    def random_tangent(self, rng, x, scale=1.0):
        batch = np.shape(x)[:-2]
        return _assemble(hat(scale * rng.normal(size=batch + (3,))), scale * rng.normal(size=batch + (3,)), 0.0)
