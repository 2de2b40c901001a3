"""Bézier curves on mesh surfaces (Fig. 4 and 5 of the paper) as Curve objects that stay linked to
their mesh: the options of a curve and the operator that adds one, from vertices picked in Edit
Mode, from empties or from the draw tool's clicks."""

from itertools import count
from types import SimpleNamespace

import bpy
import numpy as np
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty

from .. import manifolds
from ..manifolds.mesh import curves
from .blender_io import addon_preferences, new_curve_object, object_locations, read_vectors, to_local
from .curve_state import CURVE_OPTIONS, evaluate, keep_curve
from . import live
from .live import WORKER
from .mesh_reading import read_geometry, selected_vertices_in_order, shape_for
from .sphere_curves import EVALUATION_ITEMS, updates_suspended

GEODESIC_ITEMS = (
    ('SHORTEST', "Shortest", "The shortest path over the surface between neighbouring points, exact (Fig. 5 of "
                             "the paper)"),
    ('STRAIGHTEST', "Straightest", "Set off towards the next point and go straight over the surface, turning "
                                   "neither way (Fig. 4); goes on past its end points, so it also serves Interpolate"),
    ('TANGENT_PROJECTION', "Tangent Projection",
     "Fast approximation: a step in the tangent plane, dropped back onto the surface (Example 15). Works while "
     "neighbouring control points are close compared with how much the surface bends between them; otherwise "
     "choose Straightest or Shortest"),
)
LAYOUT_ITEMS = (
    ('SINGLE', "One Curve", "One Bézier curve through all the control points, of degree one less than their number"),
    ('C0', "Chain, C⁰", "Bézier segments of the chosen degree, each starting where the last one ends"),
    ('C1', "Chain, C¹", "As C⁰, and each segment leaves a join as fast and in the same direction as the last "
                        "one arrives (its first handle mirrors the last one's)"),
)


def fix_evaluation(owner, geodesic_name="geodesic", evaluation_name="evaluation"):
    """After a change of geodesic: an evaluation it cannot serve (Interpolate with Shortest) becomes
    Direct. Returns whether it changed."""
    if getattr(owner, evaluation_name) in curves.evaluations_for(getattr(owner, geodesic_name)):
        return False
    setattr(owner, evaluation_name, 'DIRECT')
    return True


def draw_evaluation(layout, owner, geodesic_name="geodesic", evaluation_name="evaluation", text="Evaluation"):
    """The evaluation as buttons for the choices the geodesic can serve, and only those."""
    row = layout.row(align=True, heading=text)
    for choice in curves.evaluations_for(getattr(owner, geodesic_name)):
        row.prop_enum(owner, evaluation_name, choice)


def ui_layout(operator):
    """An operator's UI layout in draw(): its option `layout` (the spline layout) hides the
    attribute, as Blender looks an operator's options up first."""
    try:
        return bpy.types.bpy_struct.__getattribute__(operator, "layout")
    except TypeError:                                    # not a Blender struct (a test's stand-in)
        return operator.layout


#: Bevel Depth of new curves on meshes, as a fraction of the mesh's size, without preferences.
BEVEL_FRACTION = 0.004


class MBEZIER_PG_picked_point(bpy.types.PropertyGroup):
    co: FloatVectorProperty(size=3, subtype='TRANSLATION', description="A picked point, in the mesh's own space")


def _geodesic_changed(self, context):
    fix_evaluation(self)


class CurveOptions:
    """The options of a curve on a mesh, shared by the operators that make one."""
    geodesic: EnumProperty(name="Geodesic", items=GEODESIC_ITEMS, default='SHORTEST', update=_geodesic_changed,
                           description="How each step of the construction goes from point to point over the surface")
    evaluation: EnumProperty(name="Evaluation", items=EVALUATION_ITEMS, default='DIRECT',
                             description="How the points of the curve are found")
    samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000,
                         description="Points along each Bézier segment (Direct and Interpolate)")
    depth: IntProperty(name="Subdivision Depth", default=6, min=0, max=16,
                       description="How many times the control polygon is halved: 2^depth + 1 points per segment")
    layout: EnumProperty(name="Layout", items=LAYOUT_ITEMS, default='SINGLE',
                         description="One curve through all the control points, or a chain of segments")
    degree: IntProperty(name="Segment Degree", default=3, min=1, max=12,
                        description="Degree of each segment of a chain (3: cubic, four points per segment)")
    cyclic: BoolProperty(name="Closed", default=False, description="Close the curve back to its first point")
    offset: FloatProperty(name="Normal Offset", default=0.0, subtype='DISTANCE', soft_min=-1.0, soft_max=1.0,
                          description="Lift the curve off the surface along its smooth normal, in world units "
                                      "(new curves: by their Bevel Depth, so that the tube rests on the surface)")
    bevel_depth: FloatProperty(name="Bevel Depth", default=0.01, min=0.0, subtype='DISTANCE',
                               description="Radius of the tube drawn along the curve, in world units (new curves: a "
                                           "fraction of the mesh's size, set in the preferences)")

    def apply_preferences(self, context):
        """Options the caller did not set take the defaults from the preferences (an evaluation the
        caller asked for stays, to be reported if the geodesic cannot serve it)."""
        preferences = addon_preferences(context)
        if preferences is None:
            return
        asked = self.evaluation if self.properties.is_property_set("evaluation") else None
        for name, default in (("geodesic", "default_geodesic"), ("samples", "default_samples"),
                              ("evaluation", "default_mesh_evaluation")):
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(preferences, default))
        if asked is not None:
            self.evaluation = asked

    def apply_sizes(self, context, size):
        """A Bevel Depth and Normal Offset the caller did not set scale with the mesh (`size`, its
        diagonal in the world), so that the tube is seen and rests on the surface."""
        preferences = addon_preferences(context)
        fraction = BEVEL_FRACTION if preferences is None else preferences.default_bevel_fraction
        on_surface = True if preferences is None else preferences.default_on_surface
        if not self.properties.is_property_set("bevel_depth"):
            self.bevel_depth = fraction * size
        if not self.properties.is_property_set("offset"):
            self.offset = self.bevel_depth if on_surface else 0.0

    def draw(self, context):
        layout, options = ui_layout(self), self.properties
        layout.use_property_split = True
        layout.prop(options, "geodesic")
        draw_evaluation(layout, options)
        layout.prop(options, "depth" if options.evaluation == 'SUBDIVISION' else "samples")
        layout.prop(options, "layout")
        if options.layout != 'SINGLE':
            layout.prop(options, "degree")
        for name in ("cyclic", "offset", "bevel_depth"):
            layout.prop(options, name)


def picked_controls(shape, indices, positions):
    """Surface points of new control points, and a note when picked vertices could only be bound
    to the nearest surface point. A picked vertex is the point Blender shows for it: its own
    vertex of the evaluated mesh, where the modifiers keep the mesh's vertex numbers."""
    renumbered = shape.geometry.renumbered_by
    if indices is None:
        return shape.kept(shape.nearest(positions)), ""
    if renumbered is not None:
        return shape.kept(shape.nearest(positions)), (
            f"the picked vertices are bound to the nearest points of the surface: the {renumbered} modifier "
            "renumbers the mesh's vertices, so Blender cannot tell which point of the surface each one is")
    return shape.kept(shape.surface.at_vertices(indices, "picked vertices")), ""


def creation_job(geometry, indices, positions, options, progress=None):
    """The engine work of a new curve (for the worker thread too: no bpy in here): its shape,
    control points, evaluated points and note."""
    def work(should_stop):
        shape = shape_for(geometry)
        shape.surface.should_stop = should_stop
        try:
            controls, note = picked_controls(shape, indices, positions)
            points, _, _ = evaluate(shape.surface, controls, options, progress)
        finally:
            shape.surface.should_stop = None
        return shape, controls, points, note
    return work


class MBEZIER_OT_add_mesh_curve(CurveOptions, bpy.types.Operator):
    bl_idname = "mbezier.add_mesh_curve"
    bl_label = "Curve on Mesh"
    bl_description = ("Add a Bézier curve on the active mesh's surface: through the vertices selected one by one "
                      "in Edit Mode, or the selected empties (in the order of their names)")
    bl_options = {'REGISTER', 'UNDO'}

    picked: CollectionProperty(type=MBEZIER_PG_picked_point, options={'HIDDEN', 'SKIP_SAVE'})

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == 'MESH'

    def _sources(self, context, mesh_obj):
        """Where the control points come from: (vertex indices of the mesh or None, positions in
        its local space (k, 3), what they are)."""
        if len(self.picked):
            return None, read_vectors(self.picked), f"{len(self.picked)} picked points"
        if mesh_obj.mode == 'EDIT':
            return (*selected_vertices_in_order(mesh_obj), "the selected vertices")
        empties = sorted((o for o in context.selected_objects if o.type == 'EMPTY'), key=lambda o: o.name)
        if len(empties) >= 2:
            return None, to_local(mesh_obj, object_locations(empties)), f"{len(empties)} empties"
        raise manifolds.ManifoldError("no control points: select vertices one by one in Edit Mode, or two or "
                                      "more empties, or use Draw Curve on Mesh")

    def _prepare(self, context):
        """Read what the new curve is made from, on the main thread: the options (with the
        preferences and sizes), the control points' sources, the mesh as Object Mode shows it (a
        mesh in Edit Mode leaves it). Returns the engine work."""
        self.apply_preferences(context)
        mesh_obj = context.active_object
        self.was_editing = mesh_obj.mode == 'EDIT'
        indices, positions, self.source = self._sources(context, mesh_obj)
        if self.was_editing:
            bpy.ops.object.mode_set(mode='OBJECT')       # the surface with every modifier, as the artist sees it
        geometry = read_geometry(mesh_obj, context.evaluated_depsgraph_get())
        self.apply_sizes(context, float(np.linalg.norm(geometry.vertices.max(axis=0) - geometry.vertices.min(axis=0))))
        self.mesh_name = mesh_obj.name
        options = SimpleNamespace(**{name: getattr(self, name) for name in CURVE_OPTIONS})
        return geometry, indices, positions, options

    def _failed(self, context, message):
        mesh_obj = bpy.data.objects.get(self.mesh_name) if getattr(self, "mesh_name", None) else None
        if getattr(self, "was_editing", False) and mesh_obj is not None and mesh_obj.mode != 'EDIT':
            context.view_layer.objects.active = mesh_obj
            bpy.ops.object.mode_set(mode='EDIT')         # as it was
        self.report({'ERROR'}, message)
        return {'CANCELLED'}

    def _make(self, context, made):
        shape, controls, points, note = made
        mesh_obj = bpy.data.objects.get(self.mesh_name)
        if mesh_obj is None:
            return self._failed(context, f"the mesh {self.mesh_name!r} is gone")
        obj = new_curve_object(context, f"{mesh_obj.name} Curve", self.bevel_depth)
        settings = obj.manifold_bezier
        with updates_suspended(settings):
            settings.kind = 'MESH'
            settings.mesh = mesh_obj
            for name in CURVE_OPTIONS:
                setattr(settings, name, getattr(self, name))
            settings.note = note
        keep_curve(obj, shape, controls, points)
        self.report({'INFO'}, f"Curve of {len(points)} points on {mesh_obj.name} from {self.source}")
        return {'FINISHED'}

    def execute(self, context):
        try:
            work = creation_job(*self._prepare(context))
            with WORKER.engine():
                made = work(lambda: False)
        except manifolds.ManifoldError as error:
            return self._failed(context, str(error))
        return self._make(context, made)

    def invoke(self, context, event):
        """Interactively the curve is made in the worker thread: progress in the status bar, and
        Esc cancels (in background mode, at once)."""
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            geometry, indices, positions, options = self._prepare(context)
        except manifolds.ManifoldError as error:
            return self._failed(context, str(error))
        self.job = ("new curve", next(_creations))
        live.submit(self.job, creation_job(geometry, indices, positions, options, live.reporter(self.job)))
        self.timer = context.window_manager.event_timer_add(0.1, window=context.window)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            WORKER.supersede(self.job)
            self._end(context)
            return self._failed(context, "cancelled: no curve made")
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}                       # the view still navigates meanwhile
        live.apply_finished()
        made = live.made.pop(self.job, None)
        if made is None:
            if not WORKER.pending(self.job):             # dropped (an undo, a file loaded)
                self._end(context)
                return {'CANCELLED'}
            context.workspace.status_text_set(
                f"Making the curve on {self.mesh_name}: {live.PROGRESS.get(self.job, 0.0):.0%} · Esc cancels")
            return {'RUNNING_MODAL'}
        self._end(context)
        if isinstance(made, Exception):
            return self._failed(context, str(made) if isinstance(made, manifolds.ManifoldError) else repr(made))
        return self._make(context, made)

    def _end(self, context):
        context.window_manager.event_timer_remove(self.timer)
        context.workspace.status_text_set(None)


_creations = count(1)


classes = (MBEZIER_PG_picked_point, MBEZIER_OT_add_mesh_curve)
