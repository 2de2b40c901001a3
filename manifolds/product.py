"""Product spaces M_1 × … × M_k: a point is the concatenation of its flattened factors, so that
the de Casteljau engine sees one array of shape (..., D) with D = Σ size(M_i)."""

import numpy as np

from .basic import BasicFunction
from .errors import ManifoldError, check_trailing_shape
from .space import Space


class Product(Space):
    def __init__(self, *factors):
        if len(factors) < 1 or not all(isinstance(f, Space) for f in factors):
            raise ManifoldError("Product needs one or more spaces")
        self.factors = tuple(factors)
        self.name = " × ".join(f.name for f in factors)
        sizes = [f.point_size for f in factors]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self.point_shape = (int(self.offsets[-1]),)

    def split(self, x):
        """The factors of points ``(..., D)``, each reshaped to ``(..., *factor.point_shape)``
        (an empty batch gives empty factors)."""
        x = np.asarray(x, dtype=np.float64)
        check_trailing_shape(x, self.point_shape, "points", self.name)
        batch = x.shape[:-1]
        return [x[..., a:b].reshape(batch + f.point_shape)
                for f, a, b in zip(self.factors, self.offsets[:-1], self.offsets[1:])]

    def join(self, parts):
        """Inverse of split: factor arrays with a common batch shape to ``(..., D)``."""
        if len(parts) != len(self.factors):
            raise ManifoldError(f"join: expected {len(self.factors)} factor arrays for {self.name}, got {len(parts)}")
        parts = [np.asarray(p, dtype=np.float64) for p in parts]
        for i, (f, p) in enumerate(zip(self.factors, parts)):
            check_trailing_shape(p, f.point_shape, f"factor {i}", f.name)
        batch = np.broadcast_shapes(*(p.shape[:p.ndim - f.point_ndim] for f, p in zip(self.factors, parts)))
        return np.concatenate([np.broadcast_to(p, batch + f.point_shape).reshape(batch + (f.point_size,))
                               for f, p in zip(self.factors, parts)], axis=-1)

    def _map(self, method, *arrays):
        return [getattr(f, method)(*args) for f, *args in zip(self.factors, *map(self.split, arrays))]

    def representable(self, x):
        ok = super().representable(x)
        for factor, part in zip(self.factors, self.split(x)):
            ok = ok & factor.representable(part)
        return ok

    def conditions(self, x):
        for i, (factor, part) in enumerate(zip(self.factors, self.split(x))):
            for condition, residual in factor.conditions(part):
                yield f"factor {i} ({factor.name}): {condition}", residual

    def project(self, x):
        return self.join(self._map("project", x))

    def exp(self, x, v):
        return self.join(self._map("exp", x, v))

    def log(self, x, y):
        return self.join(self._map("log", x, y))

    def dist(self, x, y):
        return np.sqrt(sum(d ** 2 for d in self._map("dist", x, y)))

    def tangent_to_ambient(self, x, v):
        return self.join(self._map("tangent_to_ambient", x, v))

    def combine(self, *basics):
        """The product basic function (Φ¹, …, Φᵏ) of one basic function per factor."""
        if len(basics) != len(self.factors) or any(b.space is not f for b, f in zip(basics, self.factors)):
            raise ManifoldError("combine: give one basic function per factor, on that factor's space object")

        def segment(x, y, t):
            return self.join([b(px, py, t) for b, px, py in zip(basics, self.split(x), self.split(y))])

        f = g = None
        if all(b.dynamical for b in basics):
            def f(x, v):
                return self.join([b.f(px, pv) for b, px, pv in zip(basics, self.split(x), self.split(v))])

            def g(x, y):
                return self.join([b.g(px, py) for b, px, py in zip(basics, self.split(x), self.split(y))])

        return BasicFunction(segment, self, " × ".join(b.name for b in basics),
                             symmetric=all(b.symmetric for b in basics), f=f, g=g)

    def geodesic_segment(self, x, y, t):
        return self.join([f.geodesic(px, py, t) for f, px, py in zip(self.factors, self.split(x), self.split(y))])

    def random(self, rng, size=()):
        return self.join([f.random(rng, size) for f in self.factors])

    def random_tangent(self, rng, x, scale=1.0):
        return self.join([f.random_tangent(rng, p, scale) for f, p in zip(self.factors, self.split(x))])
