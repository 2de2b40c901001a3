"""Figures 7 and 8: canal surfaces (Example 20), made by the Add Surface tool from control points
(m_i, r_i, n_i) in R³ × R+ × S²: empties whose locations are the centres, whose scales the radii and
whose orientations the circles' normals."""

import bpy
from mathutils import Vector

from . import stage


def control_empty(name, centre, radius, normal):
    """An empty at `centre`, scaled by `radius`, its local Z along `normal`."""
    empty = bpy.data.objects.new(name, None)
    empty.empty_display_type = 'CIRCLE'
    empty.location = centre
    empty.scale = (radius, radius, radius)
    empty.rotation_euler = Vector(normal).to_track_quat('Z', 'Y').to_euler()
    bpy.context.collection.objects.link(empty)
    return empty


def canal(controls, rgb, use_directions, **options):
    """A canal surface through control empties made from `controls` [(centre, radius, normal)]."""
    for obj in bpy.context.selected_objects:
        obj.select_set(False)
    empties = [control_empty(f"Control {i}", *control) for i, control in enumerate(controls)]
    for empty in empties:
        empty.select_set(True)
    bpy.context.view_layer.objects.active = empties[0]
    result = bpy.ops.mbezier.add_surface(kind='CANAL', use_empties=True, use_directions=use_directions,
                                         radius=1.0, **options)
    if result != {'FINISHED'}:
        raise RuntimeError(f"Add Surface did not finish ({result})")
    return stage.paint(bpy.context.active_object, rgb, "Canal surface")


def figure_7():
    """A canal surface whose circles follow the spine: normals along its tangent (n_i from the
    spine), radii growing and shrinking."""
    controls = [((0.0, 0.0, 0.0), 0.25, (1, 0, 0)), ((1.2, 1.0, 0.8), 0.55, (1, 0, 0)),
                ((2.6, -0.8, 0.9), 0.2, (1, 0, 0)), ((3.6, 0.3, 0.0), 0.45, (1, 0, 0))]
    canal(controls, (0.35, 0.62, 0.45), use_directions=False, samples=128, sides=64)
    stage.camera((2.2, -5.4, 3.0), target=(1.8, 0.1, 0.4), lens=42)


def figure_8():
    """A canal surface whose circles' normals are control points of their own on S², leaning away
    from the spine's tangent and turning round it: the tube is sheared where they lean."""
    controls = [((0.0, 0.0, 0.0), 0.3, (1.0, 0.0, 0.3)), ((1.0, 1.2, 0.6), 0.6, (0.3, 0.9, -0.6)),
                ((2.2, -0.6, 1.4), 0.25, (0.6, -0.2, 0.9)), ((3.2, 0.8, 0.4), 0.55, (-0.2, 0.8, 0.6)),
                ((4.0, -0.2, -0.2), 0.3, (1.0, -0.3, -0.4))]
    canal(controls, (0.65, 0.42, 0.7), use_directions=True, samples=160, sides=64)
    stage.camera((2.0, -5.6, 3.2), target=(2.0, 0.2, 0.5), lens=40)
