"""Settings of a curve of diffusion tensors, stored on its mesh object (saved in the .blend)."""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty, StringProperty)

from ..operators import tensors


def _rebuild(self, context):
    """A changed setting rebuilds the ellipsoids (not while the settings are being filled in)."""
    settings = self.id_data.manifold_bezier_tensors
    if settings.kind != 'NONE' and not settings.building:
        tensors.rebuild(self.id_data)


class MBEZIER_PG_tensor_control(bpy.types.PropertyGroup):
    tensor: FloatVectorProperty(name="Tensor", size=9, update=_rebuild,
                                description="The control tensor, row by row (symmetric positive definite)")
    centre: FloatVectorProperty(name="Centre", size=3, subtype='TRANSLATION', update=_rebuild,
                                description="Where the control ellipsoid is")
    source: PointerProperty(name="Object", type=bpy.types.Object,
                            description="The object this control ellipsoid follows (its rotation and scale)")


class MBEZIER_PG_tensors(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=(('NONE', "None", "Not a curve of tensors"),
                                           ('TENSORS', "Tensors", "Ellipsoids of a curve of diffusion tensors")),
                       default='NONE', description="Whether this mesh is a curve of tensor ellipsoids")
    segment: EnumProperty(name="Segment", items=tensors.SEGMENT_ITEMS, default='GEODESIC', update=_rebuild,
                          description="How the curve goes from tensor to tensor")
    evaluation: EnumProperty(name="Evaluation", items=tensors.EVALUATION_ITEMS, default='BEZIER', update=_rebuild,
                             description="Which curve of the control tensors")
    count: IntProperty(name="Ellipsoids", default=9, min=2, soft_max=100, max=10000, update=_rebuild,
                       description="Ellipsoids along the curve")
    size: FloatProperty(name="Size", default=1.0, min=1e-12, update=_rebuild,
                        description="How large each ellipsoid is drawn, per unit of its tensor")
    filepath: StringProperty(name="Tensor Field", subtype='FILE_PATH',
                             description="The .npy file the control tensors were read from (read once)")
    controls: CollectionProperty(type=MBEZIER_PG_tensor_control, name="Control Ellipsoids",
                                 description="The control tensors, in order")
    status: StringProperty(name="Status", description="Why the last update failed (empty when it worked)")
    building: BoolProperty(options={'HIDDEN', 'SKIP_SAVE'})


classes = (MBEZIER_PG_tensor_control, MBEZIER_PG_tensors)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Object.manifold_bezier_tensors = PointerProperty(type=MBEZIER_PG_tensors)


def unregister():
    del bpy.types.Object.manifold_bezier_tensors
    _unregister_classes()
