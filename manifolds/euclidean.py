"""Flat spaces: Euclidean R^m, the half-circle segment of Example 5, and the positive reals R+."""

from functools import cached_property

import numpy as np

from .basic import BasicFunction
from .errors import ManifoldError
from .space import Space, batch_shape


class Euclidean(Space):
    """R^m with f(x, v) = x + v and g(x, y) = y − x: the classical de Casteljau algorithm."""

    def __init__(self, dim=3):
        self.dim = int(dim)
        self.name = f"R^{self.dim}"
        self.point_shape = (self.dim,)

    def exp(self, x, v):
        return x + v

    def log(self, x, y):
        return y - x

    def dist(self, x, y):
        return np.linalg.norm(y - x, axis=-1)

    def geodesic_segment(self, x, y, t):
        return x + self.expand(t) * (y - x)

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
    Points are plain numbers (point shape ())."""

    name = "R+"
    point_shape = ()

    def conditions(self, x):
        yield "x > 0", np.where(x > 0, 0.0, np.inf)

    def exp(self, x, v):
        return x * np.exp(v / x)

    def log(self, x, y):
        return x * np.log(y / x)

    def dist(self, x, y):
        return np.abs(np.log(y / x))

    def geodesic_segment(self, x, y, t):
        return x * (y / x) ** np.asarray(t)

    def random(self, rng, size=()):
        return np.exp(rng.normal(size=batch_shape(size)))

    def random_tangent(self, rng, x, scale=1.0):
        return scale * x * rng.normal(size=np.shape(x))
