"""Symmetric positive definite matrices SPD(n) with the affine-invariant metric (Example 18), and
the rational basic functions of Example 4 on invertible matrices.

SPD tangent vectors are symmetric matrices; log is defined everywhere (SPD(n) is a Hadamard
manifold), so the Bézier curve is defined for any control points.
"""

from functools import cached_property

import numpy as np

from . import tolerances
from .basic import BasicFunction
from .errors import fail_where
from .linalg import inverse_and_det, symmetric_function, symmetrize, transpose
from .space import Space, batch_shape


def _scale(x):
    return np.maximum(np.abs(x).max(axis=(-2, -1)), np.finfo(float).tiny)


def _singular(det, m):
    """Which determinants of (..., n, n) matrices are below SINGULAR relative to their scale."""
    return ~(np.abs(det) > tolerances.SINGULAR * _scale(m) ** m.shape[-1])


def _sqrt_and_inverse_sqrt(x):
    w, v = np.linalg.eigh(x)
    root = np.sqrt(w)
    return ((v * root[..., None, :]) @ transpose(v), (v / root[..., None, :]) @ transpose(v))


class SPD(Space):
    def __init__(self, n=3):
        self.n = int(n)
        self.name = f"SPD({self.n})"
        self.point_shape = (self.n, self.n)

    def conditions(self, x):
        yield "x = xᵀ (symmetric)", np.abs(x - transpose(x)).max(axis=(-2, -1)) / _scale(x)
        smallest = np.linalg.eigvalsh(symmetrize(x))[..., 0]
        yield "all eigenvalues > 0 (positive definite)", np.where(
            smallest > tolerances.SINGULAR * _scale(x), 0.0, np.inf)

    def project(self, x):
        return symmetrize(x)

    def _congruence(self, x, v, fn):
        """x^{1/2} fn(x^{-1/2} v x^{-1/2}) x^{1/2}."""
        root, inv_root = _sqrt_and_inverse_sqrt(x)
        return symmetrize(root @ symmetric_function(symmetrize(inv_root @ v @ inv_root), fn) @ root)

    def exp(self, x, v):
        """Exp(x, v) = x^{1/2} exp(x^{-1/2} v x^{-1/2}) x^{1/2}."""
        return self._congruence(x, v, np.exp)

    def log(self, x, y):
        """Log(x, y) = x^{1/2} log(x^{-1/2} y x^{-1/2}) x^{1/2}."""
        return self._congruence(x, y, np.log)

    def dist(self, x, y):
        """d(x, y) = ‖log(x^{-1/2} y x^{-1/2})‖_F."""
        _, inv_root = _sqrt_and_inverse_sqrt(x)
        w = np.linalg.eigvalsh(symmetrize(inv_root @ y @ inv_root))
        return np.sqrt(np.sum(np.log(w) ** 2, axis=-1))

    def geodesic_segment(self, x, y, t):
        """Φ_t(x, y) = x^{1/2} (x^{-1/2} y x^{-1/2})^t x^{1/2} (Example 18, with the exponent's
        typo mended), computed with the Cholesky factor L of x in place of x^{1/2}: the geodesic is
        congruence-equivariant, so any factor x = L Lᵀ gives the same matrix."""
        low = np.linalg.cholesky(x)
        middle = np.linalg.solve(low, transpose(np.linalg.solve(low, y)))
        t = np.asarray(t, dtype=np.float64)[..., None]
        w, v = np.linalg.eigh(symmetrize(middle))
        power = (v * (w ** t)[..., None, :]) @ transpose(v)
        return symmetrize(low @ power @ transpose(low))

    def random(self, rng, size=()):
        a = rng.normal(size=batch_shape(size) + self.point_shape)
        return symmetrize(a @ transpose(a) + 0.5 * np.eye(self.n))

    def random_tangent(self, rng, x, scale=1.0):
        return scale * symmetrize(rng.normal(size=np.shape(x)))


class InvertibleMatrices(Space):
    """A convex set of invertible n×n matrices, flat (exp(x, v) = x + v), carrying the rational
    basic functions of Example 4. Convexity keeps (1 − t) y + t x invertible; it is checked."""

    def __init__(self, n=3):
        self.n = int(n)
        self.name = f"GL({self.n})"
        self.point_shape = (self.n, self.n)

    def conditions(self, x):
        yield "det x ≠ 0 (invertible)", np.where(_singular(np.linalg.det(x), x), np.inf, 0.0)

    def exp(self, x, v):
        return x + v

    def log(self, x, y):
        return y - x

    def dist(self, x, y):
        return np.linalg.norm(y - x, axis=(-2, -1))

    def geodesic_segment(self, x, y, t):
        return x + self.expand(t) * (y - x)

    def _inverse_mean(self, x, y, t):
        """((1 − t) y + t x)⁻¹, raising where the mean is singular."""
        t = self.expand(t)
        mean = (1.0 - t) * y + t * x
        inverse, det = inverse_and_det(mean)
        fail_where(_singular(det, mean), "rational segment", "(1 − t) y + t x is singular: "
                   "the control points are not in a convex subset of GL(n)")
        return inverse

    # Both rational forms of Example 4 equal the matrix harmonic interpolation
    # ((1 − t) x⁻¹ + t y⁻¹)⁻¹, since x m⁻¹ y = (y⁻¹ m x⁻¹)⁻¹ = y m⁻¹ x: so both are symmetric, and
    # both keep SPD inputs SPD. The two are kept as the paper writes them.
    @cached_property
    def rational(self):
        """Φ_t(x, y) = x ((1 − t) y + t x)⁻¹ y (Example 4)."""
        return BasicFunction(lambda x, y, t: x @ self._inverse_mean(x, y, t) @ y, self, "rational",
                             symmetric=True)

    @cached_property
    def rational_symmetric(self):
        """Φ_t(x, y) = ½ (x m⁻¹ y + y m⁻¹ x), m = (1 − t) y + t x (Example 4)."""

        def segment(x, y, t):
            inverse = self._inverse_mean(x, y, t)
            return 0.5 * (x @ inverse @ y + y @ inverse @ x)

        return BasicFunction(segment, self, "rational symmetric", symmetric=True)

    def random(self, rng, size=()):
        return np.eye(self.n) + 0.3 * rng.normal(size=batch_shape(size) + self.point_shape)

    def random_tangent(self, rng, x, scale=1.0):
        return scale * rng.normal(size=np.shape(x))
