"""Freeze: a live curve made into a plain Curve object that no longer follows its mesh (or into
a mesh of its tube), or baked into a Grease Pencil stroke. Grease Pencil changed type in Blender
4.3: strokes of drawings with radii in world units, where 4.2 has frames of strokes with a line
width in pixels; both are written."""

import bpy
import numpy as np
from bpy.props import EnumProperty

from .curve_state import is_live
from .sphere_curves import updates_suspended
from .symmetry import twins_of

TARGET_ITEMS = (
    ('CURVE', "Curve", "A plain curve of the same shape, which no longer follows the mesh"),
    ('MESH', "Mesh", "A mesh of the curve's tube (or of its line, without a Bevel Depth), which no longer follows "
                     "the mesh"),
    ('GREASE_PENCIL', "Grease Pencil", "A new Grease Pencil object with one stroke along the curve, as thick as its "
                                       "tube; the live curve stays"),
)
#: A legacy (4.2) Grease Pencil line width, in pixels, per world unit of tube radius: 2000 makes
#: a stroke about as thick as the tube at the default pixel factor.
LEGACY_WIDTH_PER_RADIUS = 2000.0


def world_polyline(obj):
    """The curve's first spline in world space (k, 3), and whether it is closed."""
    spline = obj.data.splines[0]
    flat = np.empty(4 * len(spline.points))
    spline.points.foreach_get("co", flat)
    matrix = np.array(obj.matrix_world)
    return flat.reshape(-1, 4)[:, :3] @ matrix[:3, :3].T + matrix[:3, 3], spline.use_cyclic_u


def to_plain_curve(obj):
    """The live curve becomes a plain curve where it is, no longer parented to its mesh."""
    settings = obj.manifold_bezier
    world = obj.matrix_world.copy()
    with updates_suspended(settings):
        settings.kind = 'NONE'
        settings.mirror = set()
        settings.mirror_of = None
        settings.mirror_axes = ""
        settings.controls.clear()
    settings.status = settings.note = ""
    obj.parent = None
    obj.matrix_world = world


def to_mesh(context, obj):
    """A plain curve replaced by a mesh object of the same name, place and collections."""
    depsgraph = context.evaluated_depsgraph_get()
    mesh = bpy.data.meshes.new_from_object(obj.evaluated_get(depsgraph))
    name, world, collections = obj.name, obj.matrix_world.copy(), list(obj.users_collection)
    materials = [slot.material for slot in obj.material_slots]
    data = obj.data
    bpy.data.objects.remove(obj)
    if data.users == 0:
        bpy.data.curves.remove(data)
    result = bpy.data.objects.new(name, mesh)
    result.matrix_world = world
    for collection in collections:
        collection.objects.link(result)
    for material in materials:
        mesh.materials.append(material)
    return result


def grease_pencil_stroke(context, obj):
    """A new Grease Pencil object with one stroke through the curve's points (world space)."""
    points, cyclic = world_polyline(obj)
    radius = obj.data.bevel_depth
    new_type = hasattr(bpy.data, "grease_pencils_v3")
    pencils = bpy.data.grease_pencils_v3 if new_type else bpy.data.grease_pencils
    data = pencils.new(f"{obj.name} Stroke")
    material = bpy.data.materials.new(f"{obj.name} Stroke")
    bpy.data.materials.create_gpencil_data(material)
    data.materials.append(material)
    layer = data.layers.new("Curve")
    frame = layer.frames.new(context.scene.frame_current)
    if hasattr(frame, "drawing"):
        drawing = frame.drawing
        drawing.add_strokes([len(points)])
        stroke = drawing.strokes[0]
        stroke.cyclic = cyclic
        for point, position in zip(stroke.points, points):
            point.position = position
            point.radius = radius
    else:
        stroke = frame.strokes.new()
        stroke.display_mode = '3DSPACE'
        stroke.points.add(len(points))
        stroke.points.foreach_set("co", points.ravel())
        stroke.use_cyclic = cyclic
        stroke.line_width = int(min(max(round(LEGACY_WIDTH_PER_RADIUS * radius), 1), 1000))
    result = bpy.data.objects.new(f"{obj.name} Stroke", data)
    for collection in obj.users_collection:
        collection.objects.link(result)
    return result


class MBEZIER_OT_freeze_curve(bpy.types.Operator):
    bl_idname = "mbezier.freeze_curve"
    bl_label = "Freeze Curve"
    bl_description = ("Make the selected live curves plain curves or meshes that no longer follow their mesh, or "
                      "bake them into Grease Pencil strokes")
    bl_options = {'REGISTER', 'UNDO'}

    target: EnumProperty(name="Into", items=TARGET_ITEMS, default='CURVE', description="What the curve becomes")

    @classmethod
    def poll(cls, context):
        return any(is_live(obj, None) for obj in cls._chosen(context))

    @staticmethod
    def _chosen(context):
        objects = list(context.selected_objects)
        if context.active_object is not None and context.active_object not in objects:
            objects.append(context.active_object)
        return objects

    def execute(self, context):
        if context.mode != 'OBJECT':
            bpy.ops.object.mode_set(mode='OBJECT')
        context.view_layer.update()              # world matrices of curves parented since the last update
        chosen = [obj for obj in self._chosen(context) if is_live(obj, None)]
        if self.target == 'GREASE_PENCIL':
            made = [grease_pencil_stroke(context, obj) for obj in chosen if obj.data.splines]
            self.report({'INFO'}, f"{len(made)} Grease Pencil stroke(s) baked")
            return {'FINISHED'}
        frozen = chosen + [twin for obj in chosen if obj.manifold_bezier.kind == 'MESH' for twin in twins_of(obj)
                           if twin not in chosen]
        for obj in frozen:
            to_plain_curve(obj)
        if self.target == 'MESH':
            frozen = [to_mesh(context, obj) for obj in frozen]
        self.report({'INFO'}, f"{len(frozen)} curve(s) frozen into {self.target.lower()}es"
                    if self.target == 'MESH' else f"{len(frozen)} curve(s) frozen")
        return {'FINISHED'}


classes = (MBEZIER_OT_freeze_curve,)
