"""Numerical helpers for the engine tests."""

import numpy as np


def relative_error(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


def derivative(curve, t, step=2e-5):
    """d/dt of curve(t) (a function of a 1-D parameter array) by second-order differences,
    one-sided at the ends of [0, 1]."""
    if t - step < 0:
        a, b, c = curve(np.array([t, t + step, t + 2 * step]))
        return (-3 * a + 4 * b - c) / (2 * step)
    if t + step > 1:
        a, b, c = curve(np.array([t - 2 * step, t - step, t]))
        return (a - 4 * b + 3 * c) / (2 * step)
    a, b = curve(np.array([t - step, t + step]))
    return (b - a) / (2 * step)


def nearest_on_segment(phi, x, y, points, iterations=90):
    """For each of `points` (k, *S), the smallest ambient distance to the segment Φ_u(x, y),
    u ∈ [0, 1], by golden-section search (the distance is unimodal along a simple segment near it)."""
    k = len(points)
    low, high = np.zeros(k), np.ones(k)
    ratio = (np.sqrt(5) - 1) / 2
    xb, yb = np.broadcast_to(x, points.shape), np.broadcast_to(y, points.shape)

    def gap(u):
        diff = phi(xb, yb, u) - points
        return np.sqrt(np.sum(diff.reshape(k, -1) ** 2, axis=1))

    for _ in range(iterations):
        a = high - ratio * (high - low)
        b = low + ratio * (high - low)
        left = gap(a) < gap(b)
        high = np.where(left, b, high)
        low = np.where(left, low, a)
    return gap(0.5 * (low + high))


def max_residual(space, points):
    worst = 0.0
    for _, residual in space.conditions(np.asarray(points)):
        worst = max(worst, float(np.max(residual)))
    return worst
