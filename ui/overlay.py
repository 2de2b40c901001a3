"""The viewport overlay: the active curve's control points on its mesh and the points of every
running viewport tool, drawn as polylines (nothing in background mode, where there is no GPU)."""

import bpy

from ..operators import draw_tool
from ..operators.blender_io import addon_preferences, read_vectors, to_world
from ..operators.curve_state import active_mesh_curve


def overlay_polylines(context):
    """World-space polylines the viewport overlay draws: the active curve's control points on its
    mesh, and the points of every running viewport tool; none when the preference is off."""
    preferences = addon_preferences(context)
    if preferences is not None and not preferences.show_control_polygon:
        return []
    lines = [session.world_points() for session in draw_tool.running]
    obj = active_mesh_curve(context)
    edited = any(getattr(session, "curve", None) == obj for session in draw_tool.running)
    if obj is not None and not edited and obj.manifold_bezier.mesh is not None and len(obj.manifold_bezier.controls):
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


def register():
    """Draw the control polygons in the 3D viewport; nothing to draw in background mode."""
    if not bpy.app.background:
        _overlay.append(bpy.types.SpaceView3D.draw_handler_add(draw_overlay, (), 'WINDOW', 'POST_VIEW'))


def unregister():
    while _overlay:
        bpy.types.SpaceView3D.draw_handler_remove(_overlay.pop(), 'WINDOW')
