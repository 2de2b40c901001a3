"""Reading the implicit targets of the curve tools: a metaball object (h from its elements, the
field Blender polygonises: manifolds.implicit.metaball) and an empty with an analytic shape (a
sphere or Fig. 1's torus, its radii on the empty: ui.properties.AnalyticShape).

As a mesh is, a target is read in its world shape: its local field under the stretch S of the
object's matrix Q S + t (curves.placement), so that a curve on it is shown by parenting it to the
object with the parent inverse S⁻¹ (curve_state.place_on). Elements are read as they stand, in
Edit Mode too (a metaball's elements are edited in place), hidden ones left out as Blender does.
Other metaball objects of the same family (Blender merges "Mball", "Mball.001", …) are not merged."""

import hashlib

import numpy as np

from .. import manifolds
from ..manifolds import implicit
from ..manifolds.mesh import curves
from .placement import Placed

#: The objects the curve tools take as an implicit surface.
ANALYTIC_SHAPES = ('SPHERE', 'TORUS')


def is_implicit_target(obj):
    """Whether an object is a metaball or an empty with an analytic shape."""
    if obj is None:
        return False
    if obj.type == 'META':
        return True
    return obj.type == 'EMPTY' and obj.manifold_bezier_analytic.shape in ANALYTIC_SHAPES


def is_target(obj):
    """Whether the curve tools take an object as the surface of a curve."""
    return obj is not None and (obj.type == 'MESH' or is_implicit_target(obj))


class ImplicitGeometry(Placed):
    """An implicit target as read on the main thread (no bpy inside): its field in the world shape,
    its placement, and a fingerprint of everything the field depends on."""

    def __init__(self, name, function, parameters, frame):
        self.name = name
        self.rotation, self.stretch, self.translation = frame
        matrix = np.eye(4)
        matrix[:3, :3] = self.stretch
        self.function = implicit.transformed(function, matrix)
        digest = hashlib.blake2b(digest_size=16)
        digest.update(repr(parameters).encode())
        digest.update(np.ascontiguousarray(self.stretch))
        self.fingerprint = self.connectivity = digest.hexdigest()
        self.renumbered_by = None
        low, high = self.function.bounds
        self.size = float(np.linalg.norm(high - low))


class ImplicitShape:
    """An implicit target's surface set up from one ImplicitGeometry, with the Shape interface the
    curve state uses: control points are positions on M, kept as positions (no triangles)."""

    point_width = 3

    def __init__(self, geometry):
        self.geometry = geometry
        self.surface = implicit.ImplicitTarget(geometry.function, geometry.name)

    def stored(self, points):
        """(no triangle (k,) = −1, no barycentric coordinates (k, 3)): positions are what is kept."""
        count = len(np.asarray(points).reshape(-1, 3))
        return np.full(count, -1, dtype=np.int64), np.zeros((count, 3), dtype=np.float32)

    def from_stored(self, triangles, barycentric):
        """Rows to bind again from the positions (all of them: M has no triangles to pin to)."""
        return np.full((len(triangles), 3), np.nan)

    def kept(self, points):
        """Points as the curve keeps them: positions in single precision in the object's own
        space, read back onto M, so that later updates find the points evaluated now."""
        local = self.geometry.to_local(points).astype(np.float32).astype(np.float64)
        return self.nearest(local)

    def nearest(self, local_positions):
        """The points of M nearest to positions in the object's local space."""
        return self.surface.bind(self.geometry.from_local(local_positions), "control points")


def metaball_elements(obj):
    """The visible elements of a metaball object as the engine takes them (plain data)."""
    elements = []
    for element in obj.data.elements:
        if element.hide:
            continue
        elements.append({"type": element.type, "co": tuple(element.co), "rotation": tuple(element.rotation),
                         "radius": element.radius, "stiffness": element.stiffness,
                         "size": (element.size_x, element.size_y, element.size_z),
                         "negative": element.use_negative})
    return elements


def read_implicit(obj):
    """The ImplicitGeometry of a metaball or analytic empty, in its world shape."""
    from .mesh_reading import stretch_of              # the same stretch bookkeeping as meshes
    rotation, _, translation = curves.placement(obj.matrix_world)
    frame = (rotation, stretch_of(obj), translation)
    if obj.type == 'META':
        elements = metaball_elements(obj)
        if not elements:
            raise manifolds.ManifoldError(f"{obj.name}: the metaball has no visible elements, so no surface")
        try:
            function = implicit.metaball(obj.data.threshold, elements)
        except manifolds.ManifoldError as error:
            raise manifolds.ManifoldError(f"{obj.name}: {error}") from None
        return ImplicitGeometry(obj.name, function, (obj.data.threshold, elements), frame)
    shape = obj.manifold_bezier_analytic
    if shape.shape == 'SPHERE':
        function, parameters = implicit.sphere(shape.radius), ('SPHERE', shape.radius)
    else:
        try:
            function = implicit.torus(shape.major_radius, shape.minor_radius)
        except manifolds.ManifoldError as error:
            raise manifolds.ManifoldError(f"{obj.name}: {error}") from None
        parameters = ('TORUS', shape.major_radius, shape.minor_radius)
    return ImplicitGeometry(obj.name, function, parameters, frame)
