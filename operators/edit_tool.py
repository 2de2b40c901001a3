"""The edit tool: with a curve on a mesh active, drag its control points over the surface, click on
the curve to insert a point there, X over a point deletes it; the same keys as the draw tool. The
curve follows each change, and the whole edit is one undo step (Esc puts it back as it was)."""

import bpy

from .. import manifolds
from ..manifolds import splines
from ..manifolds.mesh import curves
from .curve_state import (active_mesh_curve, bind_controls, checked_options, evaluate, keep_curve, store_controls,
                          stored_controls)
from .draw_tool import SurfacePicker, ViewportTool
from .live import WORKER, key, rebuild_later


class EditSession(SurfacePicker):
    """The state and logic of the edit tool, apart from events: a curve's control points as
    surface points, grabbed and moved by rays, inserted where a ray meets the curve, deleted."""

    def __init__(self, curve, depsgraph):
        settings = curve.manifold_bezier
        super().__init__(settings.mesh, depsgraph)
        self.curve = curve
        self.options = checked_options(settings)
        with WORKER.engine():
            self.controls = bind_controls(self.shape, stored_controls(settings))
        self.start_controls = self.controls.copy()
        self.error = ""
        self.moved = False
        self._evaluate(self.controls)

    def _evaluate(self, controls):
        with WORKER.engine():
            self.curve_positions, _, _ = evaluate(self.shape.surface, controls, self.options)

    def control_positions(self):
        return self.shape.surface.positions(self.controls)

    def apply(self, controls):
        """Make `controls` the curve's, rebuilt at once; on an error the curve stays as it was and
        the session says why. Returns whether it was applied."""
        WORKER.supersede(key(self.curve))
        try:
            self._evaluate(controls)
        except manifolds.ManifoldError as error:
            self.error = str(error)
            return False
        if not keep_curve(self.curve, self.shape, controls, self.curve_positions):
            self.error = self.curve.manifold_bezier.status
            return False
        self.controls = controls
        return True

    def press(self, origin, direction):
        """Grab the control point under the ray, or insert one where the ray meets the curve;
        returns the grabbed point's index, or −1."""
        point = self.hit(origin, direction)
        if point is None:
            return -1
        position = self.position(point)
        index = self.nearest_within_reach(self.control_positions(), position)
        if index >= 0:
            return index
        sample = self.nearest_within_reach(self.curve_positions, position)
        if sample < 0:
            return -1
        return self.insert(sample, point)

    def insert(self, sample, point):
        """Insert a control point where the curve's `sample`-th point is; returns its index."""
        options = self.options
        count = len(splines.segment_indices(len(self.controls), options.layout, options.degree, options.cyclic))
        per_segment = splines.samples_per_segment(options.evaluation, options.samples, options.depth)
        segment, t = splines.parameter_of(sample, count, per_segment)
        phi = curves.geodesic_function(self.shape.surface, options.geodesic)
        try:
            with WORKER.engine():
                inserted, index = splines.insert_at(phi, self.controls, options.layout, options.degree, segment, t,
                                                    point, options.cyclic)
        except manifolds.ManifoldError as error:
            self.error = str(error)
            return -1
        return index if self.apply(self.shape.kept(inserted)) else -1

    def drag(self, index, origin, direction):
        """Move a control point to where the ray meets the surface; the curve follows through the
        live-update path (the worker thread, newest drag first), so a heavy mesh keeps the
        viewport responsive."""
        point = self.hit(origin, direction)
        if point is not None and 0 <= index < len(self.controls):
            self.controls = self.controls.copy()
            self.controls[index] = self.shape.kept(point[None])[0]
            self.moved = True
            store_controls(self.curve, self.shape, self.controls)
            rebuild_later(self.curve, geometry=self.shape.geometry)

    def release(self):
        """After a drag, the curve is rebuilt through the moved point at once."""
        if self.moved:
            self.moved = False
            self.apply(self.controls)

    def delete(self, origin, direction):
        """Delete the control point under the ray (in a chain, with its segment's points, so the
        chain stays whole)."""
        point = self.hit(origin, direction)
        index = -1 if point is None else self.nearest_within_reach(self.control_positions(), self.position(point))
        if index < 0:
            return
        options = self.options
        try:
            keep = splines.remove_points(len(self.controls), options.layout, options.degree, index, options.cyclic)
        except manifolds.ManifoldError as error:
            self.error = str(error)
            return
        self.apply(self.controls[keep])

    def cancel(self):
        """Put the curve back as it was when the tool started."""
        self.apply(self.start_controls)

    def world_points(self):
        return self.shape.geometry.to_world(self.control_positions())


EDIT_HELP = ("Drag a point: move it over the surface · Click on the curve: insert a point · X / Delete over a "
             "point: remove it · Enter: done · Esc / Right-click: undo the edit · the view navigates as usual")


class MBEZIER_OT_edit_on_mesh(ViewportTool, bpy.types.Operator):
    bl_idname = "mbezier.edit_on_mesh"
    bl_label = "Edit Curve on Mesh"
    bl_description = ("Edit the active curve on a mesh in the viewport: drag its control points over the surface, "
                      "click on the curve to insert a point, X to delete one")
    bl_options = {'REGISTER', 'UNDO'}
    HELP = EDIT_HELP

    @classmethod
    def poll(cls, context):
        obj = active_mesh_curve(context)
        return obj is not None and obj.mode == 'OBJECT' and obj.manifold_bezier.mesh is not None

    def start(self, context):
        return EditSession(context.active_object, context.evaluated_depsgraph_get())

    def ready(self):
        return True

    def confirm(self, context):
        return {'FINISHED'}

    def dismiss(self, context):
        self.session.cancel()
        return {'CANCELLED'}


classes = (MBEZIER_OT_edit_on_mesh,)
