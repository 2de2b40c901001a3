"""The viewport tools' common ground, and the draw tool: click on a mesh to place control points,
drag to move them, Enter makes the curve (by mbezier.add_mesh_curve).

A tool's logic lives in a session object (rays in, control points out) with a `handle(event,
ray, navigation)` that says what an event does; the modal operator only turns Blender's events
into rays. Background Blender sends no events, so the tests drive the sessions with synthetic
events and rays."""

import bpy
import numpy as np

from .. import manifolds
from .blender_io import to_world
from .live import WORKER
from .mesh_reading import read_geometry, shape_for
from .viewport_keys import is_navigation, navigation_items

#: Viewport tools under way, for the overlay.
running = []

CONFIRM_KEYS = frozenset({'RET', 'NUMPAD_ENTER'})
CANCEL_KEYS = frozenset({'ESC', 'RIGHTMOUSE'})
DELETE_KEYS = frozenset({'X', 'DEL', 'BACK_SPACE'})


class SurfacePicker:
    """Rays from the viewport onto a mesh's surface as it stands in the world (its Shape)."""

    def __init__(self, mesh_obj, depsgraph):
        self.obj, self.depsgraph = mesh_obj, depsgraph
        geometry = read_geometry(mesh_obj, depsgraph)
        with WORKER.engine():
            self.shape = shape_for(geometry)
        self.grab_radius = 0.02 * self.shape.surface.scale          # world units
        self.dragging = -1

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

    def nearest_within_reach(self, positions, position):
        """The index of the row of `positions` (k, 3) nearest `position` within grab reach, or −1."""
        if len(positions) == 0:
            return -1
        gaps = np.linalg.norm(np.asarray(positions) - position, axis=1)
        nearest = int(np.argmin(gaps))
        return nearest if gaps[nearest] <= self.grab_radius else -1

    def handle(self, event, ray, navigation):
        """What an event does: 'PASS_THROUGH' (the view navigates), 'RUNNING_MODAL', 'FINISH' or
        'CANCEL'. `ray()` gives the world ray (origin, direction) under the mouse."""
        pressed = event.value == 'PRESS'
        if is_navigation(event, navigation):
            return 'PASS_THROUGH'
        if event.type == 'LEFTMOUSE':
            if pressed:
                self.dragging = self.press(*ray())
            else:
                self.release()
                self.dragging = -1
        elif event.type == 'MOUSEMOVE' and self.dragging >= 0:
            self.drag(self.dragging, *ray())
        elif event.type in DELETE_KEYS and pressed:
            self.delete(*ray())
        elif event.type in CONFIRM_KEYS and pressed:
            return 'FINISH'
        elif event.type in CANCEL_KEYS and pressed:
            return 'CANCEL'
        return 'RUNNING_MODAL'

    def release(self):
        """The mouse button let go after a press or a drag."""


class PickSession(SurfacePicker):
    """The state and logic of the draw tool, apart from events: control points placed on a mesh
    by rays (world space), moved and deleted."""

    def __init__(self, mesh_obj, depsgraph):
        super().__init__(mesh_obj, depsgraph)
        self.points = []                                 # positions on the surface, in its world shape

    def near(self, position):
        """The index of the control point within grab reach of a position, or −1."""
        return self.nearest_within_reach(self.points, position)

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

    def delete(self, origin=None, direction=None):
        """Remove the last point placed (the draw tool's X)."""
        if self.points:
            del self.points[-1]

    def local_points(self):
        """The placed points in the mesh's local space (k, 3), as mbezier.add_mesh_curve takes them."""
        return self.shape.geometry.to_local(np.array(self.points).reshape(-1, 3))

    def world_points(self):
        return to_world(self.obj, self.local_points())


class ViewportTool:
    """A modal operator around a session: the viewport check, help in the header and status bar,
    rays from the mouse, and the session's answer to each event."""
    HELP = ""

    def invoke(self, context, event):
        if context.area is None or context.area.type != 'VIEW_3D':
            self.report({'ERROR'}, f"{self.bl_label} runs in a 3D viewport")
            return {'CANCELLED'}
        try:
            self.session = self.start(context)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        self.navigation = navigation_items()
        running.append(self.session)
        context.window_manager.modal_handler_add(self)
        context.area.header_text_set(self.HELP)
        context.workspace.status_text_set(self.HELP)
        return {'RUNNING_MODAL'}

    @staticmethod
    def _ray(context, event):
        from bpy_extras import view3d_utils
        coord = (event.mouse_region_x, event.mouse_region_y)
        region, view = context.region, context.region_data
        return (view3d_utils.region_2d_to_origin_3d(region, view, coord),
                view3d_utils.region_2d_to_vector_3d(region, view, coord))

    def modal(self, context, event):
        context.area.tag_redraw()
        action = self.session.handle(event, lambda: self._ray(context, event), self.navigation)
        message = getattr(self.session, "error", "")
        if message:
            self.report({'WARNING'}, message)
            self.session.error = ""
        if action in {'FINISH', 'CANCEL'}:
            return self._finish(context, confirm=action == 'FINISH')
        return {action}

    def cancel(self, context):
        self._finish(context, confirm=False)

    def _finish(self, context, confirm):
        if confirm and not self.ready():
            return {'RUNNING_MODAL'}
        if self.session in running:
            running.remove(self.session)
        context.area.header_text_set(None)
        context.workspace.status_text_set(None)
        return self.confirm(context) if confirm else self.dismiss(context)


DRAW_HELP = ("Click: add point · Drag: move it · X / Delete: remove the last · Enter: make the curve · "
             "Esc / Right-click: cancel · the view navigates as usual")


class MBEZIER_OT_draw_on_mesh(ViewportTool, bpy.types.Operator):
    bl_idname = "mbezier.draw_on_mesh"
    bl_label = "Draw Curve on Mesh"
    bl_description = ("Click on the active mesh to place control points, drag them to move, then press Enter "
                      "to make the curve")
    # the curve is made by mbezier.add_mesh_curve, which takes the undo step and the redo panel
    HELP = DRAW_HELP

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and obj.mode == 'OBJECT'

    def start(self, context):
        return PickSession(context.active_object, context.evaluated_depsgraph_get())

    def ready(self):
        if len(self.session.points) < 2:
            self.report({'WARNING'}, "place at least two control points first")
            return False
        return True

    def confirm(self, context):
        picked = [{"name": f"p{i}", "co": tuple(p)} for i, p in enumerate(self.session.local_points())]
        bpy.ops.mbezier.add_mesh_curve('INVOKE_DEFAULT', True, picked=picked)
        return {'FINISHED'}

    def dismiss(self, context):
        return {'CANCELLED'}


classes = (MBEZIER_OT_draw_on_mesh,)
