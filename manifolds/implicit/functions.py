"""Implicit functions h: R³ → R whose zero set M = h⁻¹(0) is a surface (Example 11), with their
gradients and Hessians; the ready-made ones of the sphere, the ellipsoid and the torus of Fig. 1.

Internally every function is evaluated on coordinate-first arrays ``p`` of shape ``(3, ...)``
(``p[0], p[1], p[2]`` are x, y, z): a field is a handful of numpy operations on whole rows, which
is what keeps the geodesic integrator fast. The public calls ``h(points)`` and
``h.gradient(points)`` take the usual ``(..., 3)``.
"""

import numpy as np

from .. import tolerances
from ..errors import ManifoldError, as_float_array, check_trailing_shape

TINY = np.finfo(float).tiny


def as_box(bounds, name="bounds"):
    """A box ``(2, 3)`` (lowest and highest corner) with positive extent along every axis."""
    box = as_float_array(bounds, name)
    if box.shape != (2, 3) or np.any(box[1] <= box[0]):
        raise ManifoldError(f"{name}: expected the lowest and highest corner of a box, (2, 3) with "
                            f"low < high on every axis, got {box.tolist() if box.size <= 6 else box.shape}")
    return box


class ImplicitFunction:
    """A smooth h: R³ → R and the surface h⁻¹(0), which should be a regular level (∇h ≠ 0 on it).

    Subclasses give `evaluate(p)`; `evaluate_with_gradient(p)` and `hessian(p)` default to central
    differences (steps tolerances.GRADIENT_STEP and HESSIAN_STEP times the size).

    bounds: a box (2, 3) holding the surface (random points; the size that scales tolerances).
    feature_size: a length no larger than the surface's smallest radius of curvature, roughly; the
    geodesic integrator takes steps of a fraction of it.
    value_scale: the size of h's values near the surface, against which a gradient counts as zero.
    """

    def __init__(self, bounds, feature_size, value_scale=1.0, name="h"):
        self.bounds = as_box(bounds)
        self.feature_size = float(feature_size)
        self.value_scale = float(value_scale)
        self.name = name
        if not self.feature_size > 0 or not self.value_scale > 0:
            raise ManifoldError(f"{name}: feature size and value scale must be positive, got "
                                f"{self.feature_size:g} and {self.value_scale:g}")

    @property
    def scale(self):
        """The diagonal of the bounding box: the length tolerances are relative to."""
        return float(np.linalg.norm(self.bounds[1] - self.bounds[0]))

    @property
    def smallest_gradient(self):
        """|∇h| at or below this is a singular point (∇h = 0) to rounding."""
        return tolerances.SINGULAR_GRADIENT * self.value_scale / self.scale

    # -- coordinate-first evaluation ---------------------------------------------------------
    def evaluate(self, p):
        raise NotImplementedError

    def evaluate_with_gradient(self, p):
        """(h, ∇h) at p (3, ...): shapes (...) and (3, ...)."""
        step = tolerances.GRADIENT_STEP * self.scale
        offsets = np.concatenate([np.zeros((1, 3)), step * np.kron(np.eye(3), [[1.0], [-1.0]])])
        shifted = p[:, None] + offsets.T.reshape((3, 7) + (1,) * (p.ndim - 1))
        values = self.evaluate(shifted)
        gradient = (values[1::2] - values[2::2]) / (2.0 * step)
        return values[0], gradient

    def hessian(self, p):
        """∇²h at p (3, ...): shape (3, 3, ...), by central differences of the gradient."""
        step = tolerances.HESSIAN_STEP * self.scale
        offsets = step * np.kron(np.eye(3), [[1.0], [-1.0]])
        shifted = p[:, None] + offsets.T.reshape((3, 6) + (1,) * (p.ndim - 1))
        _, gradient = self.evaluate_with_gradient(shifted)
        second = (gradient[:, 0::2] - gradient[:, 1::2]) / (2.0 * step)
        return 0.5 * (second + np.swapaxes(second, 0, 1))

    # -- the usual point layout ---------------------------------------------------------------
    def _coordinates(self, points, name):
        array = as_float_array(points, name)
        check_trailing_shape(array, (3,), name, "R³")
        return np.moveaxis(array, -1, 0)

    def __call__(self, points):
        """h at points (..., 3): shape (...)."""
        with np.errstate(all="ignore"):
            return self.evaluate(self._coordinates(points, "points"))

    def gradient(self, points):
        """∇h at points (..., 3): shape (..., 3)."""
        with np.errstate(all="ignore"):
            return np.moveaxis(self.evaluate_with_gradient(self._coordinates(points, "points"))[1], 0, -1)

    def __repr__(self):
        return f"<ImplicitFunction {self.name}>"


class CallableFunction(ImplicitFunction):
    """h from Python callables of the three coordinate arrays: value(x, y, z) and, optionally,
    gradient(x, y, z) → (hx, hy, hz) and hessian(x, y, z) → 3 × 3 nested rows."""

    def __init__(self, value, gradient=None, hessian=None, **kwargs):
        super().__init__(**kwargs)
        self._value, self._gradient, self._hessian = value, gradient, hessian

    def evaluate(self, p):
        return np.broadcast_to(np.asarray(self._value(p[0], p[1], p[2]), dtype=np.float64), p.shape[1:])

    def evaluate_with_gradient(self, p):
        if self._gradient is None:
            return super().evaluate_with_gradient(p)
        parts = self._gradient(p[0], p[1], p[2])
        return self.evaluate(p), np.stack([np.broadcast_to(np.asarray(g, dtype=np.float64), p.shape[1:])
                                           for g in parts])

    def hessian(self, p):
        if self._hessian is None:
            return super().hessian(p)
        rows = self._hessian(p[0], p[1], p[2])
        return np.stack([np.stack([np.broadcast_to(np.asarray(h, dtype=np.float64), p.shape[1:])
                                   for h in row]) for row in rows])


def _positive(value, name):
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        raise ManifoldError(f"{name}: must be a positive length, got {value:g}")
    return value


class SphereFunction(ImplicitFunction):
    """h = |p − c|² − r²."""

    def __init__(self, radius=1.0, centre=(0.0, 0.0, 0.0)):
        self.radius = _positive(radius, "radius")
        self.centre = as_float_array(centre, "centre").reshape(3)
        super().__init__(np.stack([self.centre - self.radius, self.centre + self.radius]),
                         feature_size=self.radius, value_scale=self.radius ** 2,
                         name=f"sphere(r={self.radius:g})")

    def _offset(self, p):
        return p - self.centre.reshape((3,) + (1,) * (p.ndim - 1))

    def evaluate(self, p):
        d = self._offset(p)
        return d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - self.radius ** 2

    def evaluate_with_gradient(self, p):
        d = self._offset(p)
        return d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - self.radius ** 2, 2.0 * d

    def hessian(self, p):
        return np.broadcast_to((2.0 * np.eye(3)).reshape((3, 3) + (1,) * (p.ndim - 1)), (3, 3) + p.shape[1:])


class EllipsoidFunction(ImplicitFunction):
    """h = Σ ((p − c)_i / a_i)² − 1, semi-axes a along x, y, z."""

    def __init__(self, radii=(1.0, 1.0, 1.0), centre=(0.0, 0.0, 0.0)):
        radii = as_float_array(radii, "radii").reshape(-1)
        if radii.shape != (3,):
            raise ManifoldError(f"radii: expected three semi-axes, got {radii.shape[0]}")
        self.radii = np.array([_positive(a, f"radii[{i}]") for i, a in enumerate(radii)])
        self.centre = as_float_array(centre, "centre").reshape(3)
        super().__init__(np.stack([self.centre - self.radii, self.centre + self.radii]),
                         feature_size=self.radii.min() ** 2 / self.radii.max(), value_scale=1.0,
                         name="ellipsoid({:g}, {:g}, {:g})".format(*self.radii))
        self._weights = (1.0 / self.radii ** 2).reshape(3, 1)

    def _scaled(self, p):
        d = p - self.centre.reshape((3,) + (1,) * (p.ndim - 1))
        return d, d * self._weights.reshape((3,) + (1,) * (p.ndim - 1))

    def evaluate(self, p):
        d, w = self._scaled(p)
        return d[0] * w[0] + d[1] * w[1] + d[2] * w[2] - 1.0

    def evaluate_with_gradient(self, p):
        d, w = self._scaled(p)
        return d[0] * w[0] + d[1] * w[1] + d[2] * w[2] - 1.0, 2.0 * w

    def hessian(self, p):
        return np.broadcast_to(np.diag(2.0 / self.radii ** 2).reshape((3, 3) + (1,) * (p.ndim - 1)),
                               (3, 3) + p.shape[1:])


class TorusFunction(ImplicitFunction):
    """The ring torus of Fig. 1 round the z axis: h = (ρ − R)² + z² − r², ρ = √(x² + y²), with
    R > r > 0 (as Blender's torus primitive: major radius R, minor radius r). |∇h| = 2r on M.
    Off M, h is not differentiable on the z axis and ∇h vanishes on the core circle ρ = R, z = 0."""

    def __init__(self, major=1.0, minor=0.25):
        self.major, self.minor = _positive(major, "major radius"), _positive(minor, "minor radius")
        if not self.minor < self.major:
            raise ManifoldError(f"minor radius: must be smaller than the major radius for a ring torus "
                                f"(got {self.minor:g} ≥ {self.major:g}); otherwise the torus has singular points")
        reach = self.major + self.minor
        super().__init__([[-reach, -reach, -self.minor], [reach, reach, self.minor]],
                         feature_size=self.minor, value_scale=self.minor ** 2,
                         name=f"torus(R={self.major:g}, r={self.minor:g})")

    def _radial(self, p):
        rho = np.sqrt(p[0] * p[0] + p[1] * p[1])
        return rho, rho - self.major

    def evaluate(self, p):
        _, d = self._radial(p)
        return d * d + p[2] * p[2] - self.minor ** 2

    def evaluate_with_gradient(self, p):
        rho, d = self._radial(p)
        ratio = 2.0 * d / np.maximum(rho, TINY)
        gradient = np.empty_like(p)
        np.multiply(ratio, p[0], out=gradient[0])
        np.multiply(ratio, p[1], out=gradient[1])
        np.multiply(2.0, p[2], out=gradient[2])
        return d * d + p[2] * p[2] - self.minor ** 2, gradient

    def hessian(self, p):
        rho = np.maximum(self._radial(p)[0], TINY)
        k = 2.0 * self.major / rho ** 3
        base = 2.0 - 2.0 * self.major / rho
        out = np.zeros((3, 3) + p.shape[1:])
        out[0, 0] = base + k * p[0] * p[0]
        out[1, 1] = base + k * p[1] * p[1]
        out[0, 1] = out[1, 0] = k * p[0] * p[1]
        out[2, 2] = 2.0
        return out


class TransformedFunction(ImplicitFunction):
    """h ∘ A⁻¹ for an invertible affine map A (4 × 4, e.g. an object's matrix_world): the surface
    A(M). Gradients transform by A⁻ᵀ, Hessians by A⁻ᵀ H A⁻¹."""

    def __init__(self, inner, matrix):
        matrix = as_float_array(matrix, "matrix")
        if matrix.shape != (4, 4) or np.any(matrix[3] != [0, 0, 0, 1]):
            raise ManifoldError(f"matrix: expected an affine 4 × 4 matrix (last row 0, 0, 0, 1), got {matrix.shape}")
        linear = matrix[:3, :3]
        singular = np.linalg.svd(linear, compute_uv=False)
        if not singular[-1] > tolerances.SINGULAR * singular[0]:
            raise ManifoldError("matrix: its 3 × 3 part is singular (a zero scale), so the surface is flat")
        self.inner, self.matrix = inner, matrix
        self._inverse = np.linalg.inv(linear)
        corners = np.array(np.meshgrid(*inner.bounds.T, indexing="ij")).reshape(3, -1).T
        placed = corners @ linear.T + matrix[:3, 3]
        super().__init__(np.stack([placed.min(axis=0), placed.max(axis=0)]),
                         feature_size=inner.feature_size * singular[-1], value_scale=inner.value_scale,
                         name=f"{inner.name} transformed")

    def _local(self, p):
        shape = (3,) + (1,) * (p.ndim - 1)
        return np.tensordot(self._inverse, p - self.matrix[:3, 3].reshape(shape), axes=1)

    def evaluate(self, p):
        return self.inner.evaluate(self._local(p))

    def evaluate_with_gradient(self, p):
        value, gradient = self.inner.evaluate_with_gradient(self._local(p))
        return value, np.tensordot(self._inverse.T, gradient, axes=1)

    def hessian(self, p):
        inner = self.inner.hessian(self._local(p))
        return np.einsum("ai,ij...,jb->ab...", self._inverse.T, inner, self._inverse)


def sphere(radius=1.0, centre=(0.0, 0.0, 0.0)):
    return SphereFunction(radius, centre)


def ellipsoid(radii=(1.0, 1.0, 1.0), centre=(0.0, 0.0, 0.0)):
    return EllipsoidFunction(radii, centre)


def torus(major=1.0, minor=0.25):
    return TorusFunction(major, minor)


def transformed(function, matrix):
    """`function`'s surface moved by the affine 4 × 4 `matrix` (an object's matrix_world)."""
    return TransformedFunction(function, matrix)


def from_callables(value, gradient=None, hessian=None, *, bounds, feature_size, value_scale=1.0, name="h"):
    """An implicit function from Python callables of x, y, z arrays (see CallableFunction); the
    gradient and Hessian by central differences where not given."""
    return CallableFunction(value, gradient, hessian, bounds=bounds, feature_size=feature_size,
                            value_scale=value_scale, name=name)
