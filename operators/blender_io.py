"""Blender data in and out as numpy arrays (foreach_get / foreach_set); no math here."""

import bpy
import numpy as np


def addon_preferences(context):
    """This extension's preferences (None when it runs unregistered, e.g. imported by a script)."""
    addon = context.preferences.addons.get(__package__.rpartition(".")[0])
    return addon.preferences if addon is not None else None


def object_locations(objects):
    """World-space locations of `objects` as a (k, 3) array."""
    return np.array([obj.matrix_world.translation[:] for obj in objects], dtype=np.float64).reshape(-1, 3)


def read_vectors(collection, attribute="co", size=3):
    """A (k, size) array of a vector property over a collection."""
    flat = np.empty(len(collection) * size, dtype=np.float64)
    collection.foreach_get(attribute, flat)
    return flat.reshape(-1, size)


def write_vectors(collection, values, attribute="co"):
    """Fill a collection of PropertyGroups (resized to len(values)) with rows of `values`."""
    values = np.asarray(values, dtype=np.float64)
    collection.clear()
    for _ in range(len(values)):
        collection.add()
    collection.foreach_set(attribute, values.ravel())


def write_polyline(curve, points, cyclic=False):
    """Replace the splines of a Curve datablock by one POLY spline through `points` (k, 3)."""
    points = np.asarray(points, dtype=np.float64)
    curve.splines.clear()
    spline = curve.splines.new('POLY')
    spline.points.add(len(points) - 1)
    homogeneous = np.ones((len(points), 4))
    homogeneous[:, :3] = points
    spline.points.foreach_set("co", homogeneous.ravel())
    spline.use_cyclic_u = cyclic
    curve.update_tag()


def new_curve_object(context, name, bevel_depth=0.0):
    """A new 3D Curve object linked to the active collection, selected and active."""
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '3D'
    curve.bevel_depth = bevel_depth
    curve.bevel_resolution = 4
    return add_object(context, name, curve)


def add_object(context, name, data):
    """A new object for `data`, linked to the active collection, the only one selected, active;
    an object in Edit Mode (or another mode) leaves it first, as Blender's Add menu does."""
    if context.mode != 'OBJECT' and context.active_object is not None:
        bpy.ops.object.mode_set(mode='OBJECT')
    obj = bpy.data.objects.new(name, data)
    context.collection.objects.link(obj)
    for other in context.selected_objects:
        other.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
    return obj


def write_polygons(mesh, vertices, polygons, uvs=None, smooth=True):
    """Replace a Mesh datablock's geometry: vertices (V, 3), polygons as a list of index arrays
    (quads and n-gons mixed), optional per-corner UVs in the same order (sum of sizes, 2)."""
    vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    sizes = np.array([len(p) for p in polygons], dtype=np.int64)
    corners = np.concatenate([np.asarray(p, dtype=np.int64) for p in polygons])
    mesh.clear_geometry()
    mesh.vertices.add(len(vertices))
    mesh.vertices.foreach_set("co", vertices.ravel())
    mesh.loops.add(len(corners))
    mesh.loops.foreach_set("vertex_index", corners)
    mesh.polygons.add(len(sizes))
    mesh.polygons.foreach_set("loop_start", np.concatenate([[0], np.cumsum(sizes)[:-1]]))
    mesh.polygons.foreach_set("loop_total", sizes)
    mesh.update(calc_edges=True)
    if uvs is not None:
        layer = mesh.uv_layers.new(name="UVMap") if not mesh.uv_layers else mesh.uv_layers[0]
        layer.data.foreach_set("uv", np.asarray(uvs, dtype=np.float64).ravel())
    mesh.polygons.foreach_set("use_smooth", np.full(len(sizes), smooth))
    mesh.update()


def new_mesh_object(context, name):
    """A new mesh object linked to the active collection, selected and active."""
    return add_object(context, name, bpy.data.meshes.new(name))


def object_axes(objects, axis=2):
    """The world-space direction of one local axis (default Z) of each object, (k, 3)."""
    return np.array([obj.matrix_world.col[axis].xyz[:] for obj in objects], dtype=np.float64).reshape(-1, 3)


def object_scales(objects):
    """The largest world-space scale factor of each object, (k,)."""
    return np.array([max(obj.matrix_world.to_scale()) for obj in objects], dtype=np.float64)


def spine_points(obj):
    """World-space positions (k, 3) of a Curve object's first spline as Blender draws it, and a
    note when that cannot be told: a Bézier spline tessellated at its resolution as Blender does
    (mathutils' forward differences), a poly spline's points, a NURBS spline's control points (a
    cyclic one closed)."""
    if obj.type != 'CURVE' or not obj.data.splines:
        return np.zeros((0, 3)), ""
    spline = obj.data.splines[0]
    note = ""
    if spline.type == 'BEZIER':
        local = _bezier_polyline(spline)
    else:
        flat = np.empty(len(spline.points) * 4)
        spline.points.foreach_get("co", flat)
        local = flat.reshape(-1, 4)[:, :3]
        if spline.type == 'NURBS':
            note = (f"{obj.name} is a NURBS curve: the tube follows its control points; set its spline type to "
                    "Bézier or Poly for a tube along its shape")
    if spline.use_cyclic_u and len(local) > 2:
        local = np.concatenate([local, local[:1]])          # a closed spline ends where it starts
    return to_world(obj, local), note


def _bezier_polyline(spline):
    """The points Blender draws a Bézier spline through: `resolution_u` per segment."""
    from mathutils.geometry import interpolate_bezier
    knots = spline.bezier_points
    count = len(knots)
    segments = count if spline.use_cyclic_u else count - 1
    resolution = max(1, spline.resolution_u)
    points = []
    for i in range(segments):
        a, b = knots[i], knots[(i + 1) % count]
        points.extend(p[:] for p in interpolate_bezier(a.co, a.handle_right, b.handle_left, b.co, resolution + 1)[:-1])
    if not spline.use_cyclic_u or segments == 0:
        points.append(knots[count - 1].co[:])
    return np.array(points, dtype=np.float64).reshape(-1, 3)


def mesh_triangles(obj, depsgraph):
    """The evaluated mesh of `obj` (modifiers applied) in its local space: vertex positions
    (V, 3) and loop triangles (T, 3) with the polygon each came from (T,)."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        positions = _attribute(mesh, "position", "vector", np.float32, 3)
        if positions is None:
            positions = np.empty(3 * len(mesh.vertices))
            mesh.vertices.foreach_get("co", positions)
        vertices = positions.astype(np.float64)
        triangle_count = len(mesh.loop_triangles)
        corners = _attribute(mesh, ".corner_vert", "value", np.int32, 1)
        if triangle_count == len(mesh.polygons) and corners is not None and len(corners) == 3 * triangle_count:
            # every face a triangle: its loop triangle is its corners in order (a sculpt's common
            # case, read without RNA's per-item path, which takes 0.2 s on 10^6 triangles)
            triangles, polygons = corners.astype(np.int64), np.arange(triangle_count)
        else:
            triangles = np.empty(3 * triangle_count, dtype=np.int64)
            mesh.loop_triangles.foreach_get("vertices", triangles)
            polygons = np.empty(triangle_count, dtype=np.int64)
            mesh.loop_triangles.foreach_get("polygon_index", polygons)
    finally:
        evaluated.to_mesh_clear()
    return vertices.reshape(-1, 3), triangles.reshape(-1, 3), polygons


def _attribute(mesh, name, field, dtype, size):
    """A mesh attribute's values as a flat array (its stored type, read in one copy), or None
    where this Blender does not keep it by that name."""
    attribute = mesh.attributes.get(name)
    if attribute is None:
        return None
    values = np.empty(size * len(attribute.data), dtype=dtype)
    attribute.data.foreach_get(field, values)
    return values


def to_local(obj, points):
    """World positions (k, 3) in `obj`'s local space."""
    inverse = np.array(obj.matrix_world.inverted())
    return np.asarray(points, dtype=np.float64) @ inverse[:3, :3].T + inverse[:3, 3]


def to_world(obj, points):
    matrix = np.array(obj.matrix_world)
    return np.asarray(points, dtype=np.float64) @ matrix[:3, :3].T + matrix[:3, 3]


def checked_values(settings, names):
    """Check stored settings as the panel checks typed values (a value read from a file, or set
    through the ID property, may be anything): a number outside its property's limits or not a
    number, or an unknown choice, falls back to the property's default. Each fallback is written
    back and said in `settings.note`; returns the notes."""
    notes = []
    for name in names:
        prop = settings.bl_rna.properties[name]
        value = getattr(settings, name)
        if prop.type in {'INT', 'FLOAT'}:
            number = "{:d}" if prop.type == 'INT' else "{:g}"
            if not np.isfinite(value):
                why = "not a number"
            elif not prop.hard_min <= value <= prop.hard_max:
                why = f"outside {number.format(prop.hard_min)} to {number.format(prop.hard_max)}"
            else:
                continue
            said, default = number.format(value), number.format(prop.default)
        elif prop.type == 'ENUM':
            if value in prop.enum_items.keys():
                continue
            why, said, default = f"not one of {', '.join(prop.enum_items.keys())}", repr(value), prop.default
        else:
            continue
        building = settings.building
        settings.building = True
        try:
            setattr(settings, name, prop.default)
        finally:
            settings.building = building
        notes.append(f"{prop.name} was {said} ({why}): reset to {default}")
    if notes:
        settings.note = "; ".join(notes)
    return notes


def follower(settings_name, rebuild):
    """A depsgraph_update_post handler that calls rebuild(obj) for each object whose settings
    (`obj.<settings_name>`, live unless kind is 'NONE' or it is being built) follow a control
    object (`controls[i].source`) that moved, turned or scaled."""
    from bpy.app.handlers import persistent

    @persistent
    def follow(scene, depsgraph):
        moved = {update.id.original for update in depsgraph.updates
                 if isinstance(update.id, bpy.types.Object) and update.is_updated_transform}
        if not moved:
            return
        for obj in scene.objects:
            settings = getattr(obj, settings_name, None)
            if settings is None or settings.kind == 'NONE' or settings.building:
                continue
            if any(control.source in moved for control in settings.controls if control.source is not None):
                rebuild(obj)
    return follow
