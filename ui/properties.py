"""Settings stored on the objects they describe, so they are saved in the .blend."""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       FloatVectorProperty, IntProperty, PointerProperty, StringProperty)

from ..operators.sphere_curves import EVALUATION_ITEMS, SEGMENT_ITEMS, rebuild


def _rebuild(self, context):
    obj = self.id_data
    if obj.manifold_bezier.kind != 'NONE' and not obj.manifold_bezier.building:
        rebuild(obj)


class MBEZIER_PG_control_point(bpy.types.PropertyGroup):
    co: FloatVectorProperty(name="Direction", size=3, subtype='XYZ', update=_rebuild,
                            description="Control point direction (normalised onto the sphere)")


class MBEZIER_PG_curve(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=(
        ('NONE', "None", "Not a Manifold Bézier curve"),
        ('SPHERE', "Sphere", "A Bézier curve on the sphere S²"),
    ), default='NONE')
    segment: EnumProperty(name="Segment", items=SEGMENT_ITEMS, default='GEODESIC', update=_rebuild)
    evaluation: EnumProperty(name="Evaluation", items=EVALUATION_ITEMS, default='DIRECT', update=_rebuild)
    samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000, update=_rebuild)
    depth: IntProperty(name="Subdivision Depth", default=6, min=0, max=16, update=_rebuild)
    radius: FloatProperty(name="Radius", default=1.0, min=1e-6, subtype='DISTANCE', update=_rebuild)
    controls: CollectionProperty(type=MBEZIER_PG_control_point)
    status: StringProperty(name="Status", description="Why the last update failed (empty when it worked)")
    building: BoolProperty(options={'HIDDEN', 'SKIP_SAVE'})


classes = (MBEZIER_PG_control_point, MBEZIER_PG_curve)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Object.manifold_bezier = PointerProperty(type=MBEZIER_PG_curve)


def unregister():
    del bpy.types.Object.manifold_bezier
    _unregister_classes()
