"""Tool defaults, in the extension's preferences."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from ..operators.mesh_curves import BEVEL_FRACTION, GEODESIC_ITEMS, draw_evaluation, fix_evaluation
from ..operators.sphere_curves import EVALUATION_ITEMS, SEGMENT_ITEMS


def _mesh_geodesic_changed(self, context):
    fix_evaluation(self, "default_geodesic", "default_mesh_evaluation")


class MBezierPreferences(bpy.types.AddonPreferences):
    # ui/ is one package below the extension's own.
    bl_idname = __package__.rpartition(".")[0]

    default_segment: EnumProperty(name="Segment on the Sphere", items=SEGMENT_ITEMS, default='GEODESIC',
                                  description="How new sphere curves go from point to point")
    default_evaluation: EnumProperty(name="Evaluation on the Sphere", items=EVALUATION_ITEMS, default='DIRECT',
                                     description="How the points of new sphere curves are found")
    default_samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000,
                                 description="Points along each Bézier segment of new curves")
    default_geodesic: EnumProperty(name="Geodesic on Meshes", items=GEODESIC_ITEMS, default='SHORTEST',
                                   update=_mesh_geodesic_changed,
                                   description="How new curves on meshes go from point to point over the surface")
    default_mesh_evaluation: EnumProperty(name="Evaluation on Meshes", items=EVALUATION_ITEMS, default='DIRECT',
                                          description="How the points of new curves on meshes are found (Interpolate "
                                                      "only with a geodesic that goes on past its end points)")
    default_bevel_fraction: FloatProperty(name="Tube Thickness", default=BEVEL_FRACTION, min=0.0, soft_max=0.05,
                                          precision=4, description="Bevel Depth of new curves on meshes, as a "
                                          "fraction of the mesh's size (the diagonal of its bounds in the world)")
    show_control_polygon: BoolProperty(name="Show Control Polygons", default=True,
                                       description="Draw the active curve's control points and the points being "
                                                   "placed by the viewport tools over the 3D viewport")
    default_on_surface: BoolProperty(name="Rest Tubes on the Surface", default=True,
                                     description="Lift new curves on meshes by their Bevel Depth, so that the tube "
                                                 "sits on the surface instead of half inside it")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.label(text="Defaults for new curves")
        for name in ("default_segment", "default_evaluation", "default_samples", "default_geodesic"):
            layout.prop(self, name)
        draw_evaluation(layout, self, "default_geodesic", "default_mesh_evaluation", "Evaluation on Meshes")
        layout.prop(self, "default_bevel_fraction")
        layout.prop(self, "default_on_surface")
        layout.label(text="Viewport")
        layout.prop(self, "show_control_polygon")


classes = (MBezierPreferences,)
register, unregister = bpy.utils.register_classes_factory(classes)
