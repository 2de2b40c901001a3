"""A live curve's state as Blender keeps it: its options and control points (surface points with
their positions) on the object, and its evaluated polyline in the Curve datablock."""

import numpy as np

from ..manifolds.mesh import curves
from .blender_io import read_vectors, write_polyline, write_vectors
from .sphere_curves import updates_suspended

CURVE_OPTIONS = ("geodesic", "evaluation", "samples", "depth", "layout", "degree", "cyclic", "offset")


def evaluate(surface, controls, options):
    """The curve's positions and polygon from surface points and a settings-like object."""
    return curves.evaluate_curve(surface, controls, options.geodesic, options.layout, options.degree,
                                 options.cyclic, options.evaluation, options.samples, options.depth,
                                 options.offset)


def write_curve(obj, positions, cyclic):
    """The evaluated polyline into the Curve datablock (a closed curve drops its repeated end)."""
    write_polyline(obj.data, positions[:-1] if cyclic and len(positions) > 2 else positions, cyclic)


def stored_controls(settings):
    """(positions (k, 3), surface points (k, 4)) of the control points kept on a curve."""
    positions = read_vectors(settings.controls, "co")
    triangles = np.array([c.triangle for c in settings.controls], dtype=np.float64)
    barycentric = read_vectors(settings.controls, "barycentric")
    return positions, np.concatenate([triangles[:, None], barycentric], axis=1)


def as_kept(surface, controls):
    """Surface points as a curve keeps them (single-precision properties, read back by bind), so
    that the paths evaluated now are the ones later updates look up."""
    rounded = controls.astype(np.float32).astype(np.float64)
    rounded[:, 0] = controls[:, 0]
    return curves.bind(surface, surface.positions(rounded).astype(np.float32), rounded)


def keep_curve(obj, surface, controls, positions):
    """Keep surface points (k, 4) as the curve's control points, with their positions, and the
    evaluated polyline as its shape, without rebuilding."""
    settings = obj.manifold_bezier
    with updates_suspended(settings):
        write_vectors(settings.controls, surface.positions(controls))
        settings.controls.foreach_set("barycentric", controls[:, 1:].ravel())
        settings.controls.foreach_set("triangle", controls[:, 0].astype(np.int32))
    write_curve(obj, positions, settings.cyclic)
    if obj.parent != settings.mesh:
        obj.parent = settings.mesh                  # the curve lives in the mesh's local space
    settings.status = ""


def mesh_gone(settings):
    """Whether a curve's mesh is missing (then said in its status)."""
    if settings.mesh is not None and settings.mesh.type == 'MESH':
        return False
    settings.status = "the curve's mesh is gone: pick a mesh object in the panel"
    return True


def active_mesh_curve(context):
    """The active object if it is a curve on a mesh, else None."""
    obj = context.active_object
    if obj is None or obj.type != 'CURVE' or obj.manifold_bezier.kind != 'MESH':
        return None
    return obj
