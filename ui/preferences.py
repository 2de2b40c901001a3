"""Tool defaults, in the extension's preferences."""

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty

from ..operators.mesh_curves import GEODESIC_ITEMS
from ..operators.sphere_curves import EVALUATION_ITEMS, SEGMENT_ITEMS


class MBezierPreferences(bpy.types.AddonPreferences):
    # ui/ is one package below the extension's own.
    bl_idname = __package__.rpartition(".")[0]

    default_segment: EnumProperty(name="Segment", items=SEGMENT_ITEMS, default='GEODESIC')
    default_evaluation: EnumProperty(name="Evaluation", items=EVALUATION_ITEMS, default='DIRECT')
    default_samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000)
    default_geodesic: EnumProperty(name="Geodesic on Meshes", items=GEODESIC_ITEMS, default='SHORTEST')
    default_offset: FloatProperty(name="Normal Offset on Meshes", default=0.0, subtype='DISTANCE')

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.label(text="Defaults for new curves")
        for name in ("default_segment", "default_evaluation", "default_samples", "default_geodesic",
                     "default_offset"):
            layout.prop(self, name)


classes = (MBezierPreferences,)
register, unregister = bpy.utils.register_classes_factory(classes)
