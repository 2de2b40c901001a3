"""Settings of a baked rigid-body motion, stored on the animated object (saved in the .blend)."""

import bpy
from bpy.props import (CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty,
                       PointerProperty, StringProperty, BoolProperty)

from ..operators import motions


def _rebake(self, context):
    """A changed setting bakes the motion again (not while the settings are being filled in)."""
    settings = self.id_data.manifold_bezier_motion
    if settings.kind != 'NONE' and not settings.building:
        motions.rebake(self.id_data)


class MBEZIER_PG_motion_pose(bpy.types.PropertyGroup):
    location: FloatVectorProperty(name="Location", size=3, subtype='TRANSLATION', update=_rebake,
                                  description="Where the key pose is (world space, or the object's own space "
                                              "for keyed poses)")
    rotation: FloatVectorProperty(name="Rotation", size=4, subtype='QUATERNION', default=(1.0, 0.0, 0.0, 0.0),
                                  update=_rebake, description="How the key pose is turned (a quaternion)")
    frame: FloatProperty(name="Frame", description="The frame the motion passes this pose at (interpolating and "
                                                   "smooth curves)")
    source: PointerProperty(name="Object", type=bpy.types.Object,
                            description="The object this key pose follows (its location and rotation)")


class MBEZIER_PG_motion(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=(('NONE', "None", "No baked motion"),
                                           ('MOTION', "Motion", "A rigid-body motion baked from key poses")),
                       default='NONE', description="Whether this object's animation is a baked motion")
    source: EnumProperty(name="Key Poses", items=motions.SOURCE_ITEMS, default='OBJECTS',
                         description="Where the key poses came from")
    geometry: EnumProperty(name="Geometry", items=motions.GEOMETRY_ITEMS, default='SCREW', update=_rebake,
                           description="How the motion goes from pose to pose")
    evaluation: EnumProperty(name="Curve", items=motions.EVALUATION_ITEMS, default='C1', update=_rebake,
                             description="Which curve through the key poses")
    frame_start: IntProperty(name="Start", default=1, update=_rebake, description="First frame keyed")
    frame_end: IntProperty(name="End", default=250, update=_rebake, description="Last frame keyed")
    trail_count: IntProperty(name="Pose Trail", default=0, min=0, soft_max=64, max=1000, update=_rebake,
                             description="Copies of the object along the motion (0: none)")
    trail: PointerProperty(name="Trail Collection", type=bpy.types.Collection,
                           description="The collection holding the pose trail's copies")
    controls: CollectionProperty(type=MBEZIER_PG_motion_pose, name="Key Poses",
                                 description="The key poses, in order")
    status: StringProperty(name="Status", description="Why the last bake failed (empty when it worked)")
    building: BoolProperty(options={'HIDDEN', 'SKIP_SAVE'})


classes = (MBEZIER_PG_motion_pose, MBEZIER_PG_motion)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Object.manifold_bezier_motion = PointerProperty(type=MBEZIER_PG_motion)


def unregister():
    del bpy.types.Object.manifold_bezier_motion
    _unregister_classes()
