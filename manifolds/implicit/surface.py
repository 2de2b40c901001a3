"""An implicit surface M = h⁻¹(0) as a space of the engine (Example 11, Example 15).

Points are positions (..., 3) on M; tangent vectors are ambient vectors (..., 3) orthogonal to ∇h.
Three basic functions:

- `geodesic`: Φ_t(x, y) = exp(x, t log(x, y)) with the intrinsic exp (the geodesic equation
  integrated on M) and log by shooting (Example 15 on M; geodesics.py);
- `projection`: Φ_t(x, y) = proj((1 − t) x + t y), the closest-point projection of the chord
  (Example 11 with the linear Φ′: H⁻¹ is the projection, defined inside the surface's reach);
- `tangent_projection`: Example 15's pair with n = ∇h / |∇h|: g(x, y) = the tangent part of y − x,
  f(x, v) = the point of M on the normal line through x + v nearest to it.

log(x, y) is defined while shooting from x reaches y without passing a conjugate point (for
points closer than the injectivity radius: the feature size, roughly); the projection is defined
while the chord stays inside the reach (it does not cross the medial axis).
"""

from functools import cached_property

import numpy as np

from .. import tolerances
from ..basic import BasicFunction, dynamical
from ..errors import ManifoldError, as_float_array, check_trailing_shape
from ..space import Space, batch_shape
from . import geodesics, projection
from .projection import check_regular, dot


def _columns(array):
    """(..., 3) → (3, B) and the batch shape."""
    return np.moveaxis(array, -1, 0).reshape(3, -1), array.shape[:-1]


def _points(columns, shape):
    return np.moveaxis(columns.reshape((3,) + tuple(shape)), 0, -1)


class ImplicitSurface(Space):
    """The surface h⁻¹(0) of an ImplicitFunction `function` (see manifolds.implicit.functions)."""

    point_shape = (3,)

    def __init__(self, function):
        self.function = function
        self.name = f"surface {function.name} = 0"

    @property
    def scale(self):
        return self.function.scale

    # -- membership ---------------------------------------------------------------------------
    def _offsets(self, x):
        """|h| / |∇h| relative to the size (the distance to M to first order) and |∇h|."""
        columns, shape = _columns(np.asarray(x, dtype=np.float64))
        with np.errstate(all="ignore"):
            value, gradient = self.function.evaluate_with_gradient(columns)
            length = np.sqrt(dot(gradient, gradient))
            return (np.abs(value) / length / self.scale).reshape(shape), length.reshape(shape)

    def conditions(self, x):
        offset, length = self._offsets(x)
        yield (f"∇h(x) ≠ 0 (a singular point of {self.function.name}, where the surface has no normal)",
               np.where(length > self.function.smallest_gradient, 0.0, np.inf))
        yield "h(x) = 0 (|h| / |∇h| relative to the surface's size)", np.where(np.isfinite(offset), offset, np.inf)

    def project(self, x):
        return self.closest_points(x)

    def closest_points(self, points, name="points"):
        """The nearest points of M (..., 3) to any points (..., 3) within the surface's reach, by
        Newton's method (tolerances.PROJECTION of the size); ManifoldError where it fails."""
        array = as_float_array(points, name)
        check_trailing_shape(array, (3,), name, "R³")
        columns, shape = _columns(array)
        return _points(projection.closest_points(self.function, columns, name, shape or (1,)), shape)

    def normal(self, x):
        """Unit normals ∇h / |∇h| (..., 3) at points (..., 3); ManifoldError where ∇h = 0."""
        columns, shape = _columns(np.asarray(x, dtype=np.float64))
        _, gradient = self.function.evaluate_with_gradient(columns)
        length = check_regular(self.function, gradient, "points", shape=shape or (1,))
        return _points(gradient / length, shape)

    def to_tangent(self, x, v):
        """The part of ambient vectors v (..., 3) tangent to M at x (..., 3)."""
        n = self.normal(x)
        v = np.broadcast_to(np.asarray(v, dtype=np.float64), np.shape(n))
        return v - np.sum(v * n, axis=-1, keepdims=True) * n

    # -- intrinsic geodesics ------------------------------------------------------------------
    def _flow(self, x, v, name):
        x, v = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(v, dtype=np.float64))
        shape = x.shape[:-1]
        xc, _ = _columns(x)
        vc, _ = _columns(self.to_tangent(x, v))
        end, speed, _ = geodesics.flow(self.function, xc, vc, name, shape or (1,))
        return _points(end, shape), _points(speed, shape)

    def exp(self, x, v):
        """The end exp(x, v) of the geodesic from x with initial velocity v (its part tangent to M),
        integrated on M (geodesics.flow): (..., 3)."""
        return self._flow(x, v, "exp")[0]

    def geodesic_flow(self, x, v):
        """exp(x, v) and the geodesic's velocity there (parallel transport of v along it)."""
        return self._flow(x, v, "exp")

    def log(self, x, y):
        """The tangent vector v at x (..., 3) with exp(x, v) = y, by shooting; 0 where y = x.
        Pairs that repeat (as along the first level of the de Casteljau triangle) are solved once."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        shape = x.shape[:-1]
        pairs = np.concatenate([x, y], axis=-1).reshape(-1, 6)
        unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        ux, uy = unique[:, :3].T.copy(), unique[:, 3:].T.copy()
        chord = np.sqrt(dot(uy - ux, uy - ux))
        moving = chord > tolerances.SHOOTING * self.scale
        v = np.zeros_like(ux)
        if np.any(moving):
            _, gradient = self.function.evaluate_with_gradient(ux[:, moving])
            length = check_regular(self.function, gradient, "log(x, y)")
            v[:, moving], _ = geodesics.shoot(self.function, ux[:, moving], uy[:, moving], gradient / length,
                                              "log(x, y)")
        return v.T[inverse].reshape(shape + (3,))

    def dist(self, x, y):
        """The length of the geodesic log finds (the shortest one for points closer than the
        injectivity radius)."""
        return np.linalg.norm(self.log(x, y), axis=-1)

    def geodesic_segment(self, x, y, t):
        """Φ_t(x, y) = exp(x, t log(x, y)) (Example 15 on M). Where the pairs are mostly distinct
        and t lies in [0, 1] (the de Casteljau triangle's upper levels), the shooting integration
        that finds log(x, y) stops over at t and gives the point itself; where pairs repeat (its
        first level), log is solved once per pair and exp run per t."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        t = np.broadcast_to(np.asarray(t, dtype=np.float64), x.shape[:-1])
        pairs = np.concatenate([x, y], axis=-1).reshape(-1, 6)
        distinct = len(np.unique(pairs, axis=0))
        if 2 * distinct <= len(pairs) or np.any(t < 0) or np.any(t > 1):
            return self.exp(x, t[..., None] * self.log(x, y))
        shape = x.shape[:-1]
        xc, _ = _columns(x)
        yc, _ = _columns(y)
        tc = t.reshape(-1)
        out = xc.copy()
        moving = (np.sqrt(dot(yc - xc, yc - xc)) > tolerances.SHOOTING * self.scale) & (tc > 0)
        if np.any(moving):
            _, gradient = self.function.evaluate_with_gradient(xc[:, moving])
            length = check_regular(self.function, gradient, "geodesic(x, y)")
            _, out[:, moving] = geodesics.shoot(self.function, xc[:, moving], yc[:, moving], gradient / length,
                                                "geodesic(x, y)", stop=tc[moving])
        return _points(out, shape)

    # -- Example 11: the projection of the chord -------------------------------------------------
    def projection_segment(self, x, y, t):
        """Φ_t(x, y) = proj((1 − t) x + t y) (Example 11, H⁻¹ = the closest-point projection)."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        t = self.expand(t)
        return self.closest_points((1.0 - t) * x + t * y, "Φ_t(x, y) = proj((1 − t) x + t y)")

    @cached_property
    def projection(self):
        return BasicFunction(self.projection_segment, self, "projection", symmetric=True)

    # -- Example 15: the tangent-plane pair -----------------------------------------------------
    def tangent_projection_log(self, x, y):
        """g(x, y): the part of y − x tangent to M at x."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        return self.to_tangent(x, y - x)

    def tangent_projection_exp(self, x, v):
        """f(x, v): the point of M on the normal line through x + v nearest to x + v (Newton)."""
        x, v = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(v, dtype=np.float64))
        shape = x.shape[:-1]
        n = self.normal(x)
        columns = [_columns(a)[0] for a in (x, v, n)]
        return _points(projection.normal_foot(self.function, *columns, shape=shape or (1,)), shape)

    @cached_property
    def tangent_projection(self):
        return dynamical(self.tangent_projection_exp, self.tangent_projection_log, self, "tangent projection")

    # -- random data for tests ----------------------------------------------------------------
    def random(self, rng, size=()):
        """Points of M: uniform points of the bounding box (widened by a tenth), projected, keeping
        those whose projection is defined."""
        shape = batch_shape(size)
        count = int(np.prod(shape, dtype=int))
        low, high = self.function.bounds
        margin = 0.1 * (high - low)
        found = []
        for _ in range(200):
            if sum(len(f) for f in found) >= count:
                break
            for point in rng.uniform(low - margin, high + margin, size=(max(8, count), 3)):
                try:
                    found.append(self.closest_points(point[None])[0][None])
                except ManifoldError:
                    continue
        else:
            raise ManifoldError(f"{self.name}: no point found to project onto the surface")
        return np.concatenate(found)[:count].reshape(shape + (3,))

    def random_tangent(self, rng, x, scale=1.0):
        return scale * self.to_tangent(x, rng.normal(size=np.shape(x)))


def surface(function):
    """The ImplicitSurface of an implicit function."""
    return ImplicitSurface(function)

