"""Reading a mesh object for the curves on it: its evaluated geometry, the vertices picked in Edit
Mode, and the surfaces set up from that geometry, kept for reuse."""

from collections import OrderedDict

import numpy as np

from .. import manifolds
from ..manifolds.mesh import MeshSurface, curves
from .blender_io import mesh_triangles

#: Mesh surfaces kept set up, by fingerprint of their evaluated geometry.
CACHED_SURFACES = 2
_surfaces = OrderedDict()


def read_mesh(obj, depsgraph):
    """The evaluated geometry of a mesh object: (vertices, triangles, polygons) in local space."""
    vertices, triangles, polygons = mesh_triangles(obj, depsgraph)
    if len(triangles) == 0:
        raise manifolds.ManifoldError(f"{obj.name}: the mesh has no faces")
    return vertices, triangles, polygons


def surface_for(vertices, triangles, polygons, name):
    """The MeshSurface of a mesh's geometry, set up once per distinct geometry; a new geometry of a
    mesh set up before (a sculpt stroke) starts from the last one (MeshSurface's `like`). For the
    engine's one user: inside WORKER.engine() or a worker job."""
    key = curves.fingerprint(vertices, triangles)
    if key not in _surfaces:
        like = next((surface for surface in reversed(_surfaces.values()) if surface.name == name), None)
        _surfaces[key] = MeshSurface(vertices, triangles=triangles, triangle_face=polygons, name=name, like=like)
        while len(_surfaces) > CACHED_SURFACES:
            _surfaces.popitem(last=False)
    _surfaces.move_to_end(key)
    return _surfaces[key]


def surface_of(obj, depsgraph):
    return surface_for(*read_mesh(obj, depsgraph), obj.name)


def selected_vertices_in_order(obj):
    """Local positions (k, 3) of the selected vertices of a mesh in Edit Mode, in the order they
    were selected (the select history); an error when that order is not known."""
    import bmesh
    bm = bmesh.from_edit_mesh(obj.data)
    picked = [element.co[:] for element in bm.select_history if isinstance(element, bmesh.types.BMVert)]
    selected = obj.data.total_vert_sel                  # Edit Mode's own count
    if selected < 2:
        raise manifolds.ManifoldError(f"select at least two vertices (one by one), got {selected}")
    if len(picked) != selected:
        raise manifolds.ManifoldError(
            f"the order of the {selected} selected vertices is not known ({len(picked)} in the selection "
            "history): select them one by one with Shift+click")
    return np.array(picked, dtype=np.float64)
