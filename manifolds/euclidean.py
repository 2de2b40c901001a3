"""Flat spaces: Euclidean R^m, the half-circle segment of Example 5, and the positive reals R+."""

from functools import cached_property

import numpy as np

from .basic import BasicFunction
from .errors import ManifoldError, as_count
from .space import Space, batch_shape


def scaled_norm(d, axis=-1):
    """|d| along `axis` without overflow or underflow of the squares (|d| itself may still exceed
    float64, which gives inf)."""
    scale = np.max(np.abs(d), axis=axis, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = np.where(scale > 0, d / np.where(np.isfinite(scale), scale, 1.0), 0.0)
    return np.squeeze(scale, axis=axis) * np.sqrt(np.sum(unit * unit, axis=axis))


class Euclidean(Space):
    """R^m with f(x, v) = x + v and g(x, y) = y − x: the classical de Casteljau algorithm.

    The segment is (1 − t) x + t y, which stays finite for any finite x, y and t in [0, 1] (the form
    x + t (y − x) overflows for points beyond ±9e307); log and dist overflow only where the true
    value exceeds float64."""

    def __init__(self, dim=3):
        self.dim = as_count(dim, "Euclidean dimension", 1)
        self.name = f"R^{self.dim}"
        self.point_shape = (self.dim,)

    def exp(self, x, v):
        return x + v

    def log(self, x, y):
        return y - x

    def reflect(self, center, x):
        return 2.0 * center - x

    def dist(self, x, y):
        with np.errstate(over="ignore", invalid="ignore"):
            return scaled_norm(np.asarray(y, dtype=np.float64) - x)

    def geodesic_segment(self, x, y, t):
        t = self.expand(t)
        return (1.0 - t) * x + t * y

    @cached_property
    def half_circle(self):
        """Example 5 (R² only): Φ_t(x, y) runs along the circle with diameter [x, y], clockwise.
        A basic function that is neither dynamical nor symmetric."""
        if self.dim != 2:
            raise ManifoldError(f"the half-circle segment of Example 5 lives in R^2, not {self.name}")

        def segment(x, y, t):
            angle = np.pi * np.asarray(t, dtype=np.float64)
            c, s = np.cos(angle), np.sin(angle)
            d = x - y
            rotated = np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)
            return 0.5 * ((x + y) + rotated)

        return BasicFunction(segment, self, "half circle")

    def random(self, rng, size=()):
        return rng.normal(size=batch_shape(size) + (self.dim,))

    def random_tangent(self, rng, x, scale=1.0):
        return scale * rng.normal(size=np.shape(x))


class PositiveReals(Space):
    """R+ with the geometry of SPD(1): exp(x, v) = x e^{v/x}, geodesics x^{1-t} y^t.
    Points are plain numbers (point shape ()). Everything goes through logarithms, so points from
    1e-308 to 1e308 work together (y / x would overflow)."""

    name = "R+"
    point_shape = ()

    def conditions(self, x):
        yield "x > 0", np.where(x > 0, 0.0, np.inf)

    def representable(self, x):
        return np.isfinite(x) & (np.asarray(x) > 0)

    def exp(self, x, v):
        return np.exp(np.log(x) + v / x)

    def log(self, x, y):
        return x * (np.log(y) - np.log(x))

    def dist(self, x, y):
        return np.abs(np.log(y) - np.log(x))

    def geodesic_segment(self, x, y, t):
        """x e^{t L} up to t = 1/2 and y e^{−(1 − t) L} after, L = log y − log x: exact at both
        ends, and no intermediate overflows unless the result does."""
        t = np.asarray(t, dtype=np.float64)
        spread = np.log(y) - np.log(x)
        return np.where(t <= 0.5, x * np.exp(t * spread), y * np.exp((t - 1.0) * spread))

    def random(self, rng, size=()):
        return np.exp(rng.normal(size=batch_shape(size)))

    def random_tangent(self, rng, x, scale=1.0):
        return scale * x * rng.normal(size=np.shape(x))
