"""Figure 2: the closest-point projection onto SE(3) refining the poses of a rigid body (Example
16): four key poses of a body and the poses between them on the projected Bézier curve, made by
the Bake Rigid Motion tool with its pose trail."""

import bpy
import numpy as np
from mathutils import Euler, Matrix

from . import stage

GIVEN, REFINED = (0.2, 0.45, 0.8), (0.95, 0.65, 0.2)
#: (location, Euler angles) of the key poses: the body climbs, turns about its axis and tips over.
KEY_POSES = (((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), ((2.0, 1.6, 1.0), (0.6, 0.2, 1.2)),
             ((4.4, -0.8, 1.6), (1.3, -0.4, 2.0)), ((6.4, 0.6, 0.2), (2.0, 0.3, 3.0)))
#: Key poses are drawn a little larger than the body: where a refined pose meets one (the ends of a
#: Bézier motion), the key pose shows.
KEY_SCALE = 1.06


def body(name, rgb):
    """An asymmetric body (a cone on a box, so every turn shows) as a mesh object."""
    bpy.ops.mesh.primitive_cone_add(vertices=24, radius1=0.35, depth=1.0, location=(0.0, 0.0, 0.5))
    cone = bpy.context.active_object
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.25, 0.0, -0.05), scale=(0.5, 0.3, 0.1))
    bpy.context.active_object.select_set(True)
    cone.select_set(True)
    bpy.context.view_layer.objects.active = cone
    bpy.ops.object.join()
    obj = stage.shade_smooth(bpy.context.active_object)
    obj.name = name
    bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    return stage.paint(obj, rgb, name)


def figure_2(trail=9):
    """The key poses (blue) and `trail` poses of the projected Bézier motion between them (orange)."""
    keys = []
    for i, (location, angles) in enumerate(KEY_POSES):
        key = body(f"Key pose {i}", GIVEN)
        key.matrix_world = Matrix.LocRotScale(location, Euler(angles), (KEY_SCALE,) * 3)   # scale split off
        keys.append(key)
    moving = body("Rigid body", REFINED)
    for obj in bpy.context.selected_objects:
        obj.select_set(False)
    for key in keys:
        key.select_set(True)
    moving.select_set(True)
    bpy.context.view_layer.objects.active = moving
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 61
    result = bpy.ops.mbezier.bake_motion(geometry='PROJECTION', evaluation='BEZIER', trail_count=trail)
    if result != {'FINISHED'}:
        raise RuntimeError(f"Bake Rigid Motion did not finish ({result})")
    moving.hide_render = True                  # at frame 1 it covers the first key pose; its trail shows the motion
    scene.frame_set(1)
    centre = np.mean([location for location, _ in KEY_POSES], axis=0)
    stage.camera(tuple(centre + (-1.0, -8.0, 6.0)), target=tuple(centre + (0.0, 0.0, 0.3)), lens=34)
