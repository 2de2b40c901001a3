"""Batched small-matrix helpers shared by the matrix spaces (all shapes ``(..., n, n)``)."""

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


def _series(theta, closed, series):
    """`closed(theta)`, with its Taylor `series(theta)` below SMALL_ANGLE (where closed forms
    lose digits or divide by zero)."""
    small = theta < tolerances.SMALL_ANGLE
    if not np.any(small):
        return closed(theta)
    return np.where(small, series(theta), closed(np.where(small, 1.0, theta)))


def sin_over(theta):
    """sin θ / θ."""
    return _series(theta, lambda s: np.sin(s) / s, lambda s: 1 - s * s / 6)


def one_minus_cos_over_square(theta):
    """(1 − cos θ) / θ²."""
    return _series(theta, lambda s: (1 - np.cos(s)) / (s * s), lambda s: 0.5 - s * s / 24)


def minus_sin_over_cube(theta):
    """(θ − sin θ) / θ³."""
    return _series(theta, lambda s: (s - np.sin(s)) / s ** 3, lambda s: 1 / 6 - s * s / 120)


def inverse_jacobian_coefficient(theta):
    """(1 − θ sin θ / (2 (1 − cos θ))) / θ², the h² coefficient of the inverse of Example 16's H."""
    return _series(theta, lambda s: (1 - s * np.sin(s) / (2 * (1 - np.cos(s)))) / (s * s),
                   lambda s: 1 / 12 + s * s / 720)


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


def inverse_and_det(m):
    """Inverses and determinants of (..., n, n) matrices; 3×3 by the adjugate (far faster than
    batched LAPACK for small matrices). Singular matrices give inf/nan: check the determinant."""
    if m.shape[-2:] != (3, 3):
        det = np.linalg.det(m)
        with np.errstate(all="ignore"):
            return np.linalg.inv(np.where(det[..., None, None] == 0, np.nan, m)), det
    a, b, c = m[..., 0, :], m[..., 1, :], m[..., 2, :]
    rows = np.stack([np.cross(b, c), np.cross(c, a), np.cross(a, b)], axis=-1)  # adjugate
    det = np.einsum("...i,...i->...", a, rows[..., :, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        return rows / det[..., None, None], det


def polar_rotation(m):
    """The closest rotation to each (..., 3, 3) matrix: U Vᵀ from the SVD (assumes det m > 0)."""
    u, _, vt = np.linalg.svd(m)
    return u @ vt


def symmetric_function(x, fn):
    """V diag(fn(λ)) Vᵀ for symmetric (..., n, n) x = V diag(λ) Vᵀ."""
    w, v = np.linalg.eigh(x)
    return (v * fn(w)[..., None, :]) @ transpose(v)
