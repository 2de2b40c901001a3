"""Blender's metaball field as an implicit function: the surface a metaball object shows.

Blender (blenkernel mball_tessellate.cc, `densfunc` and `metaball`) polygonises the level set
h(p) = threshold − Σ_i s_i (1 − |d_i(p)|² / R_i²)³₊ of its elements i, where d_i(p) is p in the
element's frame (translation, then the rotation of its quaternion), for an ellipsoid divided by its
size_x, size_y, size_z, for a capsule, plane or cube the offset from the segment, rectangle or box
of half-sizes size_x (, size_y (, size_z)) — and s_i is the stiffness (at most 10; negative for a
negative element). h < 0 inside. The field is C¹ everywhere and smooth away from the elements'
reach spheres, so Newton's method and the geodesic integrator run on it.
"""

import numpy as np

from ..errors import ManifoldError, as_float_array
from .functions import ImplicitFunction

#: Element types as Blender names them, and the axes along which each is stretched (a segment,
#: a rectangle, a box) or scaled (the ellipsoid).
TYPES = ("BALL", "CAPSULE", "PLANE", "ELLIPSOID", "CUBE")
STRETCHED = {"BALL": 0, "CAPSULE": 1, "PLANE": 2, "CUBE": 3, "ELLIPSOID": 0}

#: Blender caps an element's stiffness here (larger only looks worse under its interpolation).
MOST_STIFFNESS = 10.0


def _rotation_matrices(quaternions):
    """Rotation matrices (K, 3, 3) of unit quaternions (K, 4) in Blender's (w, x, y, z) order."""
    q = quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1)], axis=1)


class MetaballFunction(ImplicitFunction):
    """h = threshold − Σ density_i for metaball elements given as arrays over K elements:
    types (K,) of TYPES, centres (K, 3), rotations (K, 4) quaternions (w, x, y, z), radii (K,),
    stiffness (K,), sizes (K, 3) (size_x, size_y, size_z), negative (K,) booleans. Coordinates are
    the metaball object's local ones (wrap it in `transformed` for world space)."""

    def __init__(self, threshold, types, centres, rotations, radii, stiffness, sizes=None, negative=None):
        self.threshold = float(threshold)
        types = [str(t).upper() for t in types]
        count = len(types)
        if count == 0:
            raise ManifoldError("metaball: has no elements, so it has no surface")
        unknown = [t for t in types if t not in STRETCHED]
        if unknown:
            raise ManifoldError(f"metaball: unknown element type {unknown[0]!r} (expected one of {', '.join(TYPES)})")
        if not self.threshold > 0:
            raise ManifoldError(f"metaball: threshold must be positive, got {self.threshold:g}")
        self.centres = as_float_array(centres, "element centres").reshape(count, 3)
        rotations = as_float_array(rotations, "element rotations").reshape(count, 4)
        self.radii = as_float_array(radii, "element radii").reshape(count)
        stiffness = np.minimum(as_float_array(stiffness, "element stiffness").reshape(count), MOST_STIFFNESS)
        sizes = np.ones((count, 3)) if sizes is None else as_float_array(sizes, "element sizes").reshape(count, 3)
        negative = np.zeros(count, bool) if negative is None else np.asarray(negative, bool).reshape(count)
        if np.any(self.radii <= 0):
            raise ManifoldError(f"metaball: element {int(np.argmax(self.radii <= 0))} has a radius ≤ 0")
        self.signed_stiffness = np.where(negative, -stiffness, stiffness)
        self.rotations = _rotation_matrices(rotations)            # element frame → object
        self.kinds = np.array([STRETCHED[t] for t in types])
        self.ellipsoid = np.array([t == "ELLIPSOID" for t in types])
        if np.any(self.ellipsoid[:, None] & (sizes <= 0)):
            raise ManifoldError("metaball: an ellipsoid element has a size ≤ 0")
        self.sizes = sizes
        # Reach of each element: the box in its frame outside which its density is 0.
        half = np.where(self.ellipsoid[:, None], self.radii[:, None] * sizes,
                        self.radii[:, None] + np.where(np.arange(3) < self.kinds[:, None], sizes, 0.0))
        corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, -1).T
        placed = np.einsum("kij,kcj->kci", self.rotations, corners[None] * half[:, None]) + self.centres[:, None]
        positive = self.signed_stiffness > 0
        if not np.any(positive & (self.signed_stiffness > self.threshold)):
            raise ManifoldError("metaball: no element is stiffer than the threshold, so the field never "
                                "reaches it and the metaball has no surface")
        # Where a lone element's surface sits: s (1 − ρ²)³ = threshold, ρ = r / R.
        level = np.sqrt(np.clip(1.0 - np.cbrt(self.threshold / np.maximum(self.signed_stiffness, 1e-300)), 0, 1))
        self.lone_radii = self.radii * level * np.where(self.ellipsoid, sizes.min(axis=1), 1.0)
        lone = self.lone_radii[positive]
        bounds = np.stack([placed[positive].reshape(-1, 3).min(axis=0), placed[positive].reshape(-1, 3).max(axis=0)])
        # Blends between elements bend more tightly than any lone element: half the smallest.
        super().__init__(bounds, feature_size=float(lone[lone > 0].min()) / 2.0, value_scale=self.threshold,
                         name=f"metaball of {count} element{'s' * (count != 1)}")

    def seeds(self, points, always=False):
        """Starting points for the projection of points (B, 3): those out of every element's reach
        (where the field is flat, ∇h = 0), or all with `always`, moved to the lone surface of the
        nearest element, along the line from its centre; the others as they are."""
        points = np.array(points, dtype=np.float64).reshape(-1, 3)
        offset = points[:, None, :] - self.centres[None]                         # (B, K, 3)
        distance = np.linalg.norm(offset, axis=2)
        _, gradient = self.evaluate_with_gradient(points.T)
        flat = ~(np.linalg.norm(gradient, axis=0) > self.smallest_gradient) | always
        if np.any(flat):
            positive = self.signed_stiffness > 0
            nearest = np.argmin(np.where(positive, distance, np.inf), axis=1)[flat]
            rows = np.flatnonzero(flat)
            direction = offset[rows, nearest] / np.maximum(distance[rows, nearest], 1e-300)[:, None]
            points[rows] = self.centres[nearest] + direction * (self.lone_radii[nearest] * 1.01)[:, None]
        return points

    def _local(self, p):
        """Element-frame offsets d (K, 3, ...) of p (3, ...) and, for the stretched kinds, the
        clamp masks; returns (d, scale) with d already scaled for ellipsoids."""
        flat = p.reshape(3, -1)
        offset = flat[None] - self.centres[:, :, None]                       # (K, 3, B)
        local = np.einsum("kji,kjb->kib", self.rotations, offset)            # Rᵀ (p − c)
        stretch = np.where(np.arange(3)[None, :] < self.kinds[:, None], self.sizes, 0.0)[:, :, None]
        clamped = np.sign(local) * np.maximum(np.abs(local) - stretch, 0.0)
        scale = np.where(self.ellipsoid[:, None], 1.0 / self.sizes, 1.0)[:, :, None]
        self._moving = (np.abs(local) > stretch) | (stretch == 0)             # where the clamp has slope 1
        return clamped * scale, scale

    def _fields(self, p):
        d, scale = self._local(p)
        u = 1.0 - (d[:, 0] ** 2 + d[:, 1] ** 2 + d[:, 2] ** 2) / (self.radii ** 2)[:, None]   # (K, B)
        inside = u > 0
        u = np.where(inside, u, 0.0)
        return d, scale, u

    def evaluate(self, p):
        _, _, u = self._fields(p)
        density = np.einsum("k,kb->b", self.signed_stiffness, u * u * u)
        return (self.threshold - density).reshape(p.shape[1:])

    def evaluate_with_gradient(self, p):
        d, scale, u = self._fields(p)
        density = np.einsum("k,kb->b", self.signed_stiffness, u * u * u)
        # ∂/∂local of s u³ = s 3u² (−2 d scale / R²); the clamp has derivative 1 where it moves.
        weight = (-6.0 * self.signed_stiffness / self.radii ** 2)[:, None] * u * u         # (K, B)
        local_gradient = weight[:, None] * d * scale                                         # (K, 3, B)
        gradient = np.einsum("kij,kjb->ib", self.rotations, local_gradient)                  # R · …
        return (self.threshold - density).reshape(p.shape[1:]), (-gradient).reshape(p.shape)


    def hessian(self, p):
        """∇²h (3, 3, ...): −Σ_i R_i (6 s u a aᵀ + 3 s u² ∂²u) R_iᵀ with a = ∂u/∂(local) and
        ∂²u = −2 diag(m²) / R² (m the slope of the clamp times the ellipsoid's scale)."""
        d, scale, u = self._fields(p)
        slope = np.where(self._moving, scale, 0.0)                                            # (K, 3, B)
        inverse_r2 = (1.0 / self.radii ** 2)[:, None]
        along = np.einsum("kij,kjb->kib", self.rotations, -2.0 * inverse_r2[:, None] * d * scale)
        curving = -2.0 * inverse_r2[:, None] * slope * slope
        s = self.signed_stiffness[:, None]
        hessian = (np.einsum("kb,kib,kjb->ijb", 6.0 * s * u, along, along)
                   + np.einsum("kb,kia,kab,kja->ijb", 3.0 * s * u * u, self.rotations, curving, self.rotations))
        return (-hessian).reshape((3, 3) + p.shape[1:])


def metaball(threshold, elements):
    """A MetaballFunction from a list of element dicts with keys type, co, rotation (w, x, y, z),
    radius, stiffness, size (x, y, z) and negative — the fields of bpy's MetaElement."""
    elements = list(elements)
    if not elements:
        raise ManifoldError("metaball: has no elements, so it has no surface")
    return MetaballFunction(
        threshold, [e.get("type", "BALL") for e in elements], [e["co"] for e in elements],
        [e.get("rotation", (1.0, 0.0, 0.0, 0.0)) for e in elements], [e["radius"] for e in elements],
        [e.get("stiffness", 2.0) for e in elements], [e.get("size", (1.0, 1.0, 1.0)) for e in elements],
        [e.get("negative", False) for e in elements])
