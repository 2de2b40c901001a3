"""Symmetric positive definite matrices SPD(n) with the affine-invariant metric (Example 18), and
the rational basic functions of Example 4 on invertible matrices.

SPD tangent vectors are symmetric matrices; log is defined everywhere (SPD(n) is a Hadamard
manifold), so the Bézier curve is defined for any control points.
"""

from functools import cached_property

import numpy as np

from . import tolerances
from .basic import BasicFunction
from .errors import ManifoldError, as_count, fail_where
from .linalg import condition_numbers, solve, solve_and_condition, symmetrize, transpose
from .space import Space, batch_shape


def _scale(x):
    return np.maximum(np.abs(x).max(axis=(-2, -1)), np.finfo(float).tiny)


def _cholesky(x, name):
    """Lower Cholesky factors of SPD matrices (..., n, n); a ManifoldError naming the first matrix
    that is not numerically positive definite (numpy fails the whole batch at once)."""
    try:
        return np.linalg.cholesky(x)
    except np.linalg.LinAlgError:
        pass
    finite = np.all(np.isfinite(x), axis=(-2, -1))
    with np.errstate(all="ignore"):
        w = np.linalg.eigvalsh(np.where(finite[..., None, None], symmetrize(x), np.eye(x.shape[-1])))
    bad = ~finite | ~(w[..., 0] > np.finfo(float).eps * x.shape[-1] * np.abs(w[..., -1]))
    fail_where(bad, name, "not numerically positive definite: its condition number is beyond what "
               f"float64 resolves (SPD points are accepted up to {tolerances.SPD_CONDITION:g})")
    raise ManifoldError(f"{name}: not numerically positive definite (Cholesky failed)")


def _relative_frame(x, y, name):
    """x = L Lᵀ and L⁻¹ y L⁻ᵀ = U diag(σ²) Uᵀ from the singular values of B = L⁻¹ L_y (y = L_y L_yᵀ).

    σ² are the eigenvalues of x⁻¹ y. From B they carry a relative error of about eps · sqrt(κ)
    for κ = κ(x⁻¹ y), and never turn negative; an eigendecomposition of L⁻¹ y L⁻ᵀ itself has
    error eps · κ relative to the smallest (and rounds it below 0 near κ = 1e16)."""
    low = _cholesky(x, f"{name}: x")
    u, sigma, _ = np.linalg.svd(solve(low, _cholesky(y, f"{name}: y")))
    return low, u, sigma


class SPD(Space):
    """SPD(n): points with condition number λ_max/λ_min up to tolerances.SPD_CONDITION (1e8).

    Every map is computed from Cholesky factors: exp, log and the geodesic are
    congruence-equivariant (A x Aᵀ for any invertible A), so x = L Lᵀ may stand in for x^{1/2}."""

    def __init__(self, n=3):
        self.n = as_count(n, "SPD size", 1)
        self.name = f"SPD({self.n})"
        self.point_shape = (self.n, self.n)

    def conditions(self, x):
        yield "x = xᵀ (symmetric)", np.abs(x - transpose(x)).max(axis=(-2, -1)) / _scale(x)
        w = np.linalg.eigvalsh(symmetrize(x))
        yield "all eigenvalues > 0 (positive definite)", np.where(w[..., 0] > 0, 0.0, np.inf)
        with np.errstate(divide="ignore", invalid="ignore"):
            kappa = w[..., -1] / w[..., 0]
        yield (f"condition number λ_max/λ_min ≤ {tolerances.SPD_CONDITION:g} (beyond it rounding "
               "in the matrix alone moves every answer by more than 1e-8)"), \
            np.where((w[..., 0] <= 0) | (kappa <= tolerances.SPD_CONDITION), 0.0, np.inf)

    def project(self, x):
        return symmetrize(x)

    def exp(self, x, v):
        """Exp(x, v) = x^{1/2} exp(x^{-1/2} v x^{-1/2}) x^{1/2} = L exp(L⁻¹ v L⁻ᵀ) Lᵀ."""
        low = _cholesky(x, "exp(x, v): x")
        middle = solve(low, transpose(solve(low, v)))
        w, u = np.linalg.eigh(symmetrize(middle))
        frame = low @ u
        return symmetrize((frame * np.exp(w)[..., None, :]) @ transpose(frame))

    def log(self, x, y):
        """Log(x, y) = x^{1/2} log(x^{-1/2} y x^{-1/2}) x^{1/2} = L U diag(2 log σ) Uᵀ Lᵀ."""
        low, u, sigma = _relative_frame(x, y, "log(x, y)")
        frame = low @ u
        return symmetrize((frame * (2.0 * np.log(sigma))[..., None, :]) @ transpose(frame))

    def dist(self, x, y):
        """d(x, y) = ‖log(x^{-1/2} y x^{-1/2})‖_F = sqrt(Σ (2 log σ_i)²)."""
        low = _cholesky(x, "dist(x, y): x")
        sigma = np.linalg.svd(solve(low, _cholesky(y, "dist(x, y): y")), compute_uv=False)
        return np.sqrt(np.sum((2.0 * np.log(sigma)) ** 2, axis=-1))

    def geodesic_segment(self, x, y, t):
        """Φ_t(x, y) = x^{1/2} (x^{-1/2} y x^{-1/2})^t x^{1/2} (Example 18, with the exponent's
        typo mended) = L U diag(σ^{2t}) Uᵀ Lᵀ: the geodesic is congruence-equivariant, so the
        Cholesky factor L of x stands in for x^{1/2}."""
        low, u, sigma = _relative_frame(x, y, "geodesic(x, y)")
        t = np.asarray(t, dtype=np.float64)[..., None]
        frame = low @ u
        return symmetrize((frame * (sigma ** (2.0 * t))[..., None, :]) @ transpose(frame))

    def random(self, rng, size=()):
        a = rng.normal(size=batch_shape(size) + self.point_shape)
        return symmetrize(a @ transpose(a) + 0.5 * np.eye(self.n))

    def random_tangent(self, rng, x, scale=1.0):
        return scale * symmetrize(rng.normal(size=np.shape(x)))


class InvertibleMatrices(Space):
    """A convex set of invertible n×n matrices, flat (exp(x, v) = x + v), carrying the rational
    basic functions of Example 4. Convexity keeps (1 − t) y + t x invertible; it is checked."""

    def __init__(self, n=3):
        self.n = as_count(n, "matrix size", 1)
        self.name = f"GL({self.n})"
        self.point_shape = (self.n, self.n)

    def conditions(self, x):
        # scale-free: diag(1, 5e-4, …) is as invertible as the identity scaled
        yield (f"det x ≠ 0 (invertible: condition number σ_max/σ_min ≤ {tolerances.CONDITION:g})",
               np.where(condition_numbers(x) <= tolerances.CONDITION, 0.0, np.inf))

    def exp(self, x, v):
        return x + v

    def log(self, x, y):
        return y - x

    def dist(self, x, y):
        return np.linalg.norm(y - x, axis=(-2, -1))

    def geodesic_segment(self, x, y, t):
        return x + self.expand(t) * (y - x)

    def _solve_mean(self, x, y, t, *columns):
        """m⁻¹ c for m = (1 − t) y + t x and each of `columns`, by one LU solve; raises where m's
        condition number κ_∞ exceeds n · CONDITION (σ_max/σ_min above CONDITION for certain)."""
        t = self.expand(t)
        mean = (1.0 - t) * y + t * x
        rhs = np.concatenate(np.broadcast_arrays(*columns), axis=-1)
        solved, kappa = solve_and_condition(mean, rhs)
        fail_where(~(kappa <= self.n * tolerances.CONDITION), "rational segment",
                   "(1 − t) y + t x is singular: the control points are not in a convex subset of "
                   "GL(n)", kappa)
        n = self.n
        return [solved[..., i * n:(i + 1) * n] for i in range(len(columns))]

    # Both rational forms of Example 4 equal the matrix harmonic interpolation
    # ((1 − t) x⁻¹ + t y⁻¹)⁻¹, since x m⁻¹ y = (y⁻¹ m x⁻¹)⁻¹ = y m⁻¹ x: so both are symmetric, and
    # both keep SPD inputs SPD. The two are kept as the paper writes them.
    @cached_property
    def rational(self):
        """Φ_t(x, y) = x ((1 − t) y + t x)⁻¹ y (Example 4)."""
        return BasicFunction(lambda x, y, t: x @ self._solve_mean(x, y, t, y)[0], self, "rational",
                             symmetric=True)

    @cached_property
    def rational_symmetric(self):
        """Φ_t(x, y) = ½ (x m⁻¹ y + y m⁻¹ x), m = (1 − t) y + t x (Example 4)."""

        def segment(x, y, t):
            over_y, over_x = self._solve_mean(x, y, t, y, x)
            return 0.5 * (x @ over_y + y @ over_x)

        return BasicFunction(segment, self, "rational symmetric", symmetric=True)

    def random(self, rng, size=()):
        return np.eye(self.n) + 0.3 * rng.normal(size=batch_shape(size) + self.point_shape)

    def random_tangent(self, rng, x, scale=1.0):
        return scale * rng.normal(size=np.shape(x))
