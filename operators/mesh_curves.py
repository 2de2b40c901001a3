"""Bézier curves on mesh surfaces (Fig. 4 and 5 of the paper) as Curve objects that stay linked to
their mesh: the options of a curve and the operator that adds one, from vertices picked in Edit
Mode, from empties or from the draw tool's clicks."""

import bpy
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty

from .. import manifolds
from ..manifolds.mesh import curves
from .blender_io import addon_preferences, new_curve_object, object_locations, read_vectors, to_local
from .curve_state import CURVE_OPTIONS, as_kept, evaluate, keep_curve
from .live import WORKER
from .mesh_reading import selected_vertices_in_order, surface_of
from .sphere_curves import EVALUATION_ITEMS, updates_suspended

GEODESIC_ITEMS = (
    ('SHORTEST', "Shortest", "Exact shortest geodesics of the polyhedral surface (Fig. 5)"),
    ('STRAIGHTEST', "Straightest", "Straightest geodesics: Φ_t(x, y) = exp(x, t · log(x, y)) (Fig. 4)"),
    ('TANGENT_PROJECTION', "Tangent Projection",
     "Project onto the tangent plane and back onto the surface (Example 15): fast and approximate"),
)
LAYOUT_ITEMS = (
    ('SINGLE', "One Curve", "One Bézier curve of degree n − 1 on all the control points"),
    ('C0', "Chain, C⁰", "Bézier segments of the chosen degree sharing their end points"),
    ('C1', "Chain, C¹", "As C⁰, each later segment's first handle mirrored through the junction by exp and log"),
)


class MBEZIER_PG_picked_point(bpy.types.PropertyGroup):
    co: FloatVectorProperty(size=3, subtype='TRANSLATION')


class CurveOptions:
    """The options of a curve on a mesh, shared by the operators that make one."""
    geodesic: EnumProperty(name="Geodesic", items=GEODESIC_ITEMS, default='SHORTEST')
    evaluation: EnumProperty(name="Evaluation", items=EVALUATION_ITEMS, default='DIRECT')
    samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000,
                         description="Points per Bézier segment (direct and interpolating evaluation)")
    depth: IntProperty(name="Subdivision Depth", default=6, min=0, max=16)
    layout: EnumProperty(name="Layout", items=LAYOUT_ITEMS, default='SINGLE')
    degree: IntProperty(name="Segment Degree", default=3, min=1, max=12)
    cyclic: BoolProperty(name="Closed", default=False)
    offset: FloatProperty(name="Normal Offset", default=0.0, subtype='DISTANCE', soft_min=-1.0, soft_max=1.0,
                          description="Lift the curve off the surface along its smooth normal")
    bevel_depth: FloatProperty(name="Bevel Depth", default=0.01, min=0.0, subtype='DISTANCE')

    def apply_preferences(self, context):
        """Options the caller did not set take the defaults from the preferences."""
        preferences = addon_preferences(context)
        if preferences is None:
            return
        for name in ("geodesic", "evaluation", "samples", "offset"):
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(preferences, f"default_{name}"))


class MBEZIER_OT_add_mesh_curve(CurveOptions, bpy.types.Operator):
    """Add a Bézier curve on the active mesh's surface: through the vertices selected one by one in
    Edit Mode, or the selected empties (sorted by name)"""
    bl_idname = "mbezier.add_mesh_curve"
    bl_label = "Curve on Mesh"
    bl_options = {'REGISTER', 'UNDO'}

    picked: CollectionProperty(type=MBEZIER_PG_picked_point, options={'HIDDEN', 'SKIP_SAVE'})

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == 'MESH'

    def _positions(self, context, mesh_obj):
        """Control positions in the mesh's local space, and where they came from."""
        if len(self.picked):
            return read_vectors(self.picked), f"{len(self.picked)} picked points"
        if mesh_obj.mode == 'EDIT':
            return selected_vertices_in_order(mesh_obj), "the selected vertices"
        empties = sorted((o for o in context.selected_objects if o.type == 'EMPTY'), key=lambda o: o.name)
        if len(empties) >= 2:
            return to_local(mesh_obj, object_locations(empties)), f"{len(empties)} empties"
        raise manifolds.ManifoldError("no control points: select vertices one by one in Edit Mode, or two or "
                                      "more empties, or use Draw Curve on Mesh")

    def execute(self, context):
        self.apply_preferences(context)
        mesh_obj = context.active_object
        try:
            positions, source = self._positions(context, mesh_obj)
            with WORKER.engine():
                surface = surface_of(mesh_obj, context.evaluated_depsgraph_get())
                controls = as_kept(surface, curves.bind(surface, positions))
                points, _, _ = evaluate(surface, controls, self)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        if mesh_obj.mode == 'EDIT':
            bpy.ops.object.mode_set(mode='OBJECT')       # to make the new curve the active object
        obj = new_curve_object(context, f"{mesh_obj.name} Curve", self.bevel_depth)
        settings = obj.manifold_bezier
        with updates_suspended(settings):
            settings.kind = 'MESH'
            settings.mesh = mesh_obj
            for name in CURVE_OPTIONS:
                setattr(settings, name, getattr(self, name))
        keep_curve(obj, surface, controls, points)
        self.report({'INFO'}, f"Curve of {len(points)} points on {mesh_obj.name} from {source}")
        return {'FINISHED'}


classes = (MBEZIER_PG_picked_point, MBEZIER_OT_add_mesh_curve)
