"""The interface every space offers (pymanopt / geomstats style), vectorised over leading axes.

Points have shape ``(..., *point_shape)``; tangent vectors use the same shape (ambient vectors for
spheres, Lie-algebra matrices for groups, symmetric matrices for SPD). The identity that ties the
maps together, ``exp(x, log(x, y)) == y``, holds wherever ``log`` is defined; each space says where
that domain ends.
"""

from functools import cached_property

import numpy as np

from . import tolerances
from .basic import BasicFunction
from .errors import as_float_array, check_trailing_shape, fail_where


def batch_shape(size):
    """A `size` argument (int or tuple) as a shape tuple."""
    return (int(size),) if np.isscalar(size) else tuple(int(n) for n in size)


class Space:
    name = "space"
    point_shape = ()

    @property
    def point_ndim(self):
        return len(self.point_shape)

    @property
    def point_size(self):
        return int(np.prod(self.point_shape, dtype=int))

    def expand(self, t):
        """`t` of batch shape, with axes appended so it broadcasts against points or vectors."""
        t = np.asarray(t, dtype=np.float64)
        return t.reshape(t.shape + (1,) * self.point_ndim)

    # -- the Riemannian (or group) structure --------------------------------------------------
    def exp(self, x, v):
        raise NotImplementedError

    def log(self, x, y):
        raise NotImplementedError

    def dist(self, x, y):
        raise NotImplementedError

    def geodesic_segment(self, x, y, t):
        """Φ_t(x, y) = exp(x, t log(x, y)); spaces override it with a faster closed form."""
        return self.exp(x, self.expand(t) * self.log(x, y))

    @cached_property
    def geodesic(self):
        """The geodesic basic function (Definition 6 with f = exp, g = log; Example 15)."""
        return BasicFunction(
            self.geodesic_segment, self, "geodesic", symmetric=True, f=self.exp, g=self.log)

    def reflect(self, center, x):
        """The geodesic symmetry s_c(x) = exp(c, −log(c, x)) = Φ_2(x, c): x mirrored through c
        along their geodesic (spaces override it with a closed form)."""
        return self.exp(center, -self.log(center, x))

    def tangent_to_ambient(self, x, v):
        """The velocity d/ds exp(x, s v) at s = 0 in ambient coordinates (v itself, or x v on a
        matrix group)."""
        return v

    # -- membership -------------------------------------------------------------------------
    def conditions(self, x):
        """Yield ``(condition, residual)`` pairs: each residual array (batch shape) must stay at or
        below the tolerance for `x` to be on the manifold; a strict condition that has no tolerance
        (det > 0, eigenvalues > 0) reports 0 where it holds and inf where it fails."""
        return iter(())

    def project(self, x):
        """The nearest point of the manifold to an `x` already within tolerance."""
        return x

    def check(self, points, name="points", tol=tolerances.MEMBERSHIP):
        """Validate `points` and return them projected onto the manifold (float64).

        Raises ManifoldError naming `name`, the first offending index and the broken condition.
        """
        array = as_float_array(points, name)
        check_trailing_shape(array, self.point_shape, name, self.name)
        with np.errstate(over="ignore", invalid="ignore"):  # huge entries give an inf residual
            for condition, residual in self.conditions(array):
                fail_where(~(residual <= tol), name, f"must satisfy {condition} (tolerance {tol:g})", residual)
        return self.project(array)

    def contains(self, points, tol=tolerances.MEMBERSHIP):
        """Boolean array (batch shape): which points lie on the manifold within `tol` (complex
        entries count as off it unless their imaginary parts are 0)."""
        array = np.asarray(points)
        real = np.ones(array.shape[:array.ndim - self.point_ndim], dtype=bool)
        if np.iscomplexobj(array):
            real = np.all((array.imag == 0).reshape(real.shape + (-1,)), axis=-1)
            array = array.real
        array = np.asarray(array, dtype=np.float64)
        ok = real & self.representable(array)
        with np.errstate(all="ignore"):
            # non-finite points are already out; zeros stand in for them so no condition sees a nan
            for _, residual in self.conditions(np.where(ok.reshape(ok.shape + (1,) * self.point_ndim),
                                                        array, 0.0)):
                ok &= residual <= tol
        return ok

    def representable(self, x):
        """Boolean array (batch shape): which points float64 holds (all coordinates finite; spaces
        whose points can also underflow out of them say so)."""
        x = np.asarray(x)
        return np.all(np.isfinite(x.reshape(x.shape[:x.ndim - self.point_ndim] + (-1,))), axis=-1)

    # -- random data for tests --------------------------------------------------------------
    def random(self, rng, size=()):
        raise NotImplementedError

    def random_tangent(self, rng, x, scale=1.0):
        raise NotImplementedError

    def __repr__(self):
        return f"<{self.name}>"
