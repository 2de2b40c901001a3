"""Curves into their mesh: Cut Curve into Mesh inserts a live curve into the mesh's topology (a
chain of new edges along it, every attribute carried over), Geodesic Band writes the exact
distance from the curve as a vertex attribute and a vertex group with a falloff.

Both read the curve as it stands on its mesh (its samples as surface points, the same evaluation
the curve shows) and change only the mesh, each in one undo step; the curve then follows the new
mesh as after any edit of it.
"""

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, StringProperty

from .. import manifolds
from ..manifolds.mesh import bands, grooves
from ..manifolds.mesh.cut import cut
from ..manifolds.mesh.tracks import trace
from .curve_state import (active_mesh_curve, bind_controls, checked_options, evaluate, is_live, mesh_gone,
                          stored_controls)
from .cut_writing import read_polygons, write_cut
from .live import WORKER
from .mesh_reading import read_geometry, shape_for

REGION_SIDES = (
    ('SMALLER', "Smaller Side", "The side of the closed curve of smaller area: what it goes round"),
    ('LEFT', "Left", "The side on the curve's left: counter-clockwise round it, seen from outside"),
    ('RIGHT', "Right", "The side on the curve's right: clockwise round it, seen from outside"),
)
GROOVE_PROFILES = (
    ('V', "V", "Straight walls from the rim down to a line along the curve"),
    ('FLAT', "Flat", "Straight walls down to a flat bottom half the groove's width, the curve along its middle"),
    ('ROUND', "Round", "A rounded channel, a half ellipse across (its rim and three lines between cut in)"),
)
FALLOFF_ITEMS = (
    ('SMOOTH', "Smooth", "1 on the curve, easing out to 0 at the radius (smoothstep)"),
    ('LINEAR', "Linear", "1 on the curve, falling evenly to 0 at the radius"),
    ('SPHERE', "Sphere", "A rounded profile: flat on the curve, steep near the radius"),
    ('CONSTANT', "Constant", "1 everywhere within the radius"),
)
#: How far a drawing's points may be from its mesh (relative to its size; they are float32).
ON_SURFACE = 1e-5
#: How far (relative to the mesh's size) a cut point on a face's inner diagonal may be off the
#: line of its neighbours and still be dropped, and a curve point off an edge or vertex and still
#: be on it: Blender's positions are float32, whose rounding bends a geodesic across the diagonal
#: of a flat quad by about this much, and keeps a curve cut in before off its new edges by as much.
FLOAT32_DISSOLVE = 1e-6
#: Blender's attribute of sculpt face sets.
FACE_SETS = ".sculpt_face_set"
#: The custom property that marks a curve object as a drawing on its parent mesh.
DRAWING = "manifold_bezier_drawing"


def curve_on_surface(context, obj):
    """(the curve's Shape, its samples as surface points (k, 4), whether it is closed) as the
    curve is evaluated now."""
    settings = obj.manifold_bezier
    if mesh_gone(obj):
        raise manifolds.ManifoldError(settings.status)
    options = checked_options(settings)
    geometry = read_geometry(settings.mesh, context.evaluated_depsgraph_get())
    with WORKER.engine():
        shape = shape_for(geometry)
        controls = bind_controls(shape, stored_controls(settings))
        _, points, _ = evaluate(shape.surface, controls, options)
    return shape, points, bool(options.cyclic)


def drawing_on_surface(context, obj):
    """(the mesh's Shape, [(surface points (k, 4), closed)] per spline) of a drawing made by SVG
    Drawing on Mesh: its points bound to the surface they were drawn on."""
    geometry = read_geometry(obj.parent, context.evaluated_depsgraph_get())
    matrix = np.array(obj.matrix_world)
    strokes = []
    with WORKER.engine():
        shape = shape_for(geometry)
        for spline in obj.data.splines:
            flat = np.empty(4 * len(spline.points))
            spline.points.foreach_get("co", flat)
            world = flat.reshape(-1, 4)[:, :3] @ matrix[:3, :3].T + matrix[:3, 3]
            points, gaps = shape.surface.closest_points(geometry.from_world(world))
            if gaps.max(initial=0.0) > ON_SURFACE * shape.surface.scale:
                raise manifolds.ManifoldError(f"{obj.name}: the drawing no longer lies on {obj.parent.name} (moved, or "
                                              "the mesh changed): draw it again")
            if len(points) >= 2:
                strokes.append((points, bool(spline.use_cyclic_u)))
    if not strokes:
        raise manifolds.ManifoldError(f"{obj.name}: the drawing has no strokes")
    return shape, strokes


def is_drawing(obj):
    """Whether an object is a drawing made by SVG Drawing on Mesh, still on a mesh."""
    return (obj is not None and obj.type == 'CURVE' and bool(obj.get(DRAWING))
            and obj.parent is not None and obj.parent.type == 'MESH')


def check_same_mesh(mesh_obj, geometry):
    """The cut goes into the mesh itself: the surface the curve lies on must be the mesh's own
    faces (modifiers and shape keys may move them, not renumber or add any). Returns the mesh's
    own vertex positions (V, 3), which the new vertices are mixed from: a cut on a deformed
    surface lands at the same places of the mesh's faces."""
    mesh = mesh_obj.data
    local = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", local)
    if (geometry.renumbered_by is not None or len(geometry.vertices) != len(mesh.vertices)
            or int(geometry.polygons.max(initial=-1)) + 1 != len(mesh.polygons)):
        raise manifolds.ManifoldError(
            f"{mesh_obj.name}: its modifiers change its faces (they add, remove or renumber them), and the cut goes "
            "into the mesh itself; apply them or turn them off in the viewport first")
    return local.reshape(-1, 3)


def edge_flags(mesh, edges, name, value=True):
    """Set a boolean edge property (use_seam, use_edge_sharp, use_freestyle_mark) on `edges`."""
    flags = np.zeros(len(mesh.edges), dtype=bool)
    mesh.edges.foreach_get(name, flags)
    flags[edges] = value
    mesh.edges.foreach_set(name, flags)


#: Blender's own attributes: a cut or a band does not take their names for its data.
BLENDER_ATTRIBUTES = {"position", "sharp_face", "sharp_edge", "material_index", "crease_vert", "crease_edge",
                      "bevel_weight_vert", "bevel_weight_edge", "freestyle_edge", "freestyle_face", "radius", "id",
                      "normal", "velocity", FACE_SETS}


def check_attribute_name(mesh, name, domain, data_type, what):
    """Refuse a name for an attribute of ours that is Blender's own, or the mesh's for other data
    (a UV map, a colour), before anything is changed."""
    if not name:
        return
    if name.startswith(".") or name in BLENDER_ATTRIBUTES:
        raise manifolds.ManifoldError(f"{what} {name!r} is one of Blender's own attributes: choose another name")
    found = mesh.attributes.get(name)
    if found is not None and (found.domain != domain or found.data_type != data_type):
        raise manifolds.ManifoldError(
            f"{what} {name!r}: {mesh.name} has an attribute of that name holding other data "
            f"({found.data_type.lower().replace('_', ' ')} per {found.domain.lower()}); choose another name")


def attribute(mesh, name, domain, data_type):
    """The mesh attribute `name` of this domain and type, made (or remade) as needed."""
    found = mesh.attributes.get(name)
    if found is not None and (found.domain != domain or found.data_type != data_type):
        mesh.attributes.remove(found)
        found = None
    return found if found is not None else mesh.attributes.new(name, data_type, domain)


def vertex_group(obj, name, vertices, weights):
    """The vertex group `name` holding exactly `vertices` with `weights`. Returns a note for the
    report where a group of that name held others before ("" otherwise)."""
    group = obj.vertex_groups.get(name)
    note = f"; vertex group {name!r} held other vertices before: now only these" if group is not None else ""
    group = group or obj.vertex_groups.new(name=name)
    group.remove(list(range(len(obj.data.vertices))))
    for vertex, weight in zip(np.asarray(vertices).tolist(), np.asarray(weights).tolist()):
        group.add([vertex], weight, 'REPLACE')
    return note


class CurveOnMeshOperator:
    """The active object is a curve on a mesh, in Object Mode."""

    @classmethod
    def poll(cls, context):
        obj = active_mesh_curve(context)
        return obj is not None and obj.manifold_bezier.mesh is not None and context.mode == 'OBJECT'


class CurveOrDrawingOperator(CurveOnMeshOperator):
    """The active object is a curve on a mesh or a drawing on one, in Object Mode."""

    @classmethod
    def poll(cls, context):
        return super().poll(context) or (is_drawing(context.active_object) and context.mode == 'OBJECT')


class MBEZIER_OT_cut_curve_into_mesh(CurveOrDrawingOperator, bpy.types.Operator):
    bl_idname = "mbezier.cut_curve_into_mesh"
    bl_label = "Cut Curve into Mesh"
    bl_description = ("Insert the active curve into its mesh: new edges run exactly along it, the faces it crosses "
                      "split, every attribute (UV maps, colours, vertex groups, shape keys, creases) carried over; "
                      "or every stroke of a drawing made by SVG Drawing on Mesh")
    bl_options = {'REGISTER', 'UNDO'}

    mark_seam: BoolProperty(name="Seam", default=False, description="Mark the new edges as UV seams")
    mark_sharp: BoolProperty(name="Sharp", default=False, description="Mark the new edges sharp")
    crease: FloatProperty(name="Crease", default=0.0, min=0.0, max=1.0, subtype='FACTOR',
                          description="Edge crease of the new edges (0: left as it is)")
    mark_freestyle: BoolProperty(name="Freestyle", default=False, description="Mark the new edges as Freestyle edges")
    edge_attribute: StringProperty(name="Edge Attribute", default="Cut",
                                   description="A boolean edge attribute set on the new edges (empty: none)")
    triangulate: BoolProperty(name="Triangulate", default=False,
                              description="Leave the faces the curve crosses as triangles, instead of as few "
                                          "polygons as the cut allows (quads stay quads)")
    split: BoolProperty(name="Split", default=False,
                        description="Split the mesh along the cut (the new edges become a boundary on each side)")
    groove_width: FloatProperty(name="Groove Width", default=0.0, min=0.0, subtype='DISTANCE',
                                description="Sink a groove this wide along the cut, for panel lines: everything "
                                            "within half of it from the curve over the surface, its rim cut in "
                                            "(0: no groove)")
    groove_depth: FloatProperty(name="Groove Depth", default=0.0, subtype='DISTANCE',
                                description="How deep the groove's bottom sinks along the surface's normals "
                                            "(negative: a ridge)")
    groove_profile: EnumProperty(name="Groove Profile", items=GROOVE_PROFILES, default='V',
                                 description="The groove's cross-section")
    region_side: EnumProperty(name="Region", items=REGION_SIDES, default='SMALLER',
                              description="Which side of a closed curve is its region (selected, put in the "
                                          "Region Group, made a Face Set)")
    select: BoolProperty(name="Select", default=True,
                         description="Select the new edges (a closed curve: the faces inside it)")
    region_group: StringProperty(name="Region Group", default="",
                                 description="A closed curve: put the vertices inside it in this vertex group "
                                             "(empty: none)")
    face_set: BoolProperty(name="Face Set", default=False,
                           description="A closed curve: make the faces inside it a face set of their own (for "
                                       "sculpting)")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        column = layout.column(heading="Mark")
        for name in ("mark_seam", "mark_sharp", "mark_freestyle"):
            column.prop(self, name)
        layout.prop(self, "crease")
        layout.prop(self, "edge_attribute")
        layout.prop(self, "triangulate")
        layout.prop(self, "split")
        column = layout.column(align=True)
        column.prop(self, "groove_width")
        column.prop(self, "groove_depth")
        column.prop(self, "groove_profile")
        layout.prop(self, "select")
        layout.prop(self, "region_side")
        layout.prop(self, "region_group")
        layout.prop(self, "face_set")

    def execute(self, context):
        obj = context.active_object
        if self.split and self.groove_width > 0:
            self.report({'ERROR'}, "choose Split or a groove: a groove needs the mesh whole along the cut")
            return {'CANCELLED'}
        try:
            if is_live(obj):
                mesh_obj = obj.manifold_bezier.mesh
                shape, points, closed = curve_on_surface(context, obj)
                curves = [(points, closed)]
            else:
                mesh_obj = obj.parent
                shape, curves = drawing_on_surface(context, obj)
            closed = len(curves) == 1 and curves[0][1]
            check_attribute_name(mesh_obj.data, self.edge_attribute, 'EDGE', 'BOOLEAN', "Edge Attribute")
            local = check_same_mesh(mesh_obj, shape.geometry)
            polygons = read_polygons(mesh_obj.data, shape.geometry.vertices)
            with WORKER.engine():
                tracks = [trace(shape.surface, samples, closed=cyclic, name=f"curve {i}")
                          for i, (samples, cyclic) in enumerate(curves)]
                guides, levels, distance = [], None, None
                if self.groove_width > 0:
                    guides, levels, distance = grooves.level_lines(polygons, shape.surface, tracks,
                                                                   self.groove_width, self.groove_profile,
                                                                   snap=FLOAT32_DISSOLVE)
                result = cut(polygons, shape.surface, tracks, triangulated=self.triangulate,
                             dissolve=FLOAT32_DISSOLVE, snap=FLOAT32_DISSOLVE, guides=guides,
                             region_side=self.region_side)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        edges, region = write_cut(mesh_obj, result, local)
        bounds_nothing = result.region is not None and len(region) == len(mesh_obj.data.polygons)
        if bounds_nothing:                           # a loop round a torus's tube: both sides are one
            result.region, region = None, np.zeros(0, dtype=np.int64)
        note = self._mark(mesh_obj, edges, region, result, closed)
        if self.split and len(edges):
            _split(mesh_obj.data, edges)
        if self.groove_width > 0:
            placed = shape.geometry
            after = grooves.distances_after_cut(result, distance, len(curves), levels)
            displacement = grooves.sink(placed.from_local(result.vertices(local)), result.polygons, after,
                                        self.groove_width, self.groove_depth, self.groove_profile)
            move_vertices(mesh_obj.data, placed.to_local(displacement))
        if bounds_nothing:
            self.report({'WARNING'}, f"Cut into {mesh_obj.name}: {len(edges)} edges along the curve; the closed curve "
                                     "bounds no region (the mesh is one piece on both sides of it), so none is "
                                     "selected")
        else:
            self.report({'INFO'}, f"Cut into {mesh_obj.name}: {len(result.vertex_edge)} new vertices, {len(edges)} "
                                  "edges along the curve" + (f", {len(region)} faces inside it" if closed else "")
                        + note)
        return {'FINISHED'}

    def _mark(self, mesh_obj, edges, region, result, closed):
        """Mark the new edges and the region as asked. Returns a note for the report."""
        mesh = mesh_obj.data
        note = ""
        if self.mark_seam:
            edge_flags(mesh, edges, "use_seam")
        if self.mark_sharp:
            edge_flags(mesh, edges, "use_edge_sharp")
        if self.mark_freestyle and "use_freestyle_mark" in bpy.types.MeshEdge.bl_rna.properties:     # 4.x
            edge_flags(mesh, edges, "use_freestyle_mark")
        elif self.mark_freestyle:
            _set_edges(attribute(mesh, "freestyle_edge", 'EDGE', 'BOOLEAN'), edges, True)
        if self.crease > 0:
            _set_edges(attribute(mesh, "crease_edge", 'EDGE', 'FLOAT'), edges, self.crease)
        if self.edge_attribute:
            _set_edges(attribute(mesh, self.edge_attribute, 'EDGE', 'BOOLEAN'), edges, True, clear=True)
        if self.select:
            for items in (mesh.vertices, mesh.edges, mesh.polygons):
                items.foreach_set("select", np.zeros(len(items), dtype=bool))
            if closed and len(region):
                chosen = np.zeros(len(mesh.polygons), dtype=bool)
                chosen[region] = True
                mesh.polygons.foreach_set("select", chosen)
                corners = np.unique(result.polygons.loop_vertex[np.isin(result.polygons.loop_face, region)])
            else:
                chosen = np.zeros(len(mesh.edges), dtype=bool)
                chosen[edges] = True
                mesh.edges.foreach_set("select", chosen)
                corners = np.unique(result.edges)
            picked = np.zeros(len(mesh.vertices), dtype=bool)
            picked[corners] = True
            mesh.vertices.foreach_set("select", picked)
        if self.region_group and len(region):
            inside = np.unique(result.polygons.loop_vertex[np.isin(result.polygons.loop_face, region)])
            note = vertex_group(mesh_obj, self.region_group, inside, np.ones(len(inside)))
        if self.face_set and len(region):
            new_sets = mesh.attributes.get(FACE_SETS) is None
            sets = attribute(mesh, FACE_SETS, 'FACE', 'INT')
            values = np.ones(len(mesh.polygons), dtype=np.int32)   # 1: the set of faces without one
            if not new_sets:
                sets.data.foreach_get("value", values)
            values[region] = max(int(values.max(initial=0)), 1) + 1
            sets.data.foreach_set("value", values)
        mesh.update()
        return note


def _set_edges(layer, edges, value, clear=False):
    values = np.zeros(len(layer.data), dtype=bool if isinstance(value, bool) else np.float64)
    if not clear:
        layer.data.foreach_get("value", values)
    values[edges] = value
    layer.data.foreach_set("value", values)


def _split(mesh, edges):
    """Split the mesh along the edges (each side keeps its own copy of the cut's vertices)."""
    import bmesh
    bm = bmesh.new()
    try:
        bm.from_mesh(mesh)
        bm.edges.ensure_lookup_table()
        bmesh.ops.split_edges(bm, edges=[bm.edges[int(e)] for e in edges])
        bm.to_mesh(mesh)
    finally:
        bm.free()
    mesh.update()


def move_vertices(mesh, displacement):
    """Move the mesh's vertices, and every shape key's, by `displacement` (V, 3)."""
    shift = np.ascontiguousarray(displacement, dtype=np.float64).ravel()
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    mesh.vertices.foreach_set("co", co + shift)
    for block in (mesh.shape_keys.key_blocks if mesh.shape_keys else ()):
        block.data.foreach_get("co", co)
        block.data.foreach_set("co", co + shift)
    mesh.update()


class MBEZIER_OT_geodesic_band(CurveOnMeshOperator, bpy.types.Operator):
    bl_idname = "mbezier.geodesic_band"
    bl_label = "Geodesic Band"
    bl_description = ("Write the exact distance over the surface from the active curve to every vertex of its mesh "
                      "within a radius, as a vertex attribute and as a vertex group that falls off with it (a "
                      "mask, a modifier weight, a painting stencil)")
    bl_options = {'REGISTER', 'UNDO'}

    radius: FloatProperty(name="Radius", default=0.2, min=0.0, subtype='DISTANCE',
                          description="How far from the curve the band reaches, over the surface")
    falloff: EnumProperty(name="Falloff", items=FALLOFF_ITEMS, default='SMOOTH',
                          description="How the group's weight falls from 1 on the curve to 0 at the radius")
    distance_attribute: StringProperty(name="Distance Attribute", default="Geodesic Distance",
                                       description="A float vertex attribute of the distance (the radius beyond "
                                                   "it); empty: none")
    group: StringProperty(name="Vertex Group", default="Geodesic Band",
                          description="A vertex group of the band with the falloff's weights; empty: none")

    def execute(self, context):
        obj = active_mesh_curve(context)
        mesh_obj = obj.manifold_bezier.mesh
        try:
            if not self.radius > 0:
                raise manifolds.ManifoldError(f"Geodesic Band: the radius must be positive (got {self.radius:g})")
            if not self.distance_attribute and not self.group:
                raise manifolds.ManifoldError("Geodesic Band: nothing to write: give a Distance Attribute or a Vertex "
                                              "Group")
            check_attribute_name(mesh_obj.data, self.distance_attribute, 'POINT', 'FLOAT', "Distance Attribute")
            shape, points, closed = curve_on_surface(context, obj)
            geometry, surface = shape.geometry, shape.surface
            if geometry.renumbered_by is not None:
                raise manifolds.ManifoldError(
                    f"{mesh_obj.name}: the {geometry.renumbered_by} modifier renumbers its vertices, so a distance "
                    "per vertex of the mesh itself is not known; apply it or turn it off in the viewport first")
            with WORKER.engine():
                vertices, found = bands.distances(surface, points, self.radius, closed=closed)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        count = len(mesh_obj.data.vertices)
        own = vertices < count                       # vertices the modifiers added have no place in the mesh
        vertices, found = vertices[own], found[own]
        if self.distance_attribute:
            values = np.full(count, self.radius)
            values[vertices] = found
            attribute(mesh_obj.data, self.distance_attribute, 'POINT', 'FLOAT').data.foreach_set("value", values)
        note = ""
        if self.group:
            note = vertex_group(mesh_obj, self.group, vertices, bands.falloff(found, self.radius, self.falloff))
        mesh_obj.data.update()
        self.report({'INFO'}, f"Geodesic band on {mesh_obj.name}: {len(vertices)} vertices within {self.radius:g}"
                    + note)
        return {'FINISHED'}


classes = (MBEZIER_OT_cut_curve_into_mesh, MBEZIER_OT_geodesic_band)
