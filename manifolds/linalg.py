"""Batched small-matrix helpers shared by the matrix spaces (all shapes ``(..., n, n)``)."""

from fractions import Fraction
from math import comb, factorial

import numpy as np

from . import tolerances
from .errors import ManifoldError


def transpose(a):
    return np.swapaxes(a, -1, -2)


def symmetrize(a):
    return 0.5 * (a + transpose(a))


def hat(w):
    """(..., 3) axis-angle vectors to (..., 3, 3) skew matrices."""
    w = np.asarray(w, dtype=np.float64)
    out = np.zeros(w.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -w[..., 2], w[..., 1], -w[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = w[..., 2], -w[..., 1], w[..., 0]
    return out


def vee(m):
    """(..., 3, 3) skew matrices to (..., 3) vectors (the skew part of a general matrix)."""
    return 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                           m[..., 1, 0] - m[..., 0, 1]], axis=-1)


def _taylor_coefficients(term, count):
    """Float coefficients c_0 … c_{count−1} of a series Σ c_k s^k from exact fractions."""
    return np.array([float(term(k)) for k in range(count)])


def _bernoulli(count):
    """Bernoulli numbers B_0 … B_{count−1} as fractions (B_1 = −1/2)."""
    numbers = [Fraction(1)]
    for m in range(1, count):
        numbers.append(-sum(comb(m + 1, k) * numbers[k] for k in range(m)) / (m + 1))
    return numbers


# (θ − sin θ)/θ³ = Σ_k (−1)^k θ^{2k} / (2k + 3)!
_MINUS_SIN_SERIES = _taylor_coefficients(lambda k: Fraction((-1) ** k, factorial(2 * k + 3)), 10)
# (1 − (θ/2) cot(θ/2))/θ² = Σ_{k≥1} |B_{2k}| θ^{2k−2} / (2k)!   (radius 2π)
_BERNOULLI = _bernoulli(28)
_INVERSE_JACOBIAN_SERIES = _taylor_coefficients(
    lambda k: abs(_BERNOULLI[2 * k + 2]) / factorial(2 * k + 2), 12)


def _horner(coefficients, s):
    out = np.full_like(s, coefficients[-1])
    for c in coefficients[-2::-1]:
        out = out * s + c
    return out


def _switch(theta, cut, closed, series):
    """`closed(theta)`, with `series(theta)` below `cut` (where the closed form cancels or divides
    by zero); the closed form never sees the small angles."""
    theta = np.asarray(theta, dtype=np.float64)
    small = theta < cut
    if not np.any(small):
        return closed(theta)
    if np.all(small):
        return series(theta)
    return np.where(small, series(theta), closed(np.where(small, cut, theta)))


def sin_over(theta):
    """sin θ / θ (no cancellation: the series only covers θ = 0)."""
    return _switch(theta, tolerances.SMALL_ANGLE, lambda s: np.sin(s) / s,
                   lambda s: 1.0 - s * s / 6.0 + s ** 4 / 120.0)


def one_minus_cos_over_square(theta):
    """(1 − cos θ) / θ² = ½ (sin(θ/2) / (θ/2))², the half-angle form that does not cancel."""
    half = sin_over(0.5 * np.asarray(theta, dtype=np.float64))
    return 0.5 * half * half


def minus_sin_over_cube(theta):
    """(θ − sin θ) / θ³; Taylor series below SERIES_ANGLE, where θ − sin θ cancels."""
    return _switch(theta, tolerances.SERIES_ANGLE, lambda s: (s - np.sin(s)) / s ** 3,
                   lambda s: _horner(_MINUS_SIN_SERIES, s * s))


def inverse_jacobian_coefficient(theta):
    """(1 − θ sin θ / (2 (1 − cos θ))) / θ² = (1 − (θ/2) cot(θ/2)) / θ², the h² coefficient of the
    inverse of Example 16's H; Taylor series below SERIES_ANGLE, where 1 − (θ/2) cot(θ/2) cancels."""
    def closed(s):
        half = 0.5 * s
        return (1.0 - half * np.cos(half) / np.sin(half)) / (s * s)

    return _switch(theta, tolerances.SERIES_ANGLE, closed,
                   lambda s: _horner(_INVERSE_JACOBIAN_SERIES, s * s))


def so3_exp(skew):
    """exp of (..., 3, 3) skew matrices: Rodrigues' formula I + a W + b W²."""
    theta = np.linalg.norm(vee(skew), axis=-1)
    a, b = sin_over(theta), one_minus_cos_over_square(theta)
    return np.eye(3) + a[..., None, None] * skew + b[..., None, None] * (skew @ skew)


def rotation_angle(r):
    """Rotation angle in [0, π] of (..., 3, 3) rotations, accurate at both ends."""
    sine = np.linalg.norm(vee(r), axis=-1)
    cosine = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(sine, cosine)


def so3_log(r, name="rotation"):
    """log of (..., 3, 3) rotations as skew matrices; raises within CUT_LOCUS of angle π, where the
    axis, and so the geodesic, is not unique."""
    theta = rotation_angle(r)
    if np.any(theta > np.pi - tolerances.CUT_LOCUS):
        raise ManifoldError(f"{name}: rotation by π (angle {float(theta.max()):.9g}): log and the "
                            "geodesic are not unique there")
    w = vee(r) / sin_over(theta)[..., None]
    # Near π, sin θ is small and the skew part loses digits: read the axis from the symmetric part,
    # (R + Rᵀ)/2 = cos θ I + (1 − cos θ) k kᵀ, and its sign from the skew part.
    near_pi = theta > 2.5
    if np.any(near_pi):
        w[near_pi] = _axis_near_pi(r[near_pi], theta[near_pi]) * theta[near_pi][:, None]
    return hat(w)


def _axis_near_pi(r, theta):
    """Unit rotation axes of (k, 3, 3) rotations with angles well away from 0."""
    cosine = np.cos(theta)[:, None, None]
    outer = (symmetrize(r) - cosine * np.eye(3)) / (1.0 - cosine)
    column = np.argmax(np.diagonal(outer, axis1=-2, axis2=-1), axis=-1)
    k = outer[np.arange(len(r)), :, column]
    k /= np.linalg.norm(k, axis=-1, keepdims=True)
    return k * np.where(np.sum(k * vee(r), axis=-1) < 0, -1.0, 1.0)[:, None]


def solve(a, b):
    """a⁻¹ b for (..., n, n) a and (..., n, k) b by LU with partial pivoting, which is backward
    stable (error about eps · κ(a); the adjugate or an explicit inverse gives up to eps · κ(a)²).
    An exactly singular matrix gives inf/nan in its own results instead of failing the batch."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    try:
        return np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        pass
    batch = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    a = np.broadcast_to(a, batch + a.shape[-2:]).reshape((-1,) + a.shape[-2:])
    b = np.broadcast_to(b, batch + b.shape[-2:]).reshape((-1,) + b.shape[-2:])
    out = np.full(b.shape, np.nan)
    for i in range(len(a)):  # only after LAPACK met an exact zero pivot somewhere in the batch
        try:
            out[i] = np.linalg.solve(a[i], b[i])
        except np.linalg.LinAlgError:
            pass
    return out.reshape(batch + out.shape[-2:])


def solve_and_condition(a, b):
    """a⁻¹ b and the condition number κ_∞(a) = ‖a‖_∞ ‖a⁻¹‖_∞ (scale-free, within a factor n of
    σ_max/σ_min), from one solve with the identity appended to b; inf where a is singular."""
    n, k = a.shape[-1], b.shape[-1]
    batch = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    rhs = np.concatenate([np.broadcast_to(b, batch + b.shape[-2:]),
                          np.broadcast_to(np.eye(n), batch + (n, n))], axis=-1)
    with np.errstate(all="ignore"):
        both = solve(a, rhs)
        kappa = np.abs(a).sum(axis=-1).max(axis=-1) * np.abs(both[..., k:]).sum(axis=-1).max(axis=-1)
    return both[..., :k], np.where(np.isfinite(kappa), kappa, np.inf)


def condition_numbers(a):
    """σ_max / σ_min of (..., n, n) matrices (inf where singular)."""
    sigma = np.linalg.svd(a, compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = sigma[..., 0] / sigma[..., -1]
    return np.where(np.isfinite(kappa), kappa, np.inf)


def polar_rotation(m):
    """The closest rotation to each (..., 3, 3) matrix: U Vᵀ from the SVD (assumes det m > 0)."""
    u, _, vt = np.linalg.svd(m)
    return u @ vt


def symmetric_function(x, fn):
    """V diag(fn(λ)) Vᵀ for symmetric (..., n, n) x = V diag(λ) Vᵀ."""
    w, v = np.linalg.eigh(x)
    return (v * fn(w)[..., None, :]) @ transpose(v)
