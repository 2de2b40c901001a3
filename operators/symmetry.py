"""Symmetry: a curve with mirror axes keeps a twin curve across each of the mesh's own X, Y and Z
planes (and each combination of them, as sculpting symmetry does), live: whenever the curve is
kept, its twins take its options and its control points mirrored in the mesh's local space, bound
to the surface points nearest there (exactly the mirrored points on a symmetric mesh), and
rebuild."""

from itertools import combinations

import bpy
import numpy as np

from .blender_io import read_vectors, write_vectors
from .curve_state import CURVE_OPTIONS, is_live
from .sphere_curves import updates_suspended

AXES = "XYZ"


def mirror_sets(axes):
    """Every non-empty combination of the mirror axes, as sorted strings ("X", "XY", …)."""
    axes = sorted(axes)
    return {"".join(chosen) for size in range(1, len(axes) + 1) for chosen in combinations(axes, size)}


def mirrored(positions, axes):
    """Positions (k, 3) in a mesh's local space mirrored across the planes of `axes`."""
    signs = np.array([-1.0 if axis in axes else 1.0 for axis in AXES])
    return np.asarray(positions, dtype=np.float64) * signs


def twins_of(source):
    return [obj for obj in bpy.data.objects if obj.type == 'CURVE' and obj.manifold_bezier.mirror_of == source]


def _new_twin(source, axes):
    twin = bpy.data.objects.new(f"{source.name} Mirror {axes}", source.data.copy())
    for collection in source.users_collection:
        collection.objects.link(twin)
    settings = twin.manifold_bezier
    with updates_suspended(settings):
        settings.kind = 'MESH'
        settings.mirror_of = source
        settings.mirror_axes = axes
        settings.written = ""
    return twin


def follow(source, geometry=None):
    """Bring the source curve's twins in line with it: one per combination of its mirror axes
    (others removed), each with its options and mirrored control points, rebuilt (on `geometry`,
    the source's, when given)."""
    from .live import rebuild_later
    settings = source.manifold_bezier
    wanted = mirror_sets(settings.mirror) if is_live(source) else set()
    twins = {twin.manifold_bezier.mirror_axes: twin for twin in twins_of(source)}
    for axes, twin in twins.items():
        if axes not in wanted:
            data = twin.data
            bpy.data.objects.remove(twin)
            if data.users == 0:
                bpy.data.curves.remove(data)
    positions = read_vectors(settings.controls, "co")
    for axes in sorted(wanted):
        twin = twins.get(axes) or _new_twin(source, axes)
        twin_settings = twin.manifold_bezier
        with updates_suspended(twin_settings):
            for name in CURVE_OPTIONS:
                setattr(twin_settings, name, getattr(settings, name))
            twin_settings.mesh = settings.mesh
            write_vectors(twin_settings.controls, mirrored(positions, axes))
            twin_settings.controls.foreach_set("moved", np.ones(len(positions), dtype=bool))
        twin.data.bevel_depth = source.data.bevel_depth
        twin.data.bevel_resolution = source.data.bevel_resolution
        rebuild_later(twin, geometry=geometry)


def orphaned(twin):
    """A twin whose source is gone (removed, deleted or no longer a live curve) becomes a curve
    of its own. Returns whether it was one."""
    settings = twin.manifold_bezier
    if not settings.mirror_axes:
        return False
    source = settings.mirror_of
    if source is not None and is_live(source) and source.users_scene:
        return False
    with updates_suspended(settings):
        settings.mirror_of = None
        settings.mirror_axes = ""
    settings.note = "the curve it mirrored is gone: it is a curve of its own now"
    return True
