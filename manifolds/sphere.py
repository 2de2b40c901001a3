"""The unit sphere S^m ⊂ R^{m+1} (Example 15) and its rational stereographic segment (Example 12).

Tangent vectors at x are ambient vectors orthogonal to x. log(x, y) is defined unless y is within
CUT_LOCUS of −x (antipodal points have no unique geodesic).
"""

from functools import cached_property

import numpy as np

from . import tolerances
from .basic import conjugate, dynamical
from .errors import as_count, as_float_array, fail_where
from .euclidean import Euclidean
from .linalg import sin_over
from .space import Space, batch_shape


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _norm(a):
    return np.sqrt(_dot(a, a))


def _sin_ratios(t, angle):
    """sin((1 − t) φ) / sin φ and sin(t φ) / sin φ; below SMALL_ANGLE their series
    a (1 + (1 − a²) φ² / 6), whose error there is under 1e-16."""
    small = angle < tolerances.SMALL_ANGLE
    any_small = bool(np.any(small))
    inverse_sine = 1.0 / np.sin(np.where(small, 1.0, angle) if any_small else angle)
    weights = []
    for a in (1.0 - t, t):
        weight = np.sin(a * angle) * inverse_sine
        if any_small:
            weight = np.where(small, a * (1.0 + (1.0 - a * a) * angle * angle / 6.0), weight)
        weights.append(weight)
    return weights


class Sphere(Space):
    def __init__(self, dim=2):
        # S^0 is two points with no segment between them
        self.dim = as_count(dim, "sphere dimension", 1)
        self.name = f"S^{self.dim}"
        self.point_shape = (self.dim + 1,)

    def conditions(self, x):
        yield "|x| = 1", np.abs(_norm(x) - 1.0)

    def project(self, x):
        return x / _norm(x)[..., None]

    def from_directions(self, vectors, name="directions"):
        """Unit vectors v / |v| of non-zero ambient vectors (e.g. positions seen from the centre)."""
        vectors = as_float_array(vectors, name)
        length = _norm(vectors)
        fail_where(~(length > tolerances.SINGULAR), name, "a zero vector has no direction")
        return self.check(vectors / length[..., None], name)

    def angle(self, x, y):
        """Great-circle angle in [0, π], accurate for near and for near-antipodal points."""
        return 2.0 * np.arctan2(_norm(x - y), _norm(x + y))

    dist = angle

    def _check_not_antipodal(self, angle, name):
        if np.any(angle > np.pi - tolerances.CUT_LOCUS):
            fail_where(angle > np.pi - tolerances.CUT_LOCUS, name,
                       "antipodal points: log and the geodesic between them are undefined", angle)

    def exp(self, x, v):
        # sin and cos of the same rounded length: the result stays unit however long v is
        length = _norm(v)[..., None]
        return np.cos(length) * x + sin_over(length) * v

    def log(self, x, y):
        angle = self.angle(x, y)
        self._check_not_antipodal(angle, "log(x, y)")
        direction = y - _dot(x, y)[..., None] * x  # length sin φ
        return direction / np.sinc(angle / np.pi)[..., None]

    def geodesic_segment(self, x, y, t):
        """Φ_t = sin((1−t)φ)/sin φ x + sin(tφ)/sin φ y (Example 15). Beyond [0, 1] (Aitken's
        algorithm) as exp(x, t log(x, y)) = cos(tφ) x + sin(tφ) u, which stays on the sphere however
        far t goes, where the two weights would lose their balance."""
        angle = self.angle(x, y)
        self._check_not_antipodal(angle, "geodesic(x, y)")
        t = np.asarray(t, dtype=np.float64)
        w0, w1 = _sin_ratios(t, angle)
        inside = w0[..., None] * x + w1[..., None] * y
        beyond = (t < 0) | (t > 1)
        if not np.any(beyond):
            return inside
        return np.where(beyond[..., None], self.exp(x, t[..., None] * self.log(x, y)), inside)

    def reflect(self, center, x):
        """s_c(x) = 2 ⟨x, c⟩ c − x, the half-turn about c: exp(c, −log(c, x)) in closed form, which
        keeps the reflection an isometry to rounding (the exp/log route's separately rounded angle
        and direction break it by about 1e-15 per use, which a Chebyshev net's fill amplifies)."""
        return self.project(2.0 * _dot(x, center)[..., None] * center - x)

    # -- Example 15: orthogonal projection onto the tangent plane and its local inverse ---------
    def tangent_projection_log(self, x, y):
        """g(x, y) = y − ⟨x, y⟩ x; inverted by f only while ⟨x, y⟩ > 0 (less than 90° apart)."""
        cosine = _dot(x, y)
        fail_where(cosine <= 0, "tangent projection", "points 90° or more apart have no local inverse", cosine)
        return y - cosine[..., None] * x

    def tangent_projection_exp(self, x, v):
        """f(x, v) = v + sqrt(1 − |v|²) x, for |v| ≤ 1."""
        length2 = _dot(v, v)
        fail_where(length2 > 1.0, "tangent projection", "tangent vector longer than 1", np.sqrt(length2))
        return v + np.sqrt(1.0 - length2)[..., None] * x

    @cached_property
    def tangent_projection(self):
        """Φ̃_t(x, y) = (sqrt(1 − t² sin²φ) − t cos φ) x + t y: the great arc, reparametrised."""
        return dynamical(
            self.tangent_projection_exp, self.tangent_projection_log, self, "tangent projection")

    # -- Example 12: stereographic projection from the north pole ------------------------------
    def stereographic(self, x):
        """π(x) = x[:m] / (1 − x_m), from the north pole (0, …, 0, 1) onto R^m."""
        fail_where(x[..., -1] > 1.0 - tolerances.MEMBERSHIP, "stereographic projection",
                   "undefined at the north pole (0, …, 0, 1)", x[..., -1])
        return x[..., :-1] / (1.0 - x[..., -1:])

    def stereographic_inverse(self, u):
        """π⁻¹(u) = (2u, |u|² − 1) / (|u|² + 1)."""
        length2 = _dot(u, u)[..., None]
        return np.concatenate([2.0 * u, length2 - 1.0], axis=-1) / (length2 + 1.0)

    @cached_property
    def stereographic_segment(self):
        """Φ_t(x, y) = π⁻¹((1 − t) π(x) + t π(y)), rational and conjugate to R^m (Example 12)."""
        return conjugate(
            Euclidean(self.dim).geodesic, self.stereographic, self.stereographic_inverse,
                self, "stereographic")

    # -- random data ---------------------------------------------------------------------------
    def random(self, rng, size=()):
        return self.project(rng.normal(size=batch_shape(size) + self.point_shape))

    def random_tangent(self, rng, x, scale=1.0):
        v = rng.normal(size=np.shape(x))
        return scale * (v - _dot(v, x)[..., None] * x)
