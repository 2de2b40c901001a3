"""Rigid motions SE(3) as 4×4 matrices [[q, b], [0, 1]] (Example 16), with two geometries on the
same points:

- ``RigidMotions()`` (metric "screw"): the group's exp and log. Tangent vectors are
  left-trivialised twists [[h, u], [0, 0]] (h skew) with velocity x V at x; geodesics are screw
  motions x exp(t log(x⁻¹ y)), which turn and translate together.
- ``RigidMotions("product")``: SO(3) × R³, rotation and translation apart. Tangent vectors are
  [[h, u], [0, 0]] with h left-trivialised (velocity q h) and u the translation's velocity in world
  coordinates; geodesics turn by x_q exp(t log(x_qᵀ y_q)) while the origin moves on the straight
  line. This is a Riemannian product, so its dist is a metric.

Both offer Cayley's map for the rotation part (Example 17) and the closest-point projection of
the ambient Bézier curve or interpolant in R^{4×4} (Example 16), and the conversions the scene
needs: location and quaternion channels, and 4×4 transforms split into motion and stretch.
"""

from functools import cached_property

import numpy as np

from .basic import BasicFunction, dynamical
from .decasteljau import ambient_curve
from .errors import ManifoldError, as_float_array, check_trailing_shape, fail_where
from .linalg import (hat, inverse_jacobian_coefficient, minus_sin_over_cube, one_minus_cos_over_square,
                     polar_rotation, rotation_angle, so3_exp, so3_log, transpose, vee)
from .rotations import Rotations, closest_rotation, from_quaternions, random_rotations, rotation_conditions, \
    to_quaternions
from .space import Space

BOTTOM = np.array([0.0, 0.0, 0.0, 1.0])
METRICS = ("screw", "product")
_SO3 = Rotations()


def _left_jacobian(h):
    """H = I + (1 − cos θ)/θ² h + (θ − sin θ)/θ³ h² of Example 16 (θ = |h|)."""
    theta = np.linalg.norm(vee(h), axis=-1)
    b, c = one_minus_cos_over_square(theta), minus_sin_over_cube(theta)
    return np.eye(3) + b[..., None, None] * h + c[..., None, None] * (h @ h)


def _inverse_left_jacobian(h):
    """H⁻¹ = I − h/2 + d h² in closed form (d from inverse_jacobian_coefficient)."""
    d = inverse_jacobian_coefficient(np.linalg.norm(vee(h), axis=-1))
    return np.eye(3) - 0.5 * h + d[..., None, None] * (h @ h)


def assemble(q, b, last_row=BOTTOM):
    """[[q, b], [last_row]] from blocks (..., 3, 3) and (..., 3): motions (last row (0, 0, 0, 1))
    or, with last_row 0, tangent vectors."""
    q, b = np.asarray(q, dtype=np.float64), np.asarray(b, dtype=np.float64)
    batch = np.broadcast_shapes(q.shape[:-2], b.shape[:-1])
    out = np.zeros(batch + (4, 4))
    out[..., :3, :3] = q
    out[..., :3, 3] = b
    out[..., 3, :] = last_row
    return out


def group_exp(v):
    """Exp of twists: [[exp h, H u], [0, 1]]."""
    h, u = v[..., :3, :3], v[..., :3, 3]
    return assemble(so3_exp(h), np.einsum("...ij,...j->...i", _left_jacobian(h), u))


def group_log(x, name="log"):
    """Log of motions: [[log q, H⁻¹ b], [0, 0]] (H from log q)."""
    h = so3_log(x[..., :3, :3], name)
    return assemble(h, np.einsum("...ij,...j->...i", _inverse_left_jacobian(h), x[..., :3, 3]), 0.0)


def inverse(x):
    qt = transpose(x[..., :3, :3])
    return assemble(qt, -np.einsum("...ij,...j->...i", qt, x[..., :3, 3]))


def _twist_length(v):
    return np.sqrt(np.sum(vee(v[..., :3, :3]) ** 2, axis=-1) + np.sum(v[..., :3, 3] ** 2, axis=-1))


class RigidMotions(Space):
    point_shape = (4, 4)

    def __init__(self, metric="screw"):
        if metric not in METRICS:
            raise ManifoldError(f"metric: expected one of {', '.join(METRICS)}, got {metric!r}")
        self.metric = metric
        self.name = "SE(3)" if metric == "screw" else "SO(3) × R³"

    def conditions(self, x):
        yield "last row = (0, 0, 0, 1)", np.abs(x[..., 3, :] - BOTTOM).max(axis=-1)
        yield from rotation_conditions(x[..., :3, :3])

    def project(self, x):
        return assemble(polar_rotation(x[..., :3, :3]), x[..., :3, 3])

    def exp(self, x, v):
        if self.metric == "screw":
            return x @ group_exp(v)
        return assemble(x[..., :3, :3] @ so3_exp(v[..., :3, :3]), x[..., :3, 3] + v[..., :3, 3])

    def log(self, x, y):
        if self.metric == "screw":
            return group_log(inverse(x) @ y, "log(x, y)")
        return assemble(so3_log(transpose(x[..., :3, :3]) @ y[..., :3, :3], "log(x, y)"),
                        y[..., :3, 3] - x[..., :3, 3], 0.0)

    def dist(self, x, y):
        """Screw metric: the screw length |log(x⁻¹ y)| = sqrt(|h|² + |u|²), the length of the
        one-parameter motion x exp(t log(x⁻¹ y)) in the left-invariant norm of its twist. It is
        not a metric: screw motions are not the shortest curves of any left-invariant Riemannian
        metric on SE(3) (which has no bi-invariant one), and the triangle inequality fails for
        some triples. Product metric: the distance of SO(3) × R³, sqrt(θ² + |b_y − b_x|²) with θ
        the angle of x_qᵀ y_q: a metric."""
        if self.metric == "screw":
            return _twist_length(group_log(inverse(x) @ y, "dist(x, y)"))
        return np.sqrt(rotation_angle(transpose(x[..., :3, :3]) @ y[..., :3, :3]) ** 2
                       + np.sum((y[..., :3, 3] - x[..., :3, 3]) ** 2, axis=-1))

    def geodesic_segment(self, x, y, t):
        if self.metric == "screw":
            return super().geodesic_segment(x, y, t)
        t = np.asarray(t, dtype=np.float64)
        q = _SO3.geodesic_segment(x[..., :3, :3], y[..., :3, :3], t)
        return assemble(q, (1.0 - t)[..., None] * x[..., :3, 3] + t[..., None] * y[..., :3, 3])

    def tangent_to_ambient(self, x, v):
        if self.metric == "screw":
            return x @ v
        return assemble(x[..., :3, :3] @ v[..., :3, :3], v[..., :3, 3], 0.0)

    # -- Example 17 for the rotation part ------------------------------------------------------
    @cached_property
    def cayley(self):
        """Φ_t(x, y): the rotation by Cayley's map, x_q cay(t cay⁻¹(x_qᵀ y_q)) (Example 17), the
        translation on the straight line. Rational; not symmetric (Cayley's is not). Dynamical,
        with tangent vectors as this space takes them (the translation's velocity u in world
        coordinates for the product metric, x_q u for the screw one): f(x, [[h, u]]) =
        [[x_q cay(h), x_b + u or x_b + x_q u]], g its inverse."""
        def world(x, u):
            return u if self.metric == "product" else np.einsum("...ij,...j->...i", x[..., :3, :3], u)

        def local(x, d):
            return d if self.metric == "product" else np.einsum("...ji,...j->...i", x[..., :3, :3], d)

        def f(x, v):
            return assemble(_SO3.cayley_exp(x[..., :3, :3], v[..., :3, :3]), x[..., :3, 3] + world(x, v[..., :3, 3]))

        def g(x, y):
            return assemble(_SO3.cayley_log(x[..., :3, :3], y[..., :3, :3]),
                            local(x, y[..., :3, 3] - x[..., :3, 3]), 0.0)

        return dynamical(f, g, self, "Cayley")

    # -- Example 16: the closest-point projection ----------------------------------------------
    @cached_property
    def projected_chord(self):
        """Φ_t(x, y) = f_π((1 − t) x + t y): the ambient chord projected onto SE(3)."""
        return BasicFunction(lambda x, y, t: self.closest_point(
            (1.0 - np.asarray(t))[..., None, None] * x + np.asarray(t)[..., None, None] * y, "projected chord"),
            self, "projected chord", symmetric=True)

    def closest_point(self, m, name="ambient matrix"):
        """f_π(m) = [[u vᵀ, m_b], [0, 1]] with m_q = u s vᵀ (Example 16). Needs det m_q > 0, which
        the paper's argument guarantees only for control rotations close enough together, so it is
        checked, as is m_q's condition number (closest_rotation)."""
        return assemble(closest_rotation(m[..., :3, :3], name, "det of the rotation block"), m[..., :3, 3])

    def projected_bezier(self, points, t, knots=None):
        """Example 16: p(t) = f_π(Σ B_i(t) p_i); with `knots` the projected Lagrange interpolant
        f_π(Σ L_i(t) p_i), through p_i at t_i. points ``(..., n+1, 4, 4)``; returns ``(..., T, 4, 4)``."""
        return self.closest_point(ambient_curve(self, points, t, knots),
                                  "ambient Bézier at t" if knots is None else "ambient interpolant at t")

    # -- the scene's representations -------------------------------------------------------------
    def split_affine(self, m, name="transforms"):
        """4×4 affine transforms m = [[a, b], [0, 1]] split as m = x · [[s, 0], [0, 1]]: a motion x
        and the stretch s = x_qᵀ a (symmetric positive definite: scale, and shear from non-uniform
        scale under rotation) by the polar decomposition a = x_q s, x_q = closest_rotation(a).
        Blender's matrix_world = T R S has s = diag(scale). Refused: det a ≤ 0 (a mirror, which
        no rotation matches) and near-singular a (a scale near 0). Returns (motions, stretches)."""
        m = as_float_array(m, name)
        check_trailing_shape(m, (4, 4), name, "affine 4×4 transforms")
        fail_where(np.abs(m[..., 3, :] - BOTTOM).max(axis=-1) > 1e-6, name,
                   "last row must be (0, 0, 0, 1) (an affine transform, not a projection)")
        a = m[..., :3, :3]
        fail_where(~(np.linalg.det(a) > 0), name, "det of the 3×3 block must be > 0: a mirrored "
                   "transform (negative scale) has no rotation", np.linalg.det(a))
        q = closest_rotation(a, name)
        return assemble(q, m[..., :3, 3]), 0.5 * ((transpose(q) @ a) + transpose(transpose(q) @ a))

    def from_location_quaternion(self, location, quaternion):
        """Motions from locations (..., 3) and quaternions (..., 4) = (w, x, y, z) (normalised)."""
        location = as_float_array(location, "location")
        quaternion = as_float_array(quaternion, "quaternion")
        check_trailing_shape(location, (3,), "location", "R³")
        check_trailing_shape(quaternion, (4,), "quaternion", "quaternions (w, x, y, z)")
        length = np.linalg.norm(quaternion, axis=-1)
        fail_where(~(length > 1e-12), "quaternion", "a zero quaternion is no rotation")
        return assemble(from_quaternions(quaternion), location)

    def to_location_quaternion(self, x, continuous=True):
        """Locations (..., 3) and unit quaternions (..., 4) = (w, x, y, z) of motions (..., 4, 4);
        with `continuous`, signs never flip between consecutive motions along the axis before the
        matrix axes (a curve), so quaternion F-curves interpolate without a spin."""
        return x[..., :3, 3].copy(), to_quaternions(x[..., :3, :3], continuous=continuous)

    def random(self, rng, size=()):
        q = random_rotations(rng, size)
        return assemble(q, rng.normal(size=q.shape[:-2] + (3,)))

    def random_tangent(self, rng, x, scale=1.0):
        batch = np.shape(x)[:-2]
        return assemble(hat(scale * rng.normal(size=batch + (3,))), scale * rng.normal(size=batch + (3,)), 0.0)
