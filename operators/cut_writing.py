"""A cut (manifolds/mesh/cut.py) written into a Blender mesh: its polygons read as the engine
takes them, the faces the cut reached replaced through BMesh, and every attribute carried over
with the engine's weights.

BMesh keeps what it is not asked to change: the faces the cut missed with their loops, the old
vertices with every layer (positions, vertex groups, shape keys, generic attributes), the old
edges. The new faces take their old face's shading and material;
edges along an old edge copy it (seams, sharpness, creases, generic edge attributes). Point and
corner attributes are then written in one pass with the engine's interpolation, in the order the
cut gives them, which is the order BMesh writes: old vertices, then new ones; faces the cut missed
in their order, then the new ones.
"""

import bmesh
import numpy as np

from ..manifolds.mesh.polygons import Polygons

#: Attribute types carried by weights (floats) or from the old element of largest weight.
FIELD = {'FLOAT': ("value", 1), 'FLOAT2': ("vector", 2), 'FLOAT_VECTOR': ("vector", 3),
         'FLOAT_COLOR': ("color", 4), 'BYTE_COLOR': ("color", 4), 'QUATERNION': ("value", 4),
         'INT': ("value", 1), 'INT8': ("value", 1), 'BOOLEAN': ("value", 1)}
MIXED = {'FLOAT', 'FLOAT2', 'FLOAT_VECTOR', 'FLOAT_COLOR', 'BYTE_COLOR', 'QUATERNION'}
DTYPE = {'INT': np.int32, 'INT8': np.int32, 'BOOLEAN': bool}


def read_polygons(mesh, vertices=None):
    """The mesh's polygons as the engine takes them (Blender's loop arrays), with `vertices`
    (V, 3) in place of its own positions when given."""
    if vertices is None:
        vertices = np.empty(3 * len(mesh.vertices))
        mesh.vertices.foreach_get("co", vertices)
    start = np.empty(len(mesh.polygons), dtype=np.int64)
    total = np.empty(len(mesh.polygons), dtype=np.int64)
    corner = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.polygons.foreach_get("loop_start", start)
    mesh.polygons.foreach_get("loop_total", total)
    mesh.loops.foreach_get("vertex_index", corner)
    return Polygons(np.asarray(vertices, dtype=np.float64).reshape(-1, 3), start, total, corner)


#: Attributes the mesh's topology is, written by BMesh itself.
TOPOLOGY = {"position", ".corner_vert", ".corner_edge", ".edge_verts"}


def carried_attributes(mesh):
    """(name, domain, data type) of the point, corner and face attributes a cut carries over:
    every one of a type it can mix or pick, Blender's internal ones too (face sets, hiding, UV
    pins), but the topology's own."""
    return [(a.name, a.domain, a.data_type) for a in mesh.attributes
            if a.domain in ('POINT', 'CORNER', 'FACE') and a.data_type in FIELD and a.name not in TOPOLOGY]


def read_attribute(mesh, name, data_type):
    field, size = FIELD[data_type]
    data = mesh.attributes[name].data
    values = np.empty(len(data) * size, dtype=DTYPE.get(data_type, np.float64))
    data.foreach_get(field, values)
    return values.reshape(len(data), size) if size > 1 else values


def write_cut(obj, result, local_positions):
    """Write a Cut of the object's mesh (made from `read_polygons` of it) into the mesh; new
    vertices at the weights' mix of the old local positions. Returns the mesh's edge indices
    along the cut, and its face indices on the cut's left (closed cuts; else empty)."""
    mesh = obj.data
    old = {(name, domain): (data_type, read_attribute(mesh, name, data_type))
           for name, domain, data_type in carried_attributes(mesh)}
    keys = _read_shape_keys(mesh)
    bm = bmesh.new()
    try:
        bm.from_mesh(mesh)
        _replace_faces(bm, result, result.vertices(local_positions)[result.old_vertex_count:])
        _carry_vertex_groups(bm, result)
        bm.to_mesh(mesh)
    finally:
        bm.free()
    written = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", written)
    if not np.array_equal(written, result.polygons.loop_vertex):
        raise RuntimeError("cut: BMesh wrote the faces in another order than the cut's; attributes would not match")
    for (name, domain), (data_type, values) in old.items():
        if domain == 'FACE':
            new = values[result.face_source]
        else:
            interpolation = result.vertices if domain == 'POINT' else result.loops
            new = interpolation(values) if data_type in MIXED else interpolation.nearest(values)
        field, _ = FIELD[data_type]
        layer = mesh.attributes.get(name)
        if layer is None:                   # BMesh leaves out a flag layer none of its elements has
            if not np.any(new):
                continue
            layer = mesh.attributes.new(name, data_type, domain)
        layer.data.foreach_set(field, np.ascontiguousarray(new).ravel())
    _write_shape_keys(mesh, keys, result)
    mesh.update()
    return _edge_indices(mesh, result.edges), (result.region if result.region is not None else np.zeros(0, int))


def _replace_faces(bm, result, new_positions):
    """Remove the faces the cut reached and add their pieces; the new vertices first."""
    bm.verts.ensure_lookup_table()
    bm.faces.ensure_lookup_table()
    verts = list(bm.verts)
    for position in new_positions:
        verts.append(bm.verts.new(position))
    bm.verts.index_update()
    old_faces = [bm.faces[int(f)] for f in result.replaced]
    edge_of = {}
    for face in old_faces:
        for edge in face.edges:
            a, b = (v.index for v in edge.verts)
            edge_of[(min(a, b), max(a, b))] = edge
    # what BMesh keeps as flags rather than attributes (attributes follow by face_source)
    looks = {int(f): (bm.faces[int(f)].smooth, bm.faces[int(f)].material_index) for f in result.replaced}
    polygons = result.polygons
    made = []
    for f in range(result.first_new_face, polygons.face_count):
        made.append((polygons.face(f).tolist(), int(result.face_source[f])))
    old_count = result.old_vertex_count
    on_edge = result.vertex_edge
    # the new faces are made before the old ones go, so that they follow every old face in
    # BMesh's order (a freed slot would take a new face in its place)
    for corners, source in made:
        face = bm.faces.new([verts[v] for v in corners])
        face.smooth, face.material_index = looks[source]
        for edge in face.edges:
            a, b = (v.index for v in edge.verts)
            old_edge = edge_of.get(_old_edge(a, b, old_count, on_edge))
            if old_edge is not None and old_edge.is_valid and old_edge is not edge:
                edge.copy_from(old_edge)
    bmesh.ops.delete(bm, geom=old_faces, context='FACES_ONLY')
    loose = [edge for edge in edge_of.values() if edge.is_valid and not edge.link_faces]
    bmesh.ops.delete(bm, geom=loose, context='EDGES')
    bm.verts.index_update()


def _old_edge(a, b, old_count, on_edge):
    """The old edge (a pair, lower first) an edge between vertices a and b lies on, or None."""
    ends = []
    for v in (a, b):
        ends.append({v} if v < old_count else ({int(x) for x in on_edge[v - old_count]} - {-1} or None))
    if ends[0] is None or ends[1] is None:
        return None
    both = ends[0] | ends[1]
    if len(both) != 2:
        return None
    if all(len(e) == 2 and e == both for e in ends) or any(len(e) == 1 for e in ends):
        pair = sorted(both)
        return pair[0], pair[1]
    return None


def _carry_vertex_groups(bm, result):
    """Each new vertex's group weights, mixed from the old vertices it interpolates."""
    deform = bm.verts.layers.deform.active
    if deform is None:
        return
    bm.verts.ensure_lookup_table()
    old_count = result.old_vertex_count
    for i in range(len(result.vertex_edge)):
        mixed = {}
        for old, weight in result.vertices.weights(old_count + i).items():
            for group, value in bm.verts[old][deform].items():
                mixed[group] = mixed.get(group, 0.0) + weight * value
        target = bm.verts[old_count + i][deform]
        for group, value in mixed.items():
            target[group] = value


def _read_shape_keys(mesh):
    if mesh.shape_keys is None:
        return []
    keys = []
    for block in mesh.shape_keys.key_blocks:
        values = np.empty(3 * len(block.data))
        block.data.foreach_get("co", values)
        keys.append((block.name, values.reshape(-1, 3)))
    return keys


def _write_shape_keys(mesh, keys, result):
    for name, values in keys:
        block = mesh.shape_keys.key_blocks[name]
        block.data.foreach_set("co", result.vertices(values).ravel())


def _edge_indices(mesh, pairs):
    """The mesh's edge index of each vertex pair (k, 2)."""
    verts = np.empty(2 * len(mesh.edges), dtype=np.int64)
    mesh.edges.foreach_get("vertices", verts)
    verts = verts.reshape(-1, 2)
    index = {(min(a, b), max(a, b)): i for i, (a, b) in enumerate(verts.tolist())}
    return np.array([index[(min(a, b), max(a, b))] for a, b in np.asarray(pairs).tolist()], dtype=np.int64)
