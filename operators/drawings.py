"""Drawings onto a mesh: an SVG file's paths and shapes mapped round an anchor through the
exponential map there, each Bézier segment carried over as a de Casteljau curve on the surface
(manifolds/mesh/drawings.py), as one Curve object on the mesh, which Cut Curve into Mesh can cut in.

A drawing is live: its 2D strokes and placement are kept on its Curve object
(ui/drawing_properties.py), and moving, turning or scaling its anchor (an Empty made with it),
or editing the mesh, re-maps it; editing the strokes of the Grease Pencil object it was drawn
from reads them again (`follow_drawings`, a depsgraph handler; once the changes pause, at once in
background mode)."""

import json
import math
import time

import bpy
import numpy as np
from bpy.app.handlers import persistent
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty
from mathutils import Matrix

from .. import manifolds
from ..manifolds import svg_paths
from ..manifolds.mesh.drawings import Placement, angle_of, map_drawing
from . import live
from .blender_io import new_curve_object
from .curve_state import place_on
from .cutting import DRAWING
from .live import FAST_SHARE, UPDATE_DELAY, WORKER
from .mesh_curves import GEODESIC_ITEMS
from .mesh_reading import read_geometry, shape_for
from .sphere_curves import updates_suspended

#: The geodesics a drawing's segments may take, by name (not by place in GEODESIC_ITEMS, whose
#: order is the panel's and grows).
DRAWING_GEODESICS = tuple(item for item in GEODESIC_ITEMS if item[0] in ('SHORTEST', 'STRAIGHTEST'))

SETTINGS = "manifold_bezier_drawing_settings"


def write_strokes(curve, strokes):
    """The Curve datablock's splines: one POLY spline per stroke (points (k, 3), closed)."""
    curve.splines.clear()
    for points, closed in strokes:
        if closed and len(points) > 2 and np.allclose(points[0], points[-1]):
            points = points[:-1]
        spline = curve.splines.new('POLY')
        spline.points.add(len(points) - 1)
        homogeneous = np.ones((len(points), 4))
        homogeneous[:, :3] = points
        spline.points.foreach_set("co", homogeneous.ravel())
        spline.use_cyclic_u = bool(closed)
    curve.update_tag()


def strokes_to_text(strokes):
    """2D strokes (svg_paths.Stroke) as the JSON text kept in a drawing's settings."""
    return json.dumps([{"closed": bool(stroke.closed), "segments": [np.asarray(s).tolist() for s in stroke.segments]}
                       for stroke in strokes])


def strokes_from_text(text):
    try:
        rows = json.loads(text) if text else []
    except ValueError:
        rows = []
    strokes = [svg_paths.Stroke([np.asarray(s, dtype=np.float64).reshape(-1, 2) for s in row["segments"]],
                                bool(row["closed"])) for row in rows]
    if not strokes:
        raise manifolds.ManifoldError("the drawing keeps no strokes: draw it again")
    return strokes


def map_strokes(strokes, mesh_obj, anchor_matrix, size, rotation, geodesic, samples, depsgraph):
    """The strokes mapped onto the mesh round the point of its surface closest to the anchor's
    location, at once (`drawing_job`). Returns (lines [(positions (k, 3) in the mesh's world
    shape, closed)], geometry)."""
    job = drawing_job(read_geometry(mesh_obj, depsgraph), strokes, anchor_matrix, size, rotation, geodesic, samples)
    with WORKER.engine():
        return job(lambda: False)


def drawing_job(geometry, strokes, anchor_matrix, size, rotation, geodesic, samples, progress=None,
                fast_first=False):
    """The engine work of mapping a drawing (no bpy: for the worker thread): round the point of
    the surface closest to the anchor's location, x along the anchor's X axis (its Y axis turned
    where X is along the normal), the longer side `size` times the anchor's X scale. Returns
    (lines, geometry) as `map_strokes`. With `fast_first`, a drawing by Shortest geodesics is
    first made from Locally Shortest ones and handed back early, as a curve's update is."""
    matrix = np.array(anchor_matrix, dtype=np.float64)
    scale = float(np.linalg.norm(matrix[:3, 0]))
    if not scale > 0:
        raise manifolds.ManifoldError("the drawing's anchor has a scale of 0")
    low, high = svg_paths.bounds(strokes)
    extent = float(np.max(high - low))
    if extent <= 0:
        raise manifolds.ManifoldError("the drawing has no extent")
    report = progress or (lambda done: None)

    def mapped(should_stop, geodesic_name, share):
        surface = shape_for(geometry).surface
        surface.should_stop = should_stop
        try:
            anchor = surface.closest_points(geometry.from_world(matrix[:3, 3]))[0][0]
            try:
                turn = angle_of(surface, anchor, geometry.rotation.T @ matrix[:3, 0])
            except manifolds.ManifoldError:
                turn = angle_of(surface, anchor, geometry.rotation.T @ matrix[:3, 1]) - math.pi / 2
            placement = Placement(tuple((low + high) / 2), turn + rotation, size * scale / extent)
            lines = map_drawing(surface, anchor, strokes, placement, geodesic_name, samples,
                                lambda done: report(share[0] + (share[1] - share[0]) * done))
        finally:
            surface.should_stop = None
        return [(surface.positions(points), closed) for points, closed in lines], geometry

    def at_once(should_stop):
        return mapped(should_stop, geodesic, (0.0, 1.0))

    def fast_then_exact(should_stop):
        surface = shape_for(geometry).surface
        if surface.locally_shortest_geodesic is not surface.geodesic:
            yield mapped(should_stop, 'LOCALLY_SHORTEST', (0.0, FAST_SHARE))
        return mapped(should_stop, geodesic, (FAST_SHARE, 1.0))

    return fast_then_exact if fast_first and geodesic == 'SHORTEST' else at_once


def is_live_drawing(obj):
    settings = getattr(obj, SETTINGS, None) if obj is not None else None
    return settings is not None and settings.kind != 'NONE' and obj.type == 'CURVE'


def _mapping_job(obj, depsgraph, progress=None, fast_first=False):
    """The engine work of mapping a live drawing again (`drawing_job`), its strokes, mesh and
    anchor read now; raises ManifoldError where something it needs is gone."""
    settings = getattr(obj, SETTINGS)
    if settings.mesh is None or settings.mesh.type != 'MESH':
        raise manifolds.ManifoldError("the drawing's mesh is gone")
    if settings.anchor is None:
        raise manifolds.ManifoldError("the drawing's anchor is gone: choose another object as its anchor")
    geometry = read_geometry(settings.mesh, depsgraph or bpy.context.evaluated_depsgraph_get())
    return drawing_job(geometry, strokes_from_text(settings.strokes), settings.anchor.matrix_world, settings.size,
                       settings.rotation, settings.geodesic, settings.samples, progress, fast_first)


def _failed(settings, error):
    if settings.status != str(error):
        settings.status = str(error)
    return settings.status


def remap(obj, depsgraph=None):
    """Map a live drawing again from its settings, at once. Returns an error text (kept in the
    settings' status) or ""; on failure the drawing keeps its last shape."""
    settings = getattr(obj, SETTINGS)
    WORKER.supersede(live.key(obj))
    try:
        job = _mapping_job(obj, depsgraph)
        with WORKER.engine():
            result = job(lambda: False)
    except manifolds.ManifoldError as error:
        return _failed(settings, error)
    keep_mapped(obj, result)
    return settings.status


def remap_later(obj, depsgraph=None):
    """Map a live drawing again after a change: in the worker thread (its result kept by
    `keep_mapped` on the main thread, a Shortest drawing first by Locally Shortest paths), or at
    once in background mode. Returns an error text found on the main thread, or ""."""
    if not live.in_worker():
        return remap(obj, depsgraph)
    settings = getattr(obj, SETTINGS)
    try:
        job = _mapping_job(obj, depsgraph, live.reporter(live.key(obj)), fast_first=True)
    except manifolds.ManifoldError as error:
        return _failed(settings, error)
    live.submit(live.key(obj), job)
    return ""


def keep_mapped(obj, result, early=False):
    """Show a drawing's mapping (lines, geometry), or the error it ended in."""
    settings = getattr(obj, SETTINGS)
    if isinstance(result, manifolds.ManifoldError):
        _failed(settings, result)
        return
    if isinstance(result, Exception):
        _failed(settings, f"the update failed: {result!r}")
        return
    lines, geometry = result
    if settings.mesh is None:
        return
    write_strokes(obj.data, lines)
    place_on(obj, settings.mesh, geometry.stretch)
    if settings.status:
        settings.status = ""


def reread(obj, depsgraph=None):
    """Read a Grease Pencil drawing's strokes again from its Grease Pencil object and re-map it
    (`remap_later`).
    Returns an error text (kept in the settings' status) or ""; on failure the drawing keeps its
    last strokes and shape."""
    settings = getattr(obj, SETTINGS)
    if settings.kind != 'GPENCIL' or settings.pencil is None:
        return remap_later(obj, depsgraph)
    try:
        strokes = pencil_strokes(settings.pencil, bpy.context.scene.frame_current, settings.plane)
    except manifolds.ManifoldError as error:
        return _failed(settings, error)
    with updates_suspended(settings):
        settings.strokes = strokes_to_text(strokes)
    return remap_later(obj, depsgraph)


def new_drawing(context, mesh_obj, strokes, kind, source, size, rotation, geodesic, samples):
    """A live drawing of 2D strokes on the mesh round the 3D cursor, with a new Empty there as its
    anchor (parented to the mesh, x along the world X axis). Returns the Curve object, or raises
    ManifoldError (nothing made)."""
    cursor = Matrix.Translation(context.scene.cursor.location)
    lines, geometry = map_strokes(strokes, mesh_obj, cursor, size, rotation, geodesic, samples,
                                  context.evaluated_depsgraph_get())
    anchor = bpy.data.objects.new(f"{mesh_obj.name} Drawing Anchor", None)
    anchor.empty_display_type = 'ARROWS'
    anchor.empty_display_size = size / 2
    context.collection.objects.link(anchor)
    anchor.parent = mesh_obj
    anchor.matrix_parent_inverse = mesh_obj.matrix_world.inverted()
    anchor.matrix_basis = cursor
    obj = new_curve_object(context, f"{mesh_obj.name} Drawing")
    obj[DRAWING] = True                         # Cut Curve into Mesh takes it
    write_strokes(obj.data, lines)
    place_on(obj, mesh_obj, geometry.stretch)
    settings = getattr(obj, SETTINGS)
    with updates_suspended(settings):
        settings.kind = kind
        settings.mesh, settings.anchor, settings.source = mesh_obj, anchor, source
        settings.strokes = strokes_to_text(strokes)
        settings.size, settings.rotation, settings.geodesic, settings.samples = size, rotation, geodesic, samples
    return obj


class Placing:
    """How a new drawing is placed on the active mesh round the 3D cursor (both drawing operators)."""
    size: FloatProperty(name="Size", default=0.5, min=1e-6, subtype='DISTANCE',
                        description="How long the drawing's longer side is on the surface")
    rotation: FloatProperty(name="Rotation", default=0.0, subtype='ANGLE',
                            description="The drawing's turn about the surface's normal, from the world X axis")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and context.mode == 'OBJECT'


class MBEZIER_OT_draw_svg_on_mesh(Placing, bpy.types.Operator):
    bl_idname = "mbezier.draw_svg_on_mesh"
    bl_label = "SVG Drawing on Mesh"
    bl_description = ("Map an SVG file's paths onto the active mesh round the 3D cursor, through the surface's "
                      "exponential map there: lines become geodesics and Bézier segments de Casteljau curves on "
                      "the surface. Moving its anchor or editing the mesh maps it again")
    bl_options = {'REGISTER', 'UNDO'}

    filepath: StringProperty(name="SVG File", subtype='FILE_PATH', description="The SVG file to draw")
    filter_glob: StringProperty(default="*.svg", options={'HIDDEN'})
    geodesic: EnumProperty(name="Geodesic", items=DRAWING_GEODESICS, default='SHORTEST',
                           description="The geodesic of each segment's de Casteljau steps")
    samples: IntProperty(name="Samples", default=12, min=2, max=256,
                         description="Points per Bézier segment of the drawing")

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        mesh_obj = context.active_object
        try:
            strokes = self._strokes()
            obj = new_drawing(context, mesh_obj, strokes, 'SVG', self.filepath, self.size, self.rotation,
                              self.geodesic, self.samples)
        except (manifolds.ManifoldError, OSError) as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self.report({'INFO'}, f"{len(obj.data.splines)} strokes drawn on {mesh_obj.name}")
        return {'FINISHED'}

    def _strokes(self):
        if not self.filepath:
            raise manifolds.ManifoldError("choose an SVG file")
        with open(bpy.path.abspath(self.filepath), "rb") as file:        # XML says its own encoding
            return svg_paths.read_svg(file.read())


#: Which plane of a Grease Pencil object's own space its strokes are read in.
PLANE_ITEMS = (('AUTO', "Automatic", "The plane of the object's two axes the strokes spread most along"),
               ('XY', "XY", "The object's X-Y plane (seen from above: Top)"),
               ('XZ', "XZ", "The object's X-Z plane (seen from the front: Front, Blender's default for drawing)"),
               ('YZ', "YZ", "The object's Y-Z plane (seen from the side: Right)"))
_PLANE_AXES = {'XY': (0, 1), 'XZ': (0, 2), 'YZ': (1, 2)}


def pencil_polylines(obj, frame_number):
    """The strokes (points (k, 3) in the object's own space, cyclic) of a Grease Pencil object's
    active layer at the frame: the legacy type of Blender 4.2 (strokes of points with co) and the
    new type of 4.3 and later (a frame's drawing, strokes of points with position)."""
    layer = obj.data.layers.active
    if layer is None:
        raise manifolds.ManifoldError(f"{obj.name}: the Grease Pencil object has no active layer")
    if hasattr(layer, "current_frame"):                 # the new Grease Pencil (4.3 and later)
        frame = layer.current_frame()
        frames = [frame] if frame is not None else list(layer.frames)
        drawing = frames[0].drawing if frames else None
        strokes = [] if drawing is None else [
            (np.array([point.position[:] for point in stroke.points], dtype=np.float64).reshape(-1, 3),
             bool(stroke.cyclic)) for stroke in drawing.strokes]
    else:                                               # the legacy Grease Pencil of 4.2
        frame = layer.active_frame
        earlier = [f for f in layer.frames if f.frame_number <= frame_number]
        frame = frame or (earlier[-1] if earlier else (layer.frames[0] if len(layer.frames) else None))
        strokes = []
        for stroke in frame.strokes if frame is not None else ():
            co = np.empty(3 * len(stroke.points))
            stroke.points.foreach_get("co", co)
            strokes.append((co.reshape(-1, 3), bool(stroke.use_cyclic)))
    strokes = [(points, cyclic) for points, cyclic in strokes if len(points) >= 2]
    if not strokes:
        raise manifolds.ManifoldError(f"{obj.name}: the active layer has no strokes of two or more points here")
    return strokes


def pencil_strokes(obj, frame_number, plane='AUTO'):
    """A Grease Pencil drawing as 2D strokes (svg_paths.Stroke of line segments), its points in a
    plane of the object's own space (for AUTO, the two axes the points spread most along, in
    order)."""
    polylines = pencil_polylines(obj, frame_number)
    if plane == 'AUTO':
        spread = np.ptp(np.concatenate([points for points, _ in polylines]), axis=0)
        plane = {0: 'YZ', 1: 'XZ', 2: 'XY'}[int(np.argmin(spread))]
    axes = list(_PLANE_AXES[plane])
    strokes = []
    for points, cyclic in polylines:
        flat = points[:, axes]
        if cyclic:
            flat = np.vstack([flat, flat[:1]])
        keep = np.r_[True, np.linalg.norm(np.diff(flat, axis=0), axis=1) > 0]
        flat = flat[keep]
        if len(flat) >= 2:
            strokes.append(svg_paths.Stroke([flat[i:i + 2] for i in range(len(flat) - 1)], cyclic))
    if not strokes:
        raise manifolds.ManifoldError(f"{obj.name}: the strokes have no extent in the {plane} plane")
    return strokes


def is_pencil(obj):
    return obj is not None and obj.type in {'GPENCIL', 'GREASEPENCIL'}


class MBEZIER_OT_draw_grease_pencil_on_mesh(Placing, bpy.types.Operator):
    bl_idname = "mbezier.draw_grease_pencil_on_mesh"
    bl_label = "Grease Pencil Drawing on Mesh"
    bl_description = ("Map the strokes of a selected Grease Pencil object (its active layer, at this frame) onto "
                      "the active mesh round the 3D cursor, through the surface's exponential map there: each "
                      "stroke's pieces become geodesics on the surface. Moving its anchor or editing the mesh maps "
                      "it again")
    bl_options = {'REGISTER', 'UNDO'}

    pencil: StringProperty(name="Grease Pencil", description="The Grease Pencil object to draw (default: the "
                                                             "selected one)")
    plane: EnumProperty(name="Plane", items=PLANE_ITEMS, default='AUTO',
                        description="Which plane of the Grease Pencil object's own space the strokes are read in")
    geodesic: EnumProperty(name="Geodesic", items=DRAWING_GEODESICS, default='SHORTEST',
                           description="The geodesic between neighbouring points of a stroke")
    samples: IntProperty(name="Samples", default=2, min=2, max=256,
                         description="Points per piece of a stroke (2: its points only, joined by geodesics)")

    def execute(self, context):
        mesh_obj = context.active_object
        pencil = bpy.data.objects.get(self.pencil) if self.pencil else next(
            (obj for obj in context.selected_objects if is_pencil(obj)), None)
        if not is_pencil(pencil):
            self.report({'ERROR'}, f"{self.pencil}: not a Grease Pencil object" if self.pencil else
                        "select a Grease Pencil object, and the mesh last (active)")
            return {'CANCELLED'}
        try:
            strokes = pencil_strokes(pencil, context.scene.frame_current, self.plane)
            obj = new_drawing(context, mesh_obj, strokes, 'GPENCIL', pencil.name, self.size, self.rotation,
                              self.geodesic, self.samples)
            settings = getattr(obj, SETTINGS)
            with updates_suspended(settings):
                settings.pencil, settings.plane = pencil, self.plane
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self.report({'INFO'}, f"{len(obj.data.splines)} strokes of {pencil.name} drawn on {mesh_obj.name}")
        return {'FINISHED'}


classes = (MBEZIER_OT_draw_svg_on_mesh, MBEZIER_OT_draw_grease_pencil_on_mesh)
live.KEEPERS["drawing"] = (is_live_drawing, keep_mapped)

_pending = set()        # session_uid of drawings to re-map once the changes pause
_reread = set()         # of those, the ones whose Grease Pencil strokes changed
_last_change = [0.0]    # when a drawing was last marked


@persistent
def follow_drawings(scene, depsgraph):
    """Re-map the live drawings whose anchor moved, turned or scaled, or whose mesh changed (its
    geometry, or its placement) — a depsgraph_update_post handler; once the changes pause, at once
    in background mode, where no timers run. A mesh in Edit Mode waits: leaving it re-maps."""
    reshaped = {update.id.original for update in depsgraph.updates if update.is_updated_geometry}
    moved = {update.id.original for update in depsgraph.updates
             if isinstance(update.id, bpy.types.Object) and update.is_updated_transform}
    if not reshaped and not moved:
        return
    for obj in scene.objects:
        if not is_live_drawing(obj):
            continue
        settings = getattr(obj, SETTINGS)
        mesh_obj = settings.mesh
        if settings.building or mesh_obj is None:
            continue
        pencil = settings.pencil if settings.kind == 'GPENCIL' else None
        if pencil is not None and (pencil in reshaped or pencil.data in reshaped):
            _pending.add(obj.session_uid)
            _reread.add(obj.session_uid)
        if (settings.anchor in moved or mesh_obj in moved or mesh_obj in reshaped
                or mesh_obj.data in reshaped):
            _pending.add(obj.session_uid)
    if not _pending:
        return
    _last_change[0] = time.monotonic()
    if bpy.app.background:
        flush(depsgraph)
    elif not bpy.app.timers.is_registered(_flush_when_quiet):
        bpy.app.timers.register(_flush_when_quiet, first_interval=UPDATE_DELAY)


def _flush_when_quiet():
    wait = UPDATE_DELAY - (time.monotonic() - _last_change[0])
    if wait > 0:
        return wait                   # still changing: look again later
    flush()
    return None


def flush(depsgraph=None):
    """Re-map the drawings marked since the last flush (not those on a mesh in Edit Mode)."""
    marked, strokes_changed = set(_pending), set(_reread)
    _pending.clear()
    _reread.clear()
    for obj in bpy.data.objects:
        if obj.session_uid in marked and is_live_drawing(obj):
            mesh_obj = getattr(obj, SETTINGS).mesh
            if mesh_obj is not None and mesh_obj.mode != 'EDIT':
                (reread if obj.session_uid in strokes_changed else remap_later)(obj, depsgraph)


def unregister():
    _pending.clear()
    _reread.clear()
    if bpy.app.timers.is_registered(_flush_when_quiet):
        bpy.app.timers.unregister(_flush_when_quiet)
