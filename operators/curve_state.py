"""A live curve's state as Blender keeps it: its options and control points on the object, and its
evaluated polyline in the Curve datablock.

A control point is kept as a surface point, (loop triangle of the evaluated mesh, barycentric
coordinates), with its position in the mesh's local space. While the mesh's connectivity is the
one it was bound on, the point stays at its triangle and coordinates and moves with the surface,
as a Surface Deform binding does; a point moved in the panel, or a mesh of new connectivity,
binds to the nearest surface point instead."""

import hashlib
from types import SimpleNamespace

import numpy as np
from mathutils import Matrix

from .. import manifolds
from ..manifolds.mesh import curves
from .blender_io import checked_values, read_vectors, write_polyline, write_vectors
from .sphere_curves import updates_suspended

CURVE_OPTIONS = ("geodesic", "evaluation", "samples", "depth", "layout", "degree", "cyclic", "offset")

HAND_EDITED = ("the curve's points were changed by hand (or another curve was joined into it), so it no longer "
               "updates and nothing is lost: Rebuild Curve puts it back on the mesh and drops the changes, Freeze "
               "keeps them as a plain curve")


def checked_options(settings):
    """The curve's options, each checked as the panel checks what is typed (a value from a file may
    be anything): one out of range falls back to its default, and an evaluation the geodesic
    cannot serve (Interpolate with Shortest, from an older file) to Direct, said in the note."""
    notes = checked_values(settings, CURVE_OPTIONS)
    if settings.evaluation not in curves.evaluations_for(settings.geodesic):
        with updates_suspended(settings):
            settings.evaluation = 'DIRECT'
        settings.note = "; ".join(notes + [f"{curves.INTERPOLATE_NEEDS.split(':')[0]}: the evaluation is Direct now"])
    return SimpleNamespace(**{name: getattr(settings, name) for name in CURVE_OPTIONS})


def evaluate(surface, controls, options, progress=None):
    """The curve's positions and polygon from surface points and a settings-like object;
    `progress(fraction)` hears how far a long evaluation is."""
    return curves.evaluate_curve(surface, controls, options.geodesic, options.layout, options.degree,
                                 options.cyclic, options.evaluation, options.samples, options.depth,
                                 options.offset, progress)


def stored_controls(settings):
    """The control points kept on a curve, as plain arrays (for the worker thread too)."""
    controls = settings.controls
    moved = np.zeros(len(controls), dtype=bool)
    controls.foreach_get("moved", moved)
    triangles = np.zeros(len(controls), dtype=np.int64)
    controls.foreach_get("triangle", triangles)
    return SimpleNamespace(positions=read_vectors(controls, "co"), triangles=triangles,
                           barycentric=read_vectors(controls, "barycentric"), moved=moved,
                           bound_to=settings.bound_to)


def bind_controls(shape, stored):
    """Surface points (k, 4) of a curve's control points on a mesh's Shape: each where it was bound
    while the connectivity is the same and it was not moved, else the surface point nearest its
    position (as the curve keeps them: Shape.kept)."""
    points = np.full((len(stored.positions), 4), np.nan)
    if stored.bound_to == shape.geometry.connectivity:
        points = shape.from_stored(stored.triangles, stored.barycentric)
    stale = np.isnan(points[:, 0]) | stored.moved
    if stale.any():
        positions = stored.positions[stale]
        bad = ~np.all(np.isfinite(positions), axis=1)
        if bad.any():
            index = int(np.flatnonzero(stale)[np.argmax(bad)])
            raise manifolds.ManifoldError(f"control point p{index}: its position is not a number and it is bound "
                                          "to no triangle of this mesh; type a position in the panel")
        points[stale] = shape.kept(shape.nearest(positions))
    return points


def spline_digest(curve):
    """A digest of a Curve datablock's splines (types, points, radii, tilts): what the curve was
    left as, to tell a change made by hand."""
    digest = hashlib.blake2b(digest_size=16)
    for spline in curve.splines:
        bezier = spline.type == 'BEZIER'
        points = spline.bezier_points if bezier else spline.points
        digest.update(f"{spline.type} {len(points)} {spline.use_cyclic_u}".encode())
        for name, size in ((("co", 3), ("handle_left", 3), ("handle_right", 3)) if bezier else (("co", 4),)) + (
                ("radius", 1), ("tilt", 1)):
            values = np.empty(size * len(points), dtype=np.float32)
            points.foreach_get(name, values)
            digest.update(values)
    return digest.hexdigest()


def hand_edited(obj):
    """Whether the curve's splines are no longer the ones last written (edited, joined)."""
    written = obj.manifold_bezier.written
    return bool(written) and spline_digest(obj.data) != written


def place_on(obj, mesh_obj, stretch):
    """Parent the curve to its mesh so that a curve in the mesh's world shape sits on the mesh:
    the parent inverse undoes the stretch, the rotation and location are the mesh's."""
    inverse = Matrix(np.linalg.inv(stretch).tolist()).to_4x4()
    if obj.parent != mesh_obj:
        obj.parent = mesh_obj
    if obj.matrix_parent_inverse != inverse:
        obj.matrix_parent_inverse = inverse
    if obj.matrix_basis != Matrix.Identity(4):
        obj.matrix_basis = Matrix.Identity(4)


def store_controls(obj, shape, controls):
    """Keep surface points (k, 4) as the curve's control points: their bindings on this shape's
    connectivity and their positions in the mesh's own space."""
    settings = obj.manifold_bezier
    triangles, barycentric = shape.stored(controls)
    geometry = shape.geometry
    with updates_suspended(settings):
        write_vectors(settings.controls, geometry.to_local(shape.surface.positions(controls)))
        settings.controls.foreach_set("barycentric", barycentric.ravel())
        settings.controls.foreach_set("triangle", triangles.astype(np.int32))
        settings.bound_to = geometry.connectivity


def keep_curve(obj, shape, controls, positions, force=False):
    """Keep surface points (k, 4) as the curve's control points, with their positions, and the
    evaluated polyline (in the mesh's world shape) as its shape. Unless `force`, a curve changed by
    hand is left as it is and says so. Returns whether it was kept."""
    settings = obj.manifold_bezier
    if obj.mode == 'EDIT':
        settings.status = "the curve is in Edit Mode: it follows its mesh again once you leave it"
        return False
    if not force and hand_edited(obj):
        settings.status = HAND_EDITED
        return False
    store_controls(obj, shape, controls)
    geometry = shape.geometry
    with updates_suspended(settings):
        settings.built_from = geometry.fingerprint
    cyclic = settings.cyclic
    write_polyline(obj.data, positions[:-1] if cyclic and len(positions) > 2 else positions, cyclic)
    settings.written = spline_digest(obj.data)
    place_on(obj, settings.mesh, geometry.stretch)
    settings.status = ""
    if settings.mirror:
        from . import symmetry                   # its twins follow (symmetry builds on this module)
        symmetry.follow(obj, geometry)
    return True


def mesh_gone(obj):
    """Whether a curve's mesh is missing: removed, deleted (held outside every scene by the curve
    alone) or joined into another. Then the curve lets go of it, staying where it is, and says so."""
    settings = obj.manifold_bezier
    mesh_obj = settings.mesh
    if mesh_obj is not None and mesh_obj.type == 'MESH' and mesh_obj.users_scene:
        return False
    if mesh_obj is not None:
        world = obj.matrix_world.copy()
        if obj.parent == mesh_obj:
            obj.parent = None
            obj.matrix_world = world
        with updates_suspended(settings):
            settings.mesh = None
        settings.status = (f"the mesh {mesh_obj.name!r} is gone (deleted, or joined into another mesh): pick a "
                           "mesh in the panel")
    elif not settings.status.startswith("the mesh"):
        settings.status = "the curve's mesh is gone: pick a mesh in the panel"
    return True


def is_live(obj, kind='MESH'):
    """Whether an object is a live Manifold Bézier curve (of `kind`, or any kind when None)."""
    if obj is None or obj.type != 'CURVE':
        return False
    settings = obj.manifold_bezier
    return settings.kind != 'NONE' if kind is None else settings.kind == kind


def active_mesh_curve(context):
    """The active object if it is a curve on a mesh, else None."""
    obj = context.active_object
    return obj if is_live(obj) else None
