"""Edits of a curve's control points from the sidebar: insert, delete, rebuild."""

import bpy
from bpy.props import IntProperty

from .. import manifolds
from ..manifolds import splines
from ..manifolds.mesh import curves
from .curve_state import (active_mesh_curve, bind_controls, checked_options, evaluate, keep_curve, mesh_gone,
                          stored_controls)
from .live import WORKER, curve_job, key, rebuild_curve
from .long_work import InWorker, object_by_key
from .mesh_reading import read_geometry, shape_for


class CurveWork(InWorker):
    """Work on the active live curve's points (in the worker thread from the buttons, with Esc):
    `_prepare` reads the curve and its mesh, `_curve_job` is the engine work; the result is kept
    with the curve it was made for (by identity, so a rename meanwhile is fine)."""
    force = False

    def _prepare(self, context):
        obj = context.active_object
        settings = obj.manifold_bezier
        if mesh_gone(obj):
            raise manifolds.ManifoldError(settings.status)
        WORKER.supersede(key(obj))                       # this edit is newer than a pending update
        self.curve_key, self.curve_name = key(obj), obj.name
        options = checked_options(settings)
        geometry = read_geometry(settings.mesh, context.evaluated_depsgraph_get())
        stored = stored_controls(settings)
        return lambda progress: self._curve_job(geometry, stored, options, progress)

    def _make(self, context, result):
        obj = object_by_key(self.curve_key)
        if obj is None or mesh_gone(obj):
            return self._failed(context, obj.manifold_bezier.status if obj is not None else
                                f"the curve {self.curve_name!r} is gone")
        if not keep_curve(obj, *result, force=self.force):
            return self._failed(context, obj.manifold_bezier.status)
        return {'FINISHED'}

    def _failed(self, context, message):
        self.report({'ERROR'}, message)
        return {'CANCELLED'}

    def _doing(self):
        return f"{self.bl_label}: {self.curve_name}"


class ControlEdit(CurveWork):
    """An edit of the active mesh curve's control points (`changed(phi, surface points, settings)`
    → new surface points), kept with the curve it makes; on errors a report, and the curve as it was."""
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Index", default=0, min=0, description="Which control point (p0 is the first)")

    @classmethod
    def poll(cls, context):
        return active_mesh_curve(context) is not None

    def _curve_job(self, geometry, stored, options, progress):
        def job(should_stop):
            shape = shape_for(geometry)
            shape.surface.should_stop = should_stop
            try:
                controls = bind_controls(shape, stored)
                phi = curves.geodesic_function(shape.surface, options.geodesic)
                changed = shape.kept(self.changed(phi, controls, options))
                positions, _, _ = evaluate(shape.surface, changed, options, progress)
            finally:
                shape.surface.should_stop = None
            return shape, changed, positions
        return job


class MBEZIER_OT_insert_control(ControlEdit, bpy.types.Operator):
    bl_description = ("Insert control points after this one: in a chain, split its segment in two (the curve keeps "
                      "its shape); in one curve, add the point halfway to the next one")
    bl_idname = "mbezier.insert_control"
    bl_label = "Insert Control Point"

    def changed(self, phi, controls, settings):
        return splines.split_segment(phi, controls, settings.layout, settings.degree, self.index, settings.cyclic)


class MBEZIER_OT_delete_control(ControlEdit, bpy.types.Operator):
    bl_description = "Delete this control point (in a chain, the segment's points after it, so the chain stays whole)"
    bl_idname = "mbezier.delete_control"
    bl_label = "Delete Control Point"

    def changed(self, phi, controls, settings):
        return controls[splines.remove_points(len(controls), settings.layout, settings.degree, self.index,
                                              settings.cyclic)]


class MBEZIER_OT_rebuild_curve(CurveWork, bpy.types.Operator):
    bl_description = ("Work the active Manifold Bézier curve out again from its settings (changes made to its points "
                      "by hand are dropped)")
    bl_idname = "mbezier.rebuild_curve"
    bl_label = "Rebuild Curve"
    bl_options = {'REGISTER', 'UNDO'}
    force = True                                         # hand edits are dropped: that is what it is for

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'CURVE' and obj.manifold_bezier.kind != 'NONE'

    def execute(self, context):
        if context.active_object.manifold_bezier.kind != 'MESH':
            return self._kept(context, rebuild_curve(context.active_object, force=True))     # fast: at once
        return super().execute(context)

    def invoke(self, context, event):
        if context.active_object.manifold_bezier.kind != 'MESH':
            return self.execute(context)
        return super().invoke(context, event)

    def _kept(self, context, error):
        return self._failed(context, error) if error else {'FINISHED'}

    def _curve_job(self, geometry, stored, options, progress):
        return curve_job(self.curve_key, geometry, stored, options, progress, fast_first=False)


classes = (MBEZIER_OT_insert_control, MBEZIER_OT_delete_control, MBEZIER_OT_rebuild_curve)
