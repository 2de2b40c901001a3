"""Settings stored on the objects they describe, so they are saved in the .blend."""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       FloatVectorProperty, IntProperty, PointerProperty, StringProperty)

from ..operators import live, mesh_curves, surfaces, symmetry
from ..operators.sphere_curves import EVALUATION_ITEMS, SEGMENT_ITEMS, updates_suspended


def _rebuilder(settings_name, rebuild_object):
    """A property update callback that rebuilds the owning object from its settings, unless it
    is not a Manifold Bézier object or its settings are being filled in. A change of settings
    ends the note of the last one."""
    def update(self, context):
        obj = self.id_data
        settings = getattr(obj, settings_name)
        if settings.kind != 'NONE' and not settings.building:
            settings.note = ""
            rebuild_object(obj)
    return update


_rebuild = _rebuilder("manifold_bezier", live.rebuild_later)


def _moved(self, context):
    """A control point's position typed in the panel: it binds to the surface point nearest it."""
    if not self.id_data.manifold_bezier.building:
        self.moved = True
    _rebuild(self, context)


def _geodesic_changed(self, context):
    """A geodesic that cannot serve the evaluation (Tangent Projection and Interpolate) switches it to
    Direct."""
    if self.building:
        return
    with updates_suspended(self):
        switched = self.kind == 'MESH' and mesh_curves.fix_evaluation(self)
    _rebuild(self, context)
    if switched:
        self.note = "Interpolate needs a geodesic that goes on past its end points: the evaluation is Direct now"


def _mirror_changed(self, context):
    """Mirror axes switched on or off: the twins are made, or removed."""
    if not self.building and self.kind == 'MESH':
        symmetry.follow(self.id_data)


class MBEZIER_PG_control_point(bpy.types.PropertyGroup):
    co: FloatVectorProperty(name="Point", size=3, subtype='XYZ', update=_moved,
                            description="On a sphere curve, the direction (normalised onto the sphere); on a "
                                        "mesh, the position in the mesh's own space (moved onto its surface)")
    # where a control point on a mesh is bound: a loop triangle of the evaluated mesh, barycentrics
    triangle: IntProperty(default=-1, options={'HIDDEN'})
    barycentric: FloatVectorProperty(size=3, options={'HIDDEN'})
    moved: BoolProperty(options={'HIDDEN'}, description="Moved in the panel since it was bound")


class MBEZIER_PG_curve(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=(
        ('NONE', "None", "Not a Manifold Bézier curve"),
        ('SPHERE', "Sphere", "A Bézier curve on a sphere"),
        ('MESH', "Mesh", "A Bézier curve on the surface of a mesh"),
    ), default='NONE', description="What kind of Manifold Bézier curve this object is")
    mesh: PointerProperty(name="Mesh", type=bpy.types.Object, update=_rebuild,
                          poll=lambda self, obj: obj.type == 'MESH',
                          description="The mesh whose surface the curve lies on")
    geodesic: EnumProperty(name="Geodesic", items=mesh_curves.GEODESIC_ITEMS, default='SHORTEST',
                           update=_geodesic_changed,
                           description="How each step of the construction goes from point to point over the surface")
    layout: EnumProperty(name="Layout", items=mesh_curves.LAYOUT_ITEMS, default='SINGLE', update=_rebuild,
                         description="One curve through all the control points, or a chain of segments")
    degree: IntProperty(name="Segment Degree", default=3, min=1, max=12, update=_rebuild,
                        description="Degree of each segment of a chain (3: cubic, four points per segment)")
    cyclic: BoolProperty(name="Closed", default=False, update=_rebuild,
                         description="Close the curve back to its first point")
    offset: FloatProperty(name="Normal Offset", default=0.0, subtype='DISTANCE', soft_min=-1.0, soft_max=1.0,
                          update=_rebuild, description="Lift the curve off the surface along its smooth normal, in "
                                                       "world units (by the Bevel Depth, the tube rests on the surface)")
    segment: EnumProperty(name="Segment", items=SEGMENT_ITEMS, default='GEODESIC', update=_rebuild,
                          description="How a sphere curve goes from point to point")
    evaluation: EnumProperty(name="Evaluation", items=EVALUATION_ITEMS, default='DIRECT', update=_rebuild,
                             description="How the points of the curve are found")
    samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000, update=_rebuild,
                         description="Points along each Bézier segment (Direct and Interpolate)")
    depth: IntProperty(name="Subdivision Depth", default=6, min=0, max=16, update=_rebuild,
                       description="How many times the control polygon is halved: 2^depth + 1 points per segment")
    radius: FloatProperty(name="Radius", default=1.0, min=1e-6, subtype='DISTANCE', update=_rebuild,
                          description="Radius of the sphere a sphere curve lies on")
    controls: CollectionProperty(type=MBEZIER_PG_control_point, name="Control Points",
                                 description="The curve's control points, in order")
    mirror: EnumProperty(name="Mirror", options={'ENUM_FLAG'}, default=set(), update=_mirror_changed,
                         items=(('X', "X", "Keep a twin curve mirrored across the mesh's own X plane"),
                                ('Y', "Y", "Keep a twin curve mirrored across the mesh's own Y plane"),
                                ('Z', "Z", "Keep a twin curve mirrored across the mesh's own Z plane")),
                         description="Keep mirrored twin curves on a symmetric mesh, live, as sculpting symmetry "
                                     "does (two axes also make the twin across both)")
    mirror_of: PointerProperty(name="Mirror Of", type=bpy.types.Object,
                               description="The curve this twin mirrors (it follows that curve)")
    mirror_axes: StringProperty(options={'HIDDEN'}, description="The planes this twin mirrors across")
    status: StringProperty(name="Status", description="Why the last update failed (empty when it worked)")
    note: StringProperty(name="Note", description="Something to know about the curve, such as a value from a "
                                                  "file that was reset")
    # what the curve was last built from: the mesh connectivity its points are bound on, the
    # geometry's fingerprint, and a digest of the splines it wrote (to tell edits by hand)
    bound_to: StringProperty(options={'HIDDEN'})
    built_from: StringProperty(options={'HIDDEN'})
    written: StringProperty(options={'HIDDEN'})
    building: BoolProperty(options={'HIDDEN', 'SKIP_SAVE'})


_rebuild_surface = _rebuilder("manifold_bezier_surface", surfaces.rebuild)


class MBEZIER_PG_surface_control(bpy.types.PropertyGroup):
    co: FloatVectorProperty(name="Position", size=3, subtype='TRANSLATION', update=_rebuild_surface,
                            description="Where the control point is (a canal centre, or a point of the ruled curve)")
    direction: FloatVectorProperty(name="Direction", size=3, subtype='XYZ', default=(0.0, 0.0, 1.0),
                                   update=_rebuild_surface,
                                   description="Ruling direction, or canal circle normal")
    scale: FloatProperty(name="Scale", default=1.0, min=1e-6, update=_rebuild_surface,
                         description="Canal radius factor")
    source: PointerProperty(name="Source", type=bpy.types.Object,
                            description="Empty this control point follows (position, Z axis, scale)")


class MBEZIER_PG_surface(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=(('NONE', "None", "Not a Manifold Bézier surface"),)
                       + surfaces.KIND_ITEMS, default='NONE', description="Which surface this mesh is")
    samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000, update=_rebuild_surface,
                         description="Cross-sections along the curve")
    sides: IntProperty(name="Sides", default=32, min=2, soft_max=256, max=4096, update=_rebuild_surface,
                       description="Vertices around each circle of a canal surface, or along each straight ruling")
    radius: FloatProperty(name="Radius", default=0.3, min=1e-6, subtype='DISTANCE', update=_rebuild_surface,
                          description="Canal radius, times each control point's scale")
    caps: BoolProperty(name="End Caps", default=True, update=_rebuild_surface,
                       description="Close the ends of a canal tube with flat faces")
    s_min: FloatProperty(name="Ruling Start", default=-0.5, subtype='DISTANCE', update=_rebuild_surface,
                         description="Where each ruling starts, along its direction from the curve")
    s_max: FloatProperty(name="Ruling End", default=0.5, subtype='DISTANCE', update=_rebuild_surface,
                         description="Where each ruling ends, along its direction from the curve")
    use_directions: BoolProperty(name="Use Empty Orientation", default=False, update=_rebuild_surface,
                                 description="Canal circle normals from the empties' Z axes instead of the spine's "
                                             "direction")
    controls: CollectionProperty(type=MBEZIER_PG_surface_control, name="Control Points",
                                 description="The surface's control points, in order")
    spine: PointerProperty(name="Spine Curve", type=bpy.types.Object, update=_rebuild_surface,
                           description="A Curve object the canal surface runs along (instead of the control points)")
    developability: FloatProperty(name="Developability",
                                  description="Largest |det(m′, v, v′)| along the surface: 0 when developable")
    status: StringProperty(name="Status", description="Why the last update failed (empty when it worked)")
    note: StringProperty(name="Note", description="Something to know about the surface, such as a value from a "
                                                  "file that was reset")
    building: BoolProperty(options={'HIDDEN', 'SKIP_SAVE'})


classes = (MBEZIER_PG_control_point, MBEZIER_PG_curve, MBEZIER_PG_surface_control, MBEZIER_PG_surface)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Object.manifold_bezier = PointerProperty(type=MBEZIER_PG_curve)
    bpy.types.Object.manifold_bezier_surface = PointerProperty(type=MBEZIER_PG_surface)


def unregister():
    del bpy.types.Object.manifold_bezier_surface
    del bpy.types.Object.manifold_bezier
    _unregister_classes()
