"""Bézier curves on mesh surfaces (Fig. 4 and 5 of the paper) as Curve objects that stay linked to
their mesh: made from vertices picked in Edit Mode, from empties or by clicking on the surface, and
rebuilt when their control points move or the mesh changes."""

import time
from collections import OrderedDict
from types import SimpleNamespace

import bpy
import numpy as np
from bpy.app.handlers import persistent
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty

from .. import manifolds
from ..manifolds import splines
from ..manifolds.mesh import MeshSurface, curves
from . import sphere_curves, surfaces, worker
from .blender_io import (addon_preferences, mesh_triangles, new_curve_object, object_locations, read_vectors,
                         to_local, to_world, write_polyline, write_vectors)
from .sphere_curves import EVALUATION_ITEMS, updates_suspended

GEODESIC_ITEMS = (
    ('SHORTEST', "Shortest", "Exact shortest geodesics of the polyhedral surface (Fig. 5)"),
    ('STRAIGHTEST', "Straightest", "Straightest geodesics: Φ_t(x, y) = exp(x, t · log(x, y)) (Fig. 4)"),
    ('TANGENT_PROJECTION', "Tangent Projection",
     "Project onto the tangent plane and back onto the surface (Example 15): fast and approximate"),
)
LAYOUT_ITEMS = (
    ('SINGLE', "One Curve", "One Bézier curve of degree n − 1 on all the control points"),
    ('C0', "Chain, C⁰", "Bézier segments of the chosen degree sharing their end points"),
    ('C1', "Chain, C¹", "As C⁰, each later segment's first handle mirrored through the junction by exp and log"),
)
#: Seconds without further changes to a mesh before the curves on it rebuild (while sculpting,
#: once the stroke pauses rather than at every dab).
UPDATE_DELAY = 0.3
#: Mesh surfaces kept set up, by fingerprint of their evaluated geometry.
CACHED_SURFACES = 2
_surfaces = OrderedDict()
_pending = {}          # curve object name → when its mesh last changed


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


def _mesh_gone(settings):
    """Whether a curve's mesh is missing (then said in its status)."""
    if settings.mesh is not None and settings.mesh.type == 'MESH':
        return False
    settings.status = "the curve's mesh is gone: pick a mesh object in the panel"
    return True


def rebuild(obj, depsgraph=None):
    """Re-evaluate a curve on a mesh from the settings and control points stored on it, rebinding
    the controls to the mesh as it is now, at once. Returns an error text (kept in
    settings.status) or ""; on failure the last good curve stays."""
    settings = obj.manifold_bezier
    mesh_obj = settings.mesh
    if _mesh_gone(settings):
        return settings.status
    WORKER.supersede(obj.name_full)
    window_manager = bpy.context.window_manager
    window_manager.progress_begin(0, 2)
    try:
        with WORKER.engine():
            surface = surface_of(mesh_obj, depsgraph or bpy.context.evaluated_depsgraph_get())
            window_manager.progress_update(1)
            controls = curves.bind(surface, *stored_controls(settings))
            positions, _, _ = evaluate(surface, controls, settings)
    except manifolds.ManifoldError as error:
        settings.status = str(error)
        return settings.status
    finally:
        window_manager.progress_end()
    keep_curve(obj, surface, controls, positions)
    return ""


def rebuild_curve(obj):
    """Rebuild a Manifold Bézier curve of any kind from its stored settings, at once."""
    return (rebuild if obj.manifold_bezier.kind == 'MESH' else sphere_curves.rebuild)(obj)


# -- updates in the worker thread -----------------------------------------------------------------
#: The engine's thread for live updates: a sculpt stroke or a panel edit starts one, and the
#: viewport stays responsive while it runs.
WORKER = worker.Worker()
#: Seconds between looks for finished updates while the worker is busy.
POLL_INTERVAL = 0.05


#: Whether live updates go to the worker thread; None: outside background mode, where timers run
#: to apply their results (tests set it and apply the results themselves).
UPDATES_IN_WORKER = None


def _in_worker(asynchronous):
    if asynchronous is not None:
        return asynchronous
    return not bpy.app.background if UPDATES_IN_WORKER is None else UPDATES_IN_WORKER


def rebuild_later(obj, depsgraph=None, asynchronous=None):
    """Rebuild a curve after a change: a curve on a mesh in the worker thread (the result applied
    by `apply_finished` on the main thread), unless in background mode, where no timers run to
    apply it and the rebuild is done at once; other curves are fast and rebuilt at once."""
    settings = obj.manifold_bezier
    if settings.kind != 'MESH':
        return sphere_curves.rebuild(obj)
    if not _in_worker(asynchronous):
        return rebuild(obj, depsgraph)
    mesh_obj = settings.mesh
    if _mesh_gone(settings):
        return settings.status
    try:
        geometry = read_mesh(mesh_obj, depsgraph or bpy.context.evaluated_depsgraph_get())
    except manifolds.ManifoldError as error:
        settings.status = str(error)
        return settings.status
    WORKER.submit(obj.name_full, curve_job(geometry, mesh_obj.name, stored_controls(settings),
                                          SimpleNamespace(**{name: getattr(settings, name) for name in CURVE_OPTIONS})))
    if not bpy.app.timers.is_registered(apply_finished):
        bpy.app.timers.register(apply_finished, first_interval=POLL_INTERVAL)
    return ""


def curve_job(geometry, mesh_name, stored, options):
    """The engine work of one curve update, for the worker thread: no bpy in here."""
    def work(should_stop):
        surface = surface_for(*geometry, mesh_name)
        surface.should_stop = should_stop
        try:
            controls = curves.bind(surface, *stored)
            positions, _, _ = evaluate(surface, controls, options)
        finally:
            surface.should_stop = None
        return surface, controls, positions
    return work


def apply_finished():
    """Keep the curves the worker finished (a timer on the main thread); look again while it is
    busy. A curve renamed, removed or changed again meanwhile is left to its newer update."""
    for name, result in WORKER.finished():
        obj = bpy.data.objects.get(name)
        if obj is None or obj.type != 'CURVE' or obj.manifold_bezier.kind != 'MESH':
            continue
        if isinstance(result, manifolds.ManifoldError):
            obj.manifold_bezier.status = str(result)
        elif isinstance(result, Exception):
            obj.manifold_bezier.status = f"the update failed: {result!r}"
        else:
            keep_curve(obj, *result)         # the depsgraph then reports it to surfaces along it
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            for region in area.regions if area.type == 'VIEW_3D' else ():
                if region.type == 'UI':
                    region.tag_redraw()     # the sidebar's "Updating" label, not the viewport
    return POLL_INTERVAL if WORKER.busy() else None


def updating(obj):
    """Whether an update of this curve is under way in the worker thread."""
    return WORKER.pending(obj.name_full)


@persistent
def drop_updates(*_):
    """Undo, redo and loading a file change the curves under the worker: drop its results."""
    WORKER.supersede()
    _pending.clear()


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


class MBEZIER_PG_picked_point(bpy.types.PropertyGroup):
    co: FloatVectorProperty(size=3, subtype='TRANSLATION')


class CurveOptions:
    """The options of a curve on a mesh, shared by the operators that make one."""
    geodesic: EnumProperty(name="Geodesic", items=GEODESIC_ITEMS, default='SHORTEST')
    evaluation: EnumProperty(name="Evaluation", items=EVALUATION_ITEMS, default='DIRECT')
    samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000,
                         description="Points per Bézier segment (direct and interpolating evaluation)")
    depth: IntProperty(name="Subdivision Depth", default=6, min=0, max=16)
    layout: EnumProperty(name="Layout", items=LAYOUT_ITEMS, default='SINGLE')
    degree: IntProperty(name="Segment Degree", default=3, min=1, max=12)
    cyclic: BoolProperty(name="Closed", default=False)
    offset: FloatProperty(name="Normal Offset", default=0.0, subtype='DISTANCE', soft_min=-1.0, soft_max=1.0,
                          description="Lift the curve off the surface along its smooth normal")
    bevel_depth: FloatProperty(name="Bevel Depth", default=0.01, min=0.0, subtype='DISTANCE')

    def apply_preferences(self, context):
        """Options the caller did not set take the defaults from the preferences."""
        preferences = addon_preferences(context)
        if preferences is None:
            return
        for name in ("geodesic", "evaluation", "samples", "offset"):
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(preferences, f"default_{name}"))


class MBEZIER_OT_add_mesh_curve(CurveOptions, bpy.types.Operator):
    """Add a Bézier curve on the active mesh's surface: through the vertices selected one by one in
    Edit Mode, or the selected empties (sorted by name)"""
    bl_idname = "mbezier.add_mesh_curve"
    bl_label = "Curve on Mesh"
    bl_options = {'REGISTER', 'UNDO'}

    picked: CollectionProperty(type=MBEZIER_PG_picked_point, options={'HIDDEN', 'SKIP_SAVE'})

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == 'MESH'

    def _positions(self, context, mesh_obj):
        """Control positions in the mesh's local space, and where they came from."""
        if len(self.picked):
            return read_vectors(self.picked), f"{len(self.picked)} picked points"
        if mesh_obj.mode == 'EDIT':
            return selected_vertices_in_order(mesh_obj), "the selected vertices"
        empties = sorted((o for o in context.selected_objects if o.type == 'EMPTY'), key=lambda o: o.name)
        if len(empties) >= 2:
            return to_local(mesh_obj, object_locations(empties)), f"{len(empties)} empties"
        raise manifolds.ManifoldError("no control points: select vertices one by one in Edit Mode, or two or "
                                      "more empties, or use Draw Curve on Mesh")

    def execute(self, context):
        self.apply_preferences(context)
        mesh_obj = context.active_object
        try:
            positions, source = self._positions(context, mesh_obj)
            with WORKER.engine():
                surface = surface_of(mesh_obj, context.evaluated_depsgraph_get())
                controls = as_kept(surface, curves.bind(surface, positions))
                points, _, _ = evaluate(surface, controls, self)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        if mesh_obj.mode == 'EDIT':
            bpy.ops.object.mode_set(mode='OBJECT')       # to make the new curve the active object
        obj = new_curve_object(context, f"{mesh_obj.name} Curve", self.bevel_depth)
        settings = obj.manifold_bezier
        with updates_suspended(settings):
            settings.kind = 'MESH'
            settings.mesh = mesh_obj
            for name in CURVE_OPTIONS:
                setattr(settings, name, getattr(self, name))
        keep_curve(obj, surface, controls, points)
        self.report({'INFO'}, f"Curve of {len(points)} points on {mesh_obj.name} from {source}")
        return {'FINISHED'}


class PickSession:
    """The state and logic of the draw tool, apart from events: control points placed on a mesh
    by rays (world space), moved and deleted. Tested directly, since background Blender sends no
    events."""

    def __init__(self, mesh_obj, depsgraph):
        self.obj, self.depsgraph = mesh_obj, depsgraph
        with WORKER.engine():
            self.surface = surface_of(mesh_obj, depsgraph)
        self.points = []                                 # local positions on the surface
        self.grab_radius = 0.02 * self.surface.scale

    def hit(self, origin, direction):
        """The local surface position where a world ray first meets the mesh, or None."""
        inverse = self.obj.matrix_world.inverted()
        local_origin = inverse @ origin
        local_direction = (inverse.to_3x3() @ direction).normalized()
        found, location, _, _ = self.obj.ray_cast(local_origin, local_direction, depsgraph=self.depsgraph)
        if not found:
            return None
        point, _ = self.surface.closest_points(np.array([location[:]]))
        return self.surface.positions(point)[0]

    def near(self, position):
        """The index of the control point within grab reach of a position, or −1."""
        if not self.points:
            return -1
        gaps = np.linalg.norm(np.array(self.points) - position, axis=1)
        nearest = int(np.argmin(gaps))
        return nearest if gaps[nearest] <= self.grab_radius else -1

    def press(self, origin, direction):
        """Grab the control point under the ray, or add one where it meets the surface; returns
        its index, or −1 when the ray misses the mesh."""
        position = self.hit(origin, direction)
        if position is None:
            return -1
        index = self.near(position)
        if index < 0:
            self.points.append(position)
            index = len(self.points) - 1
        return index

    def drag(self, index, origin, direction):
        position = self.hit(origin, direction)
        if position is not None and 0 <= index < len(self.points):
            self.points[index] = position

    def delete(self, index=-1):
        if self.points:
            del self.points[index]

    def world_points(self):
        return to_world(self.obj, np.array(self.points).reshape(-1, 3))


_sessions = []         # running draw tools, for the overlay

DRAW_HELP = ("Click: add point · Drag: move it · X / Delete: remove the last · Enter: make the curve · "
             "Esc / Right-click: cancel")


class MBEZIER_OT_draw_on_mesh(bpy.types.Operator):
    """Click on the active mesh to place control points, drag them to move, then press Enter to make
    the curve"""
    bl_idname = "mbezier.draw_on_mesh"
    bl_label = "Draw Curve on Mesh"
    # the curve is made by mbezier.add_mesh_curve, which takes the undo step and the redo panel

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and obj.mode == 'OBJECT'

    def invoke(self, context, event):
        if context.area is None or context.area.type != 'VIEW_3D':
            self.report({'ERROR'}, "Draw Curve on Mesh runs in a 3D viewport")
            return {'CANCELLED'}
        try:
            self.session = PickSession(context.active_object, context.evaluated_depsgraph_get())
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self.dragging = -1
        _sessions.append(self.session)
        context.window_manager.modal_handler_add(self)
        context.area.header_text_set(DRAW_HELP)
        context.workspace.status_text_set(DRAW_HELP)
        return {'RUNNING_MODAL'}

    def _ray(self, context, event):
        from bpy_extras import view3d_utils
        coord = (event.mouse_region_x, event.mouse_region_y)
        region, view = context.region, context.region_data
        return (view3d_utils.region_2d_to_origin_3d(region, view, coord),
                view3d_utils.region_2d_to_vector_3d(region, view, coord))

    def modal(self, context, event):
        context.area.tag_redraw()
        pressed = event.value == 'PRESS'
        if event.type == 'LEFTMOUSE':
            self.dragging = self.session.press(*self._ray(context, event)) if pressed else -1
        elif event.type == 'MOUSEMOVE' and self.dragging >= 0:
            self.session.drag(self.dragging, *self._ray(context, event))
        elif event.type in {'X', 'DEL', 'BACK_SPACE'} and pressed:
            self.session.delete()
        elif event.type in {'RET', 'NUMPAD_ENTER'} and pressed:
            if len(self.session.points) < 2:
                self.report({'WARNING'}, "place at least two control points first")
                return {'RUNNING_MODAL'}
            return self._finish(context, confirm=True)
        elif event.type in {'ESC', 'RIGHTMOUSE'} and pressed:
            return self._finish(context, confirm=False)
        elif event.type in {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE'} or event.type.startswith('NDOF'):
            return {'PASS_THROUGH'}                      # let the view navigate
        return {'RUNNING_MODAL'}

    def cancel(self, context):
        self._finish(context, confirm=False)

    def _finish(self, context, confirm):
        if self.session in _sessions:
            _sessions.remove(self.session)
        context.area.header_text_set(None)
        context.workspace.status_text_set(None)
        if not confirm:
            return {'CANCELLED'}
        picked = [{"name": f"p{i}", "co": tuple(p)} for i, p in enumerate(self.session.points)]
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, picked=picked)
        return {'FINISHED'}


def _mesh_curve(context):
    obj = context.active_object
    if obj is None or obj.type != 'CURVE' or obj.manifold_bezier.kind != 'MESH':
        return None
    return obj


class ControlEdit:
    """An edit of the active mesh curve's control points (`changed(phi, surface points, settings)`
    → new surface points), kept with the curve it makes; on errors a report, and the curve as it was."""
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Index", default=0, min=0)

    @classmethod
    def poll(cls, context):
        return _mesh_curve(context) is not None

    def execute(self, context):
        obj = _mesh_curve(context)
        settings = obj.manifold_bezier
        WORKER.supersede(obj.name_full)
        try:
            with WORKER.engine():
                surface = surface_of(settings.mesh, context.evaluated_depsgraph_get())
                controls = curves.bind(surface, *stored_controls(settings))
                changed = self.changed(curves.geodesic_function(surface, settings.geodesic), controls, settings)
                changed = as_kept(surface, changed)
                positions, _, _ = evaluate(surface, changed, settings)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        keep_curve(obj, surface, changed, positions)
        return {'FINISHED'}


class MBEZIER_OT_insert_control(ControlEdit, bpy.types.Operator):
    """Insert control points after this one: in a chain, split its segment in two by de Casteljau
    subdivision; in one curve, add the geodesic midpoint to the next point"""
    bl_idname = "mbezier.insert_control"
    bl_label = "Insert Control Point"

    def changed(self, phi, controls, settings):
        return splines.split_segment(phi, controls, settings.layout, settings.degree, self.index, settings.cyclic)


class MBEZIER_OT_delete_control(ControlEdit, bpy.types.Operator):
    """Delete this control point (in a chain, the segment's points after it, so the chain stays whole)"""
    bl_idname = "mbezier.delete_control"
    bl_label = "Delete Control Point"

    def changed(self, phi, controls, settings):
        return controls[splines.remove_points(len(controls), settings.layout, settings.degree, self.index,
                                              settings.cyclic)]


class MBEZIER_OT_rebuild_curve(bpy.types.Operator):
    """Re-evaluate the active Manifold Bézier curve from its stored settings"""
    bl_idname = "mbezier.rebuild_curve"
    bl_label = "Rebuild Curve"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'CURVE' and obj.manifold_bezier.kind != 'NONE'

    def execute(self, context):
        error = rebuild_curve(context.active_object)
        if error:
            self.report({'ERROR'}, error)
            return {'CANCELLED'}
        return {'FINISHED'}


# -- live link ------------------------------------------------------------------------------------
@persistent
def follow_meshes(scene, depsgraph):
    """Mark the curves on meshes whose geometry changed (a depsgraph_update_post handler) and
    rebuild them once the changes pause; at once in background mode, where no timers run."""
    changed = {update.id.original for update in depsgraph.updates
               if isinstance(update.id, (bpy.types.Object, bpy.types.Mesh)) and update.is_updated_geometry}
    if not changed:
        return
    now = time.monotonic()
    for obj in scene.objects:
        settings = getattr(obj, "manifold_bezier", None)
        if settings is None or settings.kind != 'MESH' or settings.building or settings.mesh is None:
            continue
        if settings.mesh in changed or settings.mesh.data in changed:
            _pending[obj.name_full] = now
    if not _pending:
        return
    if bpy.app.background:
        flush(depsgraph)
    elif not bpy.app.timers.is_registered(_flush_when_quiet):
        bpy.app.timers.register(_flush_when_quiet, first_interval=UPDATE_DELAY)


def _flush_when_quiet():
    wait = UPDATE_DELAY - (time.monotonic() - max(_pending.values(), default=0.0))
    if wait > 0:
        return wait                   # the mesh is still changing: look again later
    flush()
    return None


def flush(depsgraph=None, asynchronous=None):
    """Rebuild every curve whose mesh changed since the last flush (in the worker thread outside
    background mode)."""
    asynchronous = _in_worker(asynchronous)
    names = list(_pending)
    _pending.clear()
    for name in names:
        obj = bpy.data.objects.get(name)
        if obj is None or obj.manifold_bezier.kind != 'MESH':
            continue
        if asynchronous:
            rebuild_later(obj, depsgraph, asynchronous=True)
        elif not rebuild(obj, depsgraph):
            surfaces.rebuild_along(obj, bpy.data.objects)


# -- overlay --------------------------------------------------------------------------------------
def overlay_polylines(context):
    """World-space polylines the viewport overlay draws: the active curve's control points on its
    mesh, and the points of every running draw tool."""
    lines = [session.world_points() for session in _sessions]
    obj = _mesh_curve(context)
    if obj is not None and obj.manifold_bezier.mesh is not None and len(obj.manifold_bezier.controls):
        lines.append(to_world(obj.manifold_bezier.mesh, read_vectors(obj.manifold_bezier.controls)))
    return [line for line in lines if len(line)]


def draw_overlay():
    import gpu
    from gpu_extras.batch import batch_for_shader
    shader = gpu.shader.from_builtin('UNIFORM_COLOR')
    gpu.state.point_size_set(8.0)
    gpu.state.depth_test_set('NONE')
    for line in overlay_polylines(bpy.context):
        coords = [tuple(p) for p in line]
        shader.uniform_float("color", (1.0, 0.55, 0.1, 1.0))
        batch_for_shader(shader, 'LINE_STRIP', {"pos": coords}).draw(shader)
        batch_for_shader(shader, 'POINTS', {"pos": coords}).draw(shader)
    gpu.state.point_size_set(1.0)


_overlay = []


def add_overlay():
    """Draw the control polygons in the 3D viewport; nothing to draw in background mode."""
    if not bpy.app.background:
        _overlay.append(bpy.types.SpaceView3D.draw_handler_add(draw_overlay, (), 'WINDOW', 'POST_VIEW'))


def remove_overlay():
    while _overlay:
        bpy.types.SpaceView3D.draw_handler_remove(_overlay.pop(), 'WINDOW')


def draw_add_menu(menu, context):
    menu.layout.operator(MBEZIER_OT_add_mesh_curve.bl_idname, icon='OUTLINER_OB_CURVE')
    menu.layout.operator(MBEZIER_OT_draw_on_mesh.bl_idname, icon='GREASEPENCIL')


def draw_vertex_menu(menu, context):
    menu.layout.separator()
    menu.layout.operator(MBEZIER_OT_add_mesh_curve.bl_idname, text="Curve on Mesh Through Selected",
                         icon='OUTLINER_OB_CURVE')


classes = (MBEZIER_PG_picked_point, MBEZIER_OT_add_mesh_curve, MBEZIER_OT_draw_on_mesh,
           MBEZIER_OT_insert_control, MBEZIER_OT_delete_control, MBEZIER_OT_rebuild_curve)
