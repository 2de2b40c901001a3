"""Bézier curves on mesh surfaces (Fig. 4 and 5 of the paper) as Curve objects that stay linked to
their mesh: the options of a curve and the operator that adds one, from vertices picked in Edit
Mode, from empties or from the draw tool's clicks."""

import bpy
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty

from .. import manifolds
from .blender_io import addon_preferences, new_curve_object, object_locations, read_vectors, to_local
from .curve_state import CURVE_OPTIONS, evaluate, keep_curve
from .live import WORKER
from .mesh_reading import read_geometry, selected_vertices_in_order, shape_for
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

    def _sources(self, context, mesh_obj):
        """Where the control points come from: (vertex indices of the mesh or None, positions in
        its local space (k, 3), what they are)."""
        if len(self.picked):
            return None, read_vectors(self.picked), f"{len(self.picked)} picked points"
        if mesh_obj.mode == 'EDIT':
            return (*selected_vertices_in_order(mesh_obj), "the selected vertices")
        empties = sorted((o for o in context.selected_objects if o.type == 'EMPTY'), key=lambda o: o.name)
        if len(empties) >= 2:
            return None, to_local(mesh_obj, object_locations(empties)), f"{len(empties)} empties"
        raise manifolds.ManifoldError("no control points: select vertices one by one in Edit Mode, or two or "
                                      "more empties, or use Draw Curve on Mesh")

    @staticmethod
    def _controls(shape, indices, positions):
        """Surface points of the control points, and a note when picked vertices could only be
        bound to the nearest surface point. A picked vertex is the point Blender shows for it: its
        own vertex of the evaluated mesh, where the modifiers keep the mesh's vertex numbers."""
        renumbered = shape.geometry.renumbered_by
        if indices is None:
            return shape.kept(shape.nearest(positions)), ""
        if renumbered is not None:
            return shape.kept(shape.nearest(positions)), (
                f"the picked vertices are bound to the nearest points of the surface: the {renumbered} modifier "
                "renumbers the mesh's vertices, so Blender cannot tell which point of the surface each one is")
        return shape.kept(shape.surface.at_vertices(indices, "picked vertices")), ""

    def execute(self, context):
        self.apply_preferences(context)
        mesh_obj = context.active_object
        was_editing = mesh_obj.mode == 'EDIT'
        try:
            indices, positions, source = self._sources(context, mesh_obj)
            if was_editing:
                bpy.ops.object.mode_set(mode='OBJECT')   # the surface with every modifier, as the artist sees it
            geometry = read_geometry(mesh_obj, context.evaluated_depsgraph_get())
            with WORKER.engine():
                shape = shape_for(geometry)
                controls, note = self._controls(shape, indices, positions)
                points, _, _ = evaluate(shape.surface, controls, self)
        except manifolds.ManifoldError as error:
            if was_editing and mesh_obj.mode != 'EDIT':
                bpy.ops.object.mode_set(mode='EDIT')     # as it was
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        obj = new_curve_object(context, f"{mesh_obj.name} Curve", self.bevel_depth)
        settings = obj.manifold_bezier
        with updates_suspended(settings):
            settings.kind = 'MESH'
            settings.mesh = mesh_obj
            for name in CURVE_OPTIONS:
                setattr(settings, name, getattr(self, name))
            settings.note = note
        keep_curve(obj, shape, controls, points)
        self.report({'INFO'}, f"Curve of {len(points)} points on {mesh_obj.name} from {source}")
        return {'FINISHED'}


classes = (MBEZIER_PG_picked_point, MBEZIER_OT_add_mesh_curve)
