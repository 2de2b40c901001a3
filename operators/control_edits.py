"""Edits of a curve's control points from the sidebar: insert, delete, rebuild."""

import bpy
from bpy.props import IntProperty

from .. import manifolds
from ..manifolds import splines
from ..manifolds.mesh import curves
from .curve_state import (active_mesh_curve, bind_controls, checked_options, evaluate, keep_curve, mesh_gone,
                          stored_controls)
from .live import WORKER, key, rebuild_curve
from .mesh_reading import read_geometry, shape_for


class ControlEdit:
    """An edit of the active mesh curve's control points (`changed(phi, surface points, settings)`
    → new surface points), kept with the curve it makes; on errors a report, and the curve as it was."""
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Index", default=0, min=0, description="Which control point (p0 is the first)")

    @classmethod
    def poll(cls, context):
        return active_mesh_curve(context) is not None

    def execute(self, context):
        obj = active_mesh_curve(context)
        settings = obj.manifold_bezier
        if mesh_gone(obj):
            self.report({'ERROR'}, settings.status)
            return {'CANCELLED'}
        WORKER.supersede(key(obj))
        try:
            options = checked_options(settings)
            geometry = read_geometry(settings.mesh, context.evaluated_depsgraph_get())
            with WORKER.engine():
                shape = shape_for(geometry)
                controls = bind_controls(shape, stored_controls(settings))
                phi = curves.geodesic_function(shape.surface, options.geodesic)
                changed = shape.kept(self.changed(phi, controls, options))
                positions, _, _ = evaluate(shape.surface, changed, options)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        if not keep_curve(obj, shape, changed, positions):
            self.report({'ERROR'}, settings.status)
            return {'CANCELLED'}
        return {'FINISHED'}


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


class MBEZIER_OT_rebuild_curve(bpy.types.Operator):
    bl_description = ("Work the active Manifold Bézier curve out again from its settings (changes made to its points "
                      "by hand are dropped)")
    bl_idname = "mbezier.rebuild_curve"
    bl_label = "Rebuild Curve"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'CURVE' and obj.manifold_bezier.kind != 'NONE'

    def execute(self, context):
        error = rebuild_curve(context.active_object, force=True)
        if error:
            self.report({'ERROR'}, error)
            return {'CANCELLED'}
        return {'FINISHED'}


classes = (MBEZIER_OT_insert_control, MBEZIER_OT_delete_control, MBEZIER_OT_rebuild_curve)
