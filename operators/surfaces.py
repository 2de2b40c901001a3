"""Canal, ruled and tangent developable surfaces (Examples 20 and 21) as mesh objects."""

import bpy
import numpy as np
from bpy.app.handlers import persistent
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from .. import manifolds
from ..manifolds import surfaces
from .blender_io import (checked_values, new_mesh_object, object_axes, object_locations, object_scales,
                         read_vectors, spine_points, write_polygons)

KIND_ITEMS = (
    ('CANAL', "Canal Surface",
     "Circles of interpolated centre, radius and plane normal on R³ × R+ × S² (Example 20)"),
    ('RULED', "Ruled Surface",
     "Lines through interpolated points along interpolated directions on R³ × S² (Example 21)"),
    ('DEVELOPABLE', "Tangent Developable", "Lines along the tangents of a Bézier curve in R³"),
)

DEFAULT_SPINE = ((0.0, 0.0, 0.0), (1.0, 0.6, 0.4), (2.2, -0.5, 0.7), (3.2, 0.1, 0.2))
DEFAULT_DIRECTIONS = ((0.0, 0.0, 1.0), (0.0, 1.0, 0.6), (0.6, 0.8, -0.6), (0.0, 0.2, 1.0))
DEFAULT_SCALES = (0.6, 1.9, 0.7, 1.4)


def build(kind, centres, scales, directions, radius, samples, sides, caps, s_min, s_max,
          use_directions, spine=None):
    """Vertices, polygons, per-corner UVs and the developability read-out of a surface; with
    `spine` (k, 3), a canal surface of the radius along that evaluated curve."""
    if spine is not None:
        if kind != 'CANAL':
            raise manifolds.ManifoldError("a curve spine makes canal surfaces only")
        if len(spine) < 2:
            raise manifolds.ManifoldError("spine curve: needs a spline of at least two points")
        grid = surfaces.canal_along(spine, radius, sides)
        closed, readout = True, 0.0
        caps = caps and not np.allclose(spine[0], spine[-1])      # a closed spine makes a ring
    elif kind == 'CANAL':
        if sides < 3:
            raise manifolds.ManifoldError(f"sides: a canal surface needs at least 3 sides, got {sides}")
        normals = directions if use_directions else None
        controls = surfaces.canal_controls(centres, radius * scales, normals)
        grid, _, _ = surfaces.canal_surface(controls, samples, sides)
        closed, readout = True, 0.0
    elif kind == 'RULED':
        controls = surfaces.RULED.join([manifolds.Euclidean(3).check(centres, "centres"),
                                        manifolds.Sphere(2).from_directions(directions)])
        grid, _ = surfaces.ruled_surface(controls, samples, (s_min, s_max), sides)
        closed, readout = False, surfaces.developability(controls)
    else:
        grid, _ = surfaces.tangent_developable(centres, samples, (s_min, s_max), sides)
        closed, readout = False, surfaces.tangent_developability(centres)
    rows, columns = grid.shape[:2]
    faces = surfaces.grid_faces(rows, columns, closed)
    uvs = surfaces.grid_uvs(rows, columns, closed).reshape(-1, 2)
    polygons = list(faces)
    if closed and caps:
        start, end = surfaces.tube_caps(rows, columns)
        polygons += [start, end]
        # cap corners take the UV centre: the caps are flat discs, left unwrapped
        uvs = np.concatenate([uvs, np.full((2 * columns, 2), 0.5)])
    return grid.reshape(-1, 3), polygons, uvs, readout


def _sources(settings):
    return [c.source for c in settings.controls]


def gather(settings):
    """Control data from the settings, taken from the source empties where they still exist."""
    centres = read_vectors(settings.controls, "co")
    directions = read_vectors(settings.controls, "direction")
    scales = np.array([c.scale for c in settings.controls], dtype=np.float64)
    for i, source in enumerate(_sources(settings)):
        if source is not None:
            centres[i] = source.matrix_world.translation[:]
            directions[i] = source.matrix_world.col[2].xyz[:]
            scales[i] = max(source.matrix_world.to_scale())
    return centres, scales, directions


def rebuild(obj):
    """Re-evaluate a surface object from its stored settings; returns an error text (kept in
    settings.status) or "" on success. The last good surface stays on failure."""
    settings = obj.manifold_bezier_surface
    checked_values(settings, ("kind", "samples", "sides", "radius", "s_min", "s_max"))
    centres, scales, directions = gather(settings)
    spine, note = spine_points(settings.spine) if settings.spine is not None else (None, "")
    if note:
        settings.note = note
    try:
        vertices, polygons, uvs, readout = build(
            settings.kind, centres, scales, directions, settings.radius, settings.samples,
            settings.sides, settings.caps, settings.s_min, settings.s_max, settings.use_directions, spine)
    except manifolds.ManifoldError as error:
        settings.status = str(error)
        return settings.status
    write_polygons(obj.data, vertices, polygons, uvs)
    settings.developability = readout
    settings.status = ""
    return ""


class MBEZIER_OT_add_surface(bpy.types.Operator):
    bl_idname = "mbezier.add_surface"
    bl_label = "Manifold Bézier Surface"
    bl_description = ("Add a canal, ruled or tangent developable surface from the selected empties (in the order "
                      "of their names: their positions, Z axes and scales), or from default control points")
    bl_options = {'REGISTER', 'UNDO'}

    kind: EnumProperty(name="Kind", items=KIND_ITEMS, default='CANAL', description="Which surface to make")
    samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000,
                         description="Cross-sections along the curve")
    sides: IntProperty(name="Sides", default=32, min=2, soft_max=256, max=4096,
                       description="Vertices around each circle of a canal surface")
    ruling_points: IntProperty(name="Points Along Rulings", default=2, min=2, soft_max=64, max=4096,
                               description="Vertices along each straight ruling (two make it; more only add "
                                           "vertices)")
    radius: FloatProperty(name="Radius", default=0.3, min=1e-6, subtype='DISTANCE',
                          description="Canal radius, times each empty's scale")
    caps: BoolProperty(name="End Caps", default=True, description="Close the ends of a canal tube with flat faces")
    s_min: FloatProperty(name="Ruling Start", default=-0.5, subtype='DISTANCE',
                         description="Where each ruling of a ruled surface starts, along its direction from the curve")
    s_max: FloatProperty(name="Ruling End", default=0.5, subtype='DISTANCE',
                         description="Where each ruling of a ruled surface ends, along its direction from the curve")
    tangent_start: FloatProperty(name="Tangent Start", default=0.0, subtype='DISTANCE',
                                 description="Where each ruling of a tangent developable starts, along the curve's "
                                             "tangent from the curve (from 0 the surface is one sheet; a range "
                                             "across 0 folds it back at the curve)")
    tangent_end: FloatProperty(name="Tangent End", default=0.5, subtype='DISTANCE',
                               description="Where each ruling of a tangent developable ends, along the curve's "
                                           "tangent from the curve")
    use_directions: BoolProperty(name="Use Empty Orientation", default=False,
                                 description="Canal circle normals from the empties' Z axes instead of "
                                             "the spine's direction")
    use_empties: BoolProperty(name="From Selected Empties", default=True,
                              description="Use the selected empties as control points; otherwise the default points")
    along_curve: BoolProperty(name="Along Active Curve", default=False,
                              description="A tube around the active Curve object (its shape as Blender draws it), "
                                          "which it then follows")

    def shape_options(self):
        """(vertices across, ruling range) of this kind of surface."""
        if self.kind == 'CANAL':
            return self.sides, (self.s_min, self.s_max)
        if self.kind == 'RULED':
            return self.ruling_points, (self.s_min, self.s_max)
        return self.ruling_points, (self.tangent_start, self.tangent_end)

    def draw(self, context):
        layout, options = self.layout, self.properties
        layout.use_property_split = True
        canal = options.kind == 'CANAL'
        names = (("kind", "samples", "sides", "radius", "caps", "use_directions", "along_curve") if canal else
                 ("kind", "samples", "ruling_points") + (("s_min", "s_max") if options.kind == 'RULED' else
                                                         ("tangent_start", "tangent_end")))
        for name in names + ("use_empties",):
            layout.prop(options, name)

    def execute(self, context):
        spine_object = context.active_object if self.along_curve else None
        if self.along_curve and (spine_object is None or spine_object.type != 'CURVE'):
            self.report({'ERROR'}, "Along Active Curve needs an active Curve object")
            return {'CANCELLED'}
        empties = sorted((o for o in context.selected_objects if o.type == 'EMPTY'), key=lambda o: o.name)
        if not self.use_empties or not empties:
            empties = []
            centres, scales = np.array(DEFAULT_SPINE), np.array(DEFAULT_SCALES)
            directions = np.array(DEFAULT_DIRECTIONS)
        elif len(empties) < 2:
            self.report({'ERROR'}, "select at least two empties (or none, for the default points)")
            return {'CANCELLED'}
        else:
            centres, scales, directions = object_locations(empties), object_scales(empties), object_axes(empties)
        across, (start, end) = self.shape_options()
        spine, note = spine_points(spine_object) if spine_object is not None else (None, "")
        try:
            built = build(self.kind, centres, scales, directions, self.radius, self.samples, across,
                          self.caps, start, end, self.use_directions, spine)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        name = {'CANAL': "Canal Surface", 'RULED': "Ruled Surface", 'DEVELOPABLE': "Developable"}[self.kind]
        obj = new_mesh_object(context, name)
        settings = obj.manifold_bezier_surface
        settings.building = True
        try:
            for option in ("kind", "samples", "radius", "caps", "use_directions"):
                setattr(settings, option, getattr(self, option))
            settings.sides, settings.s_min, settings.s_max = across, start, end
            settings.spine = spine_object
            settings.note = note
            for i in range(len(centres)):
                control = settings.controls.add()
                control.co, control.direction, control.scale = centres[i], directions[i], scales[i]
                control.source = empties[i] if empties else None
        finally:
            settings.building = False
        vertices, polygons, uvs, readout = built
        write_polygons(obj.data, vertices, polygons, uvs)
        settings.developability = readout
        return {'FINISHED'}


@persistent
def follow_sources(scene, depsgraph):
    """Rebuild the surfaces whose source empties moved (a depsgraph_update_post handler)."""
    moved = {update.id.original for update in depsgraph.updates
             if isinstance(update.id, bpy.types.Object) and update.is_updated_transform}
    reshaped = {update.id.original for update in depsgraph.updates
                if isinstance(update.id, (bpy.types.Object, bpy.types.Curve))
                and (update.is_updated_geometry or update.is_updated_transform)}
    if not moved and not reshaped:
        return
    for obj in scene.objects:
        settings = getattr(obj, "manifold_bezier_surface", None)
        if settings is None or settings.kind == 'NONE' or settings.building or obj.type != 'MESH':
            continue
        spine = settings.spine
        follows_spine = spine is not None and (spine in reshaped or spine.data in reshaped)
        if follows_spine or any(source is not None and source in moved for source in _sources(settings)):
            rebuild(obj)


def rebuild_along(spine, objects):
    """Rebuild the surfaces among `objects` that run along the curve `spine` (for changes made
    inside a depsgraph handler, which the depsgraph does not report again)."""
    for obj in objects:
        settings = getattr(obj, "manifold_bezier_surface", None)
        if (settings is not None and settings.kind != 'NONE' and settings.spine == spine and not settings.building
                and obj.type == 'MESH'):
            rebuild(obj)


classes = (MBEZIER_OT_add_surface,)

