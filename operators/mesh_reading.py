"""Reading a mesh object for the curves on it: its evaluated geometry as it stands in the world,
the vertices picked in Edit Mode, and the surfaces set up from that geometry, kept for reuse.

A mesh is read as the artist sees it in Object Mode (every modifier applied) and in its world
shape: its local positions under the stretch S of the object's matrix Q S + t (curves.placement).
That surface is congruent to the mesh in the world, so its geodesics, offsets and radii are the
world's; a curve on it is shown by parenting it to the mesh with the parent inverse S⁻¹, and then
moves with the object's rotation and location at once, without a rebuild."""

import re
from collections import OrderedDict, namedtuple

import numpy as np

from .. import manifolds
from ..manifolds.mesh import MeshSurface, curves
from .blender_io import mesh_triangles
from .implicit_reading import ImplicitGeometry, ImplicitShape, read_implicit
from .placement import Placed

#: Mesh surfaces kept set up, by fingerprint of their evaluated geometry, with the maps between
#: Blender's loop triangles and theirs (curves.kept_triangles).
CACHED_SURFACES = 2
_surfaces = OrderedDict()
Prepared = namedtuple("Prepared", "surface input_triangle numbering")
#: The stretch each mesh object was last read with (by session_uid): a rotation or a move of the
#: object that leaves its stretch as it was, to rounding, keeps it bit for bit, so its geometry is
#: the one seen before.
_stretches = {}
STRETCH_TOLERANCE = 1e-6

#: Modifiers after which the evaluated mesh still has the original vertex i at index i: those that
#: only move vertices, and those that add vertices after the originals (subdivision, mirror, …).
KEEPS_VERTEX_NUMBERS = frozenset({
    'ARMATURE', 'CAST', 'CLOTH', 'COLLISION', 'CORRECTIVE_SMOOTH', 'CURVE', 'DATA_TRANSFER', 'DISPLACE',
    'DYNAMIC_PAINT', 'HOOK', 'LAPLACIANDEFORM', 'LAPLACIANSMOOTH', 'LATTICE', 'MESH_CACHE', 'MESH_DEFORM',
    'NORMAL_EDIT', 'SHRINKWRAP', 'SIMPLE_DEFORM', 'SMOOTH', 'SOFT_BODY', 'SURFACE', 'SURFACE_DEFORM',
    'UV_PROJECT', 'UV_WARP', 'VERTEX_WEIGHT_EDIT', 'VERTEX_WEIGHT_MIX', 'VERTEX_WEIGHT_PROXIMITY', 'WARP',
    'WAVE', 'WEIGHTED_NORMAL', 'PARTICLE_SYSTEM',
    'SUBSURF', 'MULTIRES', 'TRIANGULATE', 'MIRROR', 'SOLIDIFY', 'ARRAY',
})


class Geometry(Placed):
    """A mesh object's evaluated geometry in its world shape, read on the main thread and handed
    to the worker (plain arrays, no bpy): vertices (V, 3), Blender's loop triangles (T, 3) and
    the polygon of each (T,); the placement (rotation, stretch, translation) of its object; its
    fingerprints; and how its vertices are numbered against the mesh's own."""

    def __init__(self, name, vertices, triangles, polygons, frame, original_count, renumbered_by):
        self.name = name
        self.vertices, self.triangles, self.polygons = vertices, triangles, polygons
        self.rotation, self.stretch, self.translation = frame
        self.original_count = original_count
        self.renumbered_by = renumbered_by              # a modifier's name, or None
        self.fingerprint, self.connectivity = curves.fingerprints(vertices, triangles)

    @property
    def size(self):
        """The diagonal of the box round the mesh in its world shape."""
        return float(np.linalg.norm(self.vertices.max(axis=0) - self.vertices.min(axis=0)))

    def vertex_label(self, index):
        """How to name evaluated vertex `index` to the artist: its number in the mesh itself."""
        if self.renumbered_by is not None:
            return f"{index} of the mesh with its modifiers applied (the {self.renumbered_by} modifier renumbers vertices)"
        if index >= self.original_count:
            return f"{index}, which the modifiers added (it is not in the mesh itself)"
        return str(index)


class Shape:
    """A mesh's surface set up from one Geometry, with the map between Blender's loop triangles
    (what curves store) and the surface's own triangles."""

    point_width = 4                                     # (triangle, b0, b1, b2)

    def __init__(self, geometry, surface, input_triangle, numbering):
        self.geometry, self.surface = geometry, surface
        self.input_triangle, self.numbering = input_triangle, numbering

    def stored(self, points):
        """(input triangle (k,), single-precision barycentric coordinates (k, 3)) of surface points."""
        triangle, barycentric = self.surface.split(points)
        return self.input_triangle[triangle], barycentric.astype(np.float32)

    def from_stored(self, triangles, barycentric):
        """Surface points (k, 4) of stored control points, NaN rows where they do not fit."""
        return curves.pinned_points(self.numbering, triangles, barycentric)

    def kept(self, points):
        """Surface points as a curve keeps them (read back from what it stores), so that the paths
        evaluated now are the ones later updates look up."""
        return self.from_stored(*self.stored(points))

    def nearest(self, local_positions):
        """The surface points nearest to positions in the mesh's local space."""
        return self.surface.closest_points(self.geometry.from_local(local_positions))[0]


def stretch_of(obj):
    """The stretch of an object's placement, the one it was last read with while it is the same
    to rounding."""
    _, stretch, _ = curves.placement(obj.matrix_world)
    known = _stretches.get(obj.session_uid)
    if known is not None and np.abs(known - stretch).max() <= STRETCH_TOLERANCE * np.abs(known).max():
        return known
    _stretches[obj.session_uid] = stretch
    return stretch


def stretch_changed(obj):
    """Whether the object's stretch is no longer the one it was last read with (its scale changed)."""
    known = _stretches.get(obj.session_uid)
    return known is None or stretch_of(obj) is not known


def renumbering_modifier(obj):
    """The name of the first modifier shown in the viewport that renumbers the mesh's vertices, or None."""
    return next((m.name for m in obj.modifiers if m.show_viewport and m.type not in KEEPS_VERTEX_NUMBERS), None)


def read_geometry(obj, depsgraph):
    """The Geometry of a mesh object as Object Mode evaluates it (every modifier applied); of a
    metaball or an analytic empty, its ImplicitGeometry."""
    if obj.type != 'MESH':
        return read_implicit(obj)
    if obj.mode == 'EDIT':
        raise manifolds.ManifoldError(f"{obj.name} is in Edit Mode: the curves on it follow once you leave it")
    vertices, triangles, polygons = mesh_triangles(obj, depsgraph)
    if len(triangles) == 0:
        raise manifolds.ManifoldError(f"{obj.name}: the mesh has no faces")
    rotation, _, translation = curves.placement(obj.matrix_world)
    stretch = stretch_of(obj)
    original = len(obj.data.vertices)
    return Geometry(obj.name, vertices @ stretch.T, triangles, polygons, (rotation, stretch, translation),
                    original, renumbering_modifier(obj))


_VERTEX_NUMBERS = re.compile(r"\b(vertex|vertices) (\d+)(?: and (\d+))?")


def in_original_numbers(message, geometry):
    """An engine message with its vertex numbers (of the evaluated mesh) said as the artist finds
    them in the mesh."""
    def name(match):
        first = geometry.vertex_label(int(match.group(2)))
        if match.group(3) is None:
            return f"{match.group(1)} {first}"
        return f"{match.group(1)} {first} and {geometry.vertex_label(int(match.group(3)))}"
    return _VERTEX_NUMBERS.sub(name, message)


def shape_for(geometry):
    """The Shape of a Geometry, its surface set up once per distinct geometry; a new geometry of a
    mesh set up before (a sculpt stroke) starts from the last one (MeshSurface's `like`). For the
    engine's one user: inside WORKER.engine() or a worker job. Engine errors name the mesh's own
    vertex numbers."""
    if isinstance(geometry, ImplicitGeometry):
        return ImplicitShape(geometry)
    key = geometry.fingerprint
    if key not in _surfaces:
        like = next((kept.surface for kept in reversed(_surfaces.values()) if kept.surface.name == geometry.name),
                    None)
        try:
            surface = MeshSurface(geometry.vertices, triangles=geometry.triangles, triangle_face=geometry.polygons,
                                  name=geometry.name, like=like)
        except manifolds.ManifoldError as error:
            raise manifolds.ManifoldError(in_original_numbers(str(error), geometry)) from None
        _surfaces[key] = Prepared(surface, *curves.kept_triangles(surface, geometry.triangles))
        while len(_surfaces) > CACHED_SURFACES:
            _surfaces.popitem(last=False)
    _surfaces.move_to_end(key)
    return Shape(geometry, *_surfaces[key])


def shape_of(obj, depsgraph):
    return shape_for(read_geometry(obj, depsgraph))


def selected_vertices_in_order(obj):
    """(indices (k,), local positions (k, 3)) of the selected vertices of a mesh in Edit Mode, in
    the order they were selected (the select history); an error when that order is not known."""
    import bmesh
    bm = bmesh.from_edit_mesh(obj.data)
    bm.verts.index_update()
    picked = [element for element in bm.select_history if isinstance(element, bmesh.types.BMVert)]
    selected = obj.data.total_vert_sel                  # Edit Mode's own count
    if selected < 2:
        raise manifolds.ManifoldError(f"select at least two vertices (one by one), got {selected}")
    if len(picked) != selected:
        raise manifolds.ManifoldError(
            f"the order of the {selected} selected vertices is not known ({len(picked)} in the selection "
            "history): select them one by one with Shift+click")
    return (np.array([v.index for v in picked], dtype=np.int64),
            np.array([v.co[:] for v in picked], dtype=np.float64).reshape(-1, 3))
