"""Settings of a drawing on a mesh, stored on its Curve object (saved in the .blend): the 2D
strokes it was read from, the mesh, the anchor object it is placed round, size, rotation and how
its segments are carried over. Changing any of them, moving the anchor or editing the mesh
re-maps the drawing (operators/drawings.py)."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from ..operators import drawings


def _remap(self, context):
    """A changed setting re-maps the drawing (not while the settings are being filled in)."""
    if self.kind != 'NONE' and not self.building:
        drawings.remap_later(self.id_data)


def _reread(self, context):
    """A changed Grease Pencil object or plane reads the strokes again, then re-maps."""
    if self.kind != 'NONE' and not self.building:
        drawings.reread(self.id_data)


class MBEZIER_PG_drawing(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=(('NONE', "None", "Not a drawing on a mesh"),
                                           ('SVG', "SVG", "The paths and shapes of an SVG file"),
                                           ('GPENCIL', "Grease Pencil", "The strokes of a Grease Pencil drawing")),
                       default='NONE', description="Whether this curve is a live drawing on a mesh, and from what")
    mesh: PointerProperty(name="Mesh", type=bpy.types.Object, update=_remap, poll=lambda _, obj: obj.type == 'MESH',
                          description="The mesh the drawing lies on")
    anchor: PointerProperty(name="Anchor", type=bpy.types.Object, update=_remap,
                            description="The object the drawing is placed round: its location (on the surface), "
                                        "its X axis (the drawing's x direction) and its scale")
    source: StringProperty(name="Source", subtype='FILE_PATH',
                           description="The file or object the strokes were read from (kept below as read)")
    pencil: PointerProperty(name="Grease Pencil", type=bpy.types.Object, update=_reread,
                            poll=lambda _, obj: drawings.is_pencil(obj),
                            description="The Grease Pencil object the strokes are read from: editing its strokes "
                                        "draws them again")
    plane: EnumProperty(name="Plane", items=drawings.PLANE_ITEMS, default='AUTO', update=_reread,
                        description="Which plane of the Grease Pencil object's own space the strokes are read in")
    strokes: StringProperty(name="Strokes", options={'HIDDEN'},
                            description="The drawing's 2D strokes, as read (JSON: segments of control points)")
    size: FloatProperty(name="Size", default=0.5, min=1e-6, subtype='DISTANCE', update=_remap,
                        description="How long the drawing's longer side is on the surface (times the anchor's scale)")
    rotation: FloatProperty(name="Rotation", default=0.0, subtype='ANGLE', update=_remap,
                            description="The drawing's turn about the surface's normal, from the anchor's X axis")
    geodesic: EnumProperty(name="Geodesic", items=drawings.DRAWING_GEODESICS, default='SHORTEST', update=_remap,
                           description="The geodesic of each segment's de Casteljau steps")
    samples: IntProperty(name="Samples", default=12, min=2, max=256, update=_remap,
                         description="Points per Bézier segment of the drawing")
    status: StringProperty(name="Status", description="Why the last re-mapping failed (empty when it worked)")
    building: BoolProperty(options={'HIDDEN', 'SKIP_SAVE'})


classes = (MBEZIER_PG_drawing,)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.Object.manifold_bezier_drawing_settings = PointerProperty(type=MBEZIER_PG_drawing)


def unregister():
    del bpy.types.Object.manifold_bezier_drawing_settings
    _unregister_classes()
