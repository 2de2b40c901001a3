"""Newton's method onto M = h⁻¹(0): the closest-point projection (Example 11's H⁻¹ for the linear
Φ′) and the foot of a normal line (the local inverse f of Example 15's tangent projection).

Arrays are coordinate-first, ``(3, B)`` for B points. Both solvers stop at tolerances.PROJECTION
of the surface's size and raise a ManifoldError naming the first point that did not get there.
"""

import numpy as np

from .. import tolerances
from ..errors import fail_where

TINY = np.finfo(float).tiny

#: Newton iterations before a projection is declared not to converge: from a point within the
#: reach, Newton's method converges quadratically and needs about five.
MOST_ITERATIONS = 40


def dot(a, b):
    """Column-wise dot products of (3, ...) arrays."""
    return np.einsum("i...,i...->...", a, b)


def fail_at(mask, columns, shape, name, condition, values=None):
    """fail_where for a mask over some `columns` of a flattened batch of `shape`: the error names
    the first bad point by its index in that batch."""
    if not np.any(mask):
        return
    count = int(np.prod(shape, dtype=int))
    full = np.zeros(count, dtype=bool)
    full[columns[mask]] = True
    spread = None
    if values is not None:
        spread = np.zeros(count)
        spread[columns] = values
        spread = spread.reshape(shape)
    fail_where(full.reshape(shape), name, condition, spread)


def check_regular(field, gradient, name, columns=None, shape=None, where=""):
    """|∇h| (B,) for gradients (3, B); raises where it is zero to rounding (a singular point)."""
    length = np.sqrt(dot(gradient, gradient))
    singular = ~(length > field.smallest_gradient)
    if np.any(singular):
        columns = np.arange(length.size) if columns is None else columns
        fail_at(singular, columns, shape or (length.size,), name,
                f"∇h = 0{where}: a singular point of {field.name}, where h⁻¹(0) need not be a smooth "
                f"surface and has no normal (|∇h| ≤ {field.smallest_gradient:.3g})", length)
    return length


def tangent_frames(normal):
    """Two unit vectors (3, B) each, orthonormal and orthogonal to the unit normals (3, B)."""
    helper = np.zeros_like(normal)
    helper[np.argmin(np.abs(normal), axis=0), np.arange(normal.shape[1])] = 1.0
    first = helper - dot(helper, normal) * normal
    first /= np.sqrt(dot(first, first))
    second = np.stack([normal[1] * first[2] - normal[2] * first[1],
                       normal[2] * first[0] - normal[0] * first[2],
                       normal[0] * first[1] - normal[1] * first[0]])
    return first, second


def _newton_steps(q, p, mu, gradient, residual, hessian):
    """One Newton step on F(q, μ) = (q − p + μ ∇h(q), h(q)) for every column: solves
    [[I + μ ∇²h, ∇h], [∇hᵀ, 0]] (δq, δμ) = −F (`hessian` (3, 3, B) or None where μ = 0 for all).
    With μ = 0 (the first step) it is the step along ∇h(p) that lands on the tangent plane of h's
    linearisation."""
    count = q.shape[1]
    system = np.zeros((count, 4, 4))
    system[:, :3, :3] = np.eye(3)
    if hessian is not None:
        system[:, :3, :3] += (mu * hessian).transpose(2, 0, 1)
    system[:, :3, 3] = system[:, 3, :3] = gradient.T
    rhs = -np.concatenate([q - p + mu * gradient, residual[None]]).T
    try:
        step = np.linalg.solve(system, rhs[..., None])[..., 0].T
    except np.linalg.LinAlgError:
        step = np.stack([np.linalg.lstsq(a, b, rcond=None)[0] for a, b in zip(system, rhs)]).T
    return step[:3], step[3]


def closest_points(field, points, name="points", shape=None):
    """The points of M nearest to `points` (3, B): Newton's method on the Lagrange system
    q − p + μ ∇h(q) = 0, h(q) = 0, from q = p, μ = 0 (its first step runs along ∇h(p)).

    Ends when |h(q)| / |∇h(q)| and the part of q − p along M are both at most PROJECTION times the
    surface's size. Raises a ManifoldError naming the first point (by its index in the batch of
    `shape`) that does not converge in MOST_ITERATIONS steps, that meets ∇h = 0 on the way, or that
    converges to a point of M other than its nearest: a point on or beyond the medial axis (the
    centre of a sphere, the core circle or the axis of a torus) has no unique nearest point."""
    tol = tolerances.PROJECTION * field.scale
    p = np.array(points, dtype=np.float64)
    shape = shape or (p.shape[1],)
    q, mu = p.copy(), np.zeros(p.shape[1])
    active = np.arange(p.shape[1])
    with np.errstate(all="ignore"):
        for _ in range(MOST_ITERATIONS):
            qa, ma = q[:, active], mu[active]
            value, gradient = field.evaluate_with_gradient(qa)
            fail_at(~(np.isfinite(value) & np.all(np.isfinite(gradient), axis=0)), active, shape, name,
                    f"{field.name} or its gradient is not finite on the way to M: h is not smooth there "
                    "(as on the axis of a torus)")
            length = check_regular(field, gradient, name, active, shape, " on the way to M")
            hessian = field.hessian(qa) if np.any(ma != 0) else None
            offset = qa - p[:, active]
            along = offset - (dot(offset, gradient) / length ** 2) * gradient
            done = (np.abs(value) <= tol * length) & (np.sqrt(dot(along, along)) <= tol)
            if np.any(done) and hessian is not None:
                _check_nearest(field, qa[:, done], ma[done], gradient[:, done] / length[done],
                               hessian[:, :, done], active[done], shape, name)
            if np.all(done):
                return q
            rest = ~done
            active, value, gradient = active[rest], value[rest], gradient[:, rest]
            step, change = _newton_steps(qa[:, rest], p[:, active], ma[rest], gradient, value,
                                         None if hessian is None else hessian[:, :, rest])
            q[:, active] += _capped(step, field.scale)
            mu[active] += change
        distance = np.abs(value) / np.sqrt(dot(gradient, gradient))
    fail_at(np.ones(active.size, dtype=bool), active, shape, name,
            f"the closest-point projection onto {field.name} did not converge in {MOST_ITERATIONS} Newton "
            "steps: the point is too far from the surface or near its medial axis, or h has no zero "
            "nearby; |h| / |∇h| is still", distance)


def _capped(step, longest):
    """Newton steps no longer than `longest` (the surface's size): a far start does not fly off."""
    length = np.sqrt(dot(step, step))
    return step * np.minimum(1.0, longest / np.maximum(length, TINY))


def _check_nearest(field, q, mu, normal, hessian, columns, shape, name):
    """The converged q is a local minimum of |q − p| on M: I + μ ∇²h restricted to T_q M is
    positive definite (the second-order condition of the Lagrange system)."""
    first, second = tangent_frames(normal)

    def form(a, b):
        return dot(a, b) + mu * np.einsum("i...,ij...,j...->...", a, hessian, b)

    aa, ab, bb = form(first, first), form(first, second), form(second, second)
    fail_at(~((aa > 0) & (aa * bb - ab * ab > 0)), columns, shape, name,
            f"has no unique nearest point on {field.name}: it lies on or beyond the surface's medial "
            "axis (as the centre of a sphere or the core circle of a torus does), where the "
            "closest-point projection is not defined")


def normal_foot(field, base, offset, normal, name="tangent projection", shape=None):
    """f(x, v) of Example 15: the point x + v + s n(x) of M with the root s nearest 0 (Newton's
    method in s from 0), for base points x, tangent vectors v and unit normals n, all (3, B)."""
    tol = tolerances.PROJECTION * field.scale
    start = base + offset
    shape = shape or (start.shape[1],)
    s = np.zeros(start.shape[1])
    active = np.arange(start.shape[1])
    with np.errstate(all="ignore"):
        for _ in range(MOST_ITERATIONS):
            value, gradient = field.evaluate_with_gradient(start[:, active] + s[active] * normal[:, active])
            slope = dot(gradient, normal[:, active])
            done = np.abs(value) <= tol * np.sqrt(dot(gradient, gradient))
            active, value, slope = active[~done], value[~done], slope[~done]
            if active.size == 0:
                return start + s * normal
            fail_at(~(np.abs(slope) > field.smallest_gradient), active, shape, name,
                    "the normal line through x + v meets M tangentially or not at all: the tangent "
                    "vector is too long for the local inverse of the tangent projection")
            s[active] -= np.clip(value / slope, -field.scale, field.scale)
    fail_at(np.ones(active.size, dtype=bool), active, shape, name,
            f"no point of {field.name} found on the normal line through x + v in {MOST_ITERATIONS} Newton "
            "steps: the tangent vector is too long for the local inverse of the tangent projection")
