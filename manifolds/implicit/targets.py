"""An implicit surface as a target of the curve tools: the calls the Blender glue makes of a mesh
surface (manifolds.mesh.curves.evaluate_curve, binding, picking by rays), answered on h⁻¹(0).

Surface points are positions (3,) on M. The tools' geodesic kinds map onto M's basic functions:
Shortest, Locally Shortest and Straightest are all the intrinsic geodesic (on a smooth surface a geodesic is
straightest and locally shortest at once; log finds the shortest one between points closer than
the injectivity radius), Tangent Projection is Example 15's pair. Projection (Example 11) is there
for callers that ask for it by name.
"""

from functools import cached_property

import numpy as np

from ..errors import ManifoldError, as_float_array
from .surface import ImplicitSurface

#: Ray marching: steps per feature size, and bisection rounds once a sign change is bracketed.
RAY_STEPS_PER_FEATURE = 4
RAY_BISECTIONS = 60


class ImplicitTarget(ImplicitSurface):
    """An ImplicitSurface with the mesh surface's interface for the curve tools."""

    @property
    def should_stop(self):
        """A function another thread sets to stop work under way (as on MeshSurface): the
        geodesic integration asks it every few steps and raises Interrupted."""
        return getattr(self.function, "should_stop", None)

    @should_stop.setter
    def should_stop(self, check):
        self.function.should_stop = check

    def __init__(self, function, name=None):
        super().__init__(function)
        self.target_name = name or function.name

    @cached_property
    def straightest_geodesic(self):
        return self.geodesic

    @cached_property
    def locally_shortest_geodesic(self):
        return self.geodesic

    def positions(self, points):
        """Positions of surface points: the points themselves."""
        return np.asarray(points, dtype=np.float64)

    def normals_at(self, points):
        """Unit normals, pointing out of the solid h < 0."""
        return self.normal(points)

    def bind(self, points, name="control points"):
        """The points of M nearest to points (k, 3), for control points placed by hand: a point
        where h is flat (out of a metaball's reach) starts from the surface towards the nearest
        element instead (the function's `seeds`)."""
        points = as_float_array(points, name).reshape(-1, 3)
        inner = getattr(self.function, "inner", self.function)
        if not hasattr(inner, "seeds"):
            return self.closest_points(points, name)
        matrix = self.function.matrix if inner is not self.function else np.eye(4)
        bound = np.empty_like(points)
        for i, point in enumerate(points):
            try:
                bound[i] = self.closest_points(point[None], f"{name}[{i}]")[0]
            except ManifoldError:
                local = (point - matrix[:3, 3]) @ np.linalg.inv(matrix[:3, :3]).T
                seed = inner.seeds(local, always=True) @ matrix[:3, :3].T + matrix[:3, 3]
                bound[i] = self.closest_points(seed, f"{name}[{i}]")[0]
        return bound

    def same_component(self, points):
        """Every pair of points is joined on a connected M; shooting says so where it is not."""

    def ray_hit(self, origin, direction):
        """The first point where the ray origin + s direction (s > 0) meets M, or None: marched in
        steps of a quarter feature size across the bounding box, the first sign change of h
        bisected, then projected onto M."""
        origin = as_float_array(origin, "ray origin").reshape(3)
        direction = as_float_array(direction, "ray direction").reshape(3)
        length = np.linalg.norm(direction)
        if not length > 0:
            raise ManifoldError("ray direction: a zero vector has no direction")
        direction = direction / length
        low, high = self.function.bounds
        with np.errstate(divide="ignore", invalid="ignore"):
            near = np.where(direction != 0, (low - origin) / direction, -np.inf)
            far = np.where(direction != 0, (high - origin) / direction, np.inf)
        inside = (direction != 0) | ((origin >= low) & (origin <= high))
        if not np.all(inside):
            return None
        enter = max(0.0, float(np.max(np.minimum(near, far))))
        leave = float(np.min(np.maximum(near, far)))
        if enter > leave:
            return None
        step = self.function.feature_size / RAY_STEPS_PER_FEATURE
        s = np.arange(enter, leave + step, step)
        values = self.function.evaluate((origin[:, None] + direction[:, None] * s))
        change = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
        if change.size == 0:
            return None
        a, b = s[change[0]], s[change[0] + 1]
        value_a = values[change[0]]
        for _ in range(RAY_BISECTIONS):
            middle = 0.5 * (a + b)
            value = float(self.function.evaluate((origin + middle * direction)[:, None])[0])
            if np.sign(value) == np.sign(value_a):
                a, value_a = middle, value
            else:
                b = middle
        return self.closest_points((origin + 0.5 * (a + b) * direction)[None])[0]
