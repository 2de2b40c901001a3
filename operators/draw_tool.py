"""The draw tool: click on a mesh to place control points, drag to move them, Enter makes the
curve (by mbezier.add_mesh_curve)."""

import bpy
import numpy as np

from .. import manifolds
from .blender_io import to_world
from .live import WORKER
from .mesh_reading import read_geometry, shape_for


class SurfacePicker:
    """Rays from the viewport onto a mesh's surface as it stands in the world (its Shape)."""

    def __init__(self, mesh_obj, depsgraph):
        self.obj, self.depsgraph = mesh_obj, depsgraph
        geometry = read_geometry(mesh_obj, depsgraph)
        with WORKER.engine():
            self.shape = shape_for(geometry)
        self.grab_radius = 0.02 * self.shape.surface.scale          # world units

    def hit(self, origin, direction):
        """The surface point (4,) where a world ray first meets the mesh, or None."""
        inverse = self.obj.matrix_world.inverted()
        local_origin = inverse @ origin
        local_direction = (inverse.to_3x3() @ direction).normalized()
        found, location, _, _ = self.obj.ray_cast(local_origin, local_direction, depsgraph=self.depsgraph)
        if not found:
            return None
        return self.shape.nearest(np.array([location[:]]))[0]

    def position(self, point):
        """The world-shape position (3,) of a surface point."""
        return self.shape.surface.positions(point)


class PickSession(SurfacePicker):
    """The state and logic of the draw tool, apart from events: control points placed on a mesh
    by rays (world space), moved and deleted. Tested directly, since background Blender sends no
    events."""

    def __init__(self, mesh_obj, depsgraph):
        super().__init__(mesh_obj, depsgraph)
        self.points = []                                 # positions on the surface, in its world shape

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
        point = self.hit(origin, direction)
        if point is None:
            return -1
        position = self.position(point)
        index = self.near(position)
        if index < 0:
            self.points.append(position)
            index = len(self.points) - 1
        return index

    def drag(self, index, origin, direction):
        point = self.hit(origin, direction)
        if point is not None and 0 <= index < len(self.points):
            self.points[index] = self.position(point)

    def delete(self, index=-1):
        if self.points:
            del self.points[index]

    def local_points(self):
        """The placed points in the mesh's local space (k, 3), as mbezier.add_mesh_curve takes them."""
        return self.shape.geometry.to_local(np.array(self.points).reshape(-1, 3))

    def world_points(self):
        return to_world(self.obj, self.local_points())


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
        picked = [{"name": f"p{i}", "co": tuple(p)} for i, p in enumerate(self.session.local_points())]
        bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, picked=picked)
        return {'FINISHED'}


classes = (MBEZIER_OT_draw_on_mesh,)
