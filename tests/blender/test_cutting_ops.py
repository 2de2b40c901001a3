"""Cut Curve into Mesh and Geodesic Band inside Blender: every attribute at the old vertices
unchanged, UV area unchanged, the new edges marked as asked, closed curves' regions, undo in one
step, and band distances against the plane's closed form."""

import math

import bmesh
import bpy
import numpy as np
import pytest

from manifolds.mesh.tracks import trace
from scene_helpers import add_empties, evaluated_surface

#: UV area: a sum of shoelace areas of the same regions, cut into pieces: rounding only (float32
#: UVs are read as they are stored, the new corners mixed in float64 and stored in float32).
UV_AREA = 1e-6


def activate(obj):
    for other in bpy.context.selected_objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def live_curve(mesh_obj, positions, **options):
    """A live curve on the mesh through empties at `positions`, active."""
    add_empties(positions)
    activate(mesh_obj)
    for empty in (o for o in bpy.data.objects if o.type == 'EMPTY'):
        empty.select_set(True)
    options.setdefault("offset", 0.0)
    before = set(bpy.data.objects)
    assert bpy.ops.mbezier.add_mesh_curve('EXEC_DEFAULT', True, **options) == {'FINISHED'}
    (curve,) = set(bpy.data.objects) - before
    for empty in [o for o in bpy.data.objects if o.type == 'EMPTY']:
        bpy.data.objects.remove(empty)
    activate(curve)
    return curve


def ring(count, radius=1.268, height=0.225, span=2 * np.pi):
    angles = np.linspace(0, span, count + 1)[:-1] + 0.2
    return np.stack([radius * np.cos(angles), radius * np.sin(angles), np.full(count, height)], axis=1)


@pytest.fixture
def torus(scene):
    """A torus of quads with UVs, a vertex group, a shape key, a colour and vertex creases."""
    bpy.ops.mesh.primitive_torus_add(major_segments=32, minor_segments=12, major_radius=1.0, minor_radius=0.35)
    obj = bpy.context.active_object
    mesh = obj.data
    count = len(mesh.vertices)
    rng = np.random.default_rng(3)
    group = obj.vertex_groups.new(name="Weights")
    for i in range(count):
        group.add([i], float(rng.uniform()), 'REPLACE')
    obj.shape_key_add(name="Basis")
    key = obj.shape_key_add(name="Puff")
    key.value = 0.0                                   # Blender 5 starts new keys at 1
    co = np.empty(3 * count)
    key.data.foreach_get("co", co)
    key.data.foreach_set("co", co + 0.05 * rng.normal(size=3 * count))
    colour = mesh.attributes.new("Paint", 'FLOAT_COLOR', 'POINT')
    colour.data.foreach_set("color", rng.uniform(size=4 * count))
    crease = mesh.attributes.new("crease_vert", 'FLOAT', 'POINT')
    crease.data.foreach_set("value", rng.uniform(size=count))
    return obj


def snapshot(obj):
    """Everything per vertex and corner of the mesh, as arrays."""
    mesh = obj.data
    count = len(mesh.vertices)
    co = np.empty(3 * count)
    mesh.vertices.foreach_get("co", co)
    out = {"co": co.reshape(-1, 3), "loops": np.array([l.vertex_index for l in mesh.loops]),
           "faces": np.array([p.loop_total for p in mesh.polygons]),
           "weights": np.array([obj.vertex_groups["Weights"].weight(i) for i in range(count)])}
    for block in mesh.shape_keys.key_blocks:
        values = np.empty(3 * count)
        block.data.foreach_get("co", values)
        out["key " + block.name] = values.reshape(-1, 3)
    for name, field, size in (("Paint", "color", 4), ("crease_vert", "value", 1)):
        values = np.empty(size * count)
        mesh.attributes[name].data.foreach_get(field, values)
        out[name] = values.reshape(count, -1)
    uv = np.empty(2 * len(mesh.loops))
    mesh.uv_layers.active.data.foreach_get("uv", uv)
    out["uv"] = uv.reshape(-1, 2)
    return out


def uv_area(obj):
    """The sum of the faces' signed areas in the UV map (shoelace; each island counted once)."""
    mesh = obj.data
    uv = np.empty(2 * len(mesh.loops))
    mesh.uv_layers.active.data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 2)
    start = np.array([p.loop_start for p in mesh.polygons])
    total = np.array([p.loop_total for p in mesh.polygons])
    following = np.arange(len(uv)) + 1
    ends = start + total - 1
    following[ends] = start
    return 0.5 * float(np.sum(uv[:, 0] * uv[following, 1] - uv[following, 0] * uv[:, 1]))


def manifold(mesh):
    bm = bmesh.new()
    bm.from_mesh(mesh)
    try:
        return all(e.is_manifold or e.is_boundary for e in bm.edges) and all(v.is_manifold for v in bm.verts)
    finally:
        bm.free()


def cut(**options):
    return bpy.ops.mbezier.cut_curve_into_mesh('EXEC_DEFAULT', True, **options)


def test_cut_keeps_every_attribute_at_the_old_vertices(torus):
    curve = live_curve(torus, ring(3, span=np.pi), samples=24)
    before = snapshot(torus)
    area = uv_area(torus)
    assert cut(mark_seam=True, crease=0.5) == {'FINISHED'}
    after = snapshot(torus)
    old = len(before["co"])
    assert len(after["co"]) > old
    for name in ("co", "weights", "key Basis", "key Puff", "Paint", "crease_vert"):
        assert np.array_equal(after[name][:old], before[name]), name
    assert abs(uv_area(torus) - area) < UV_AREA * abs(area)
    assert manifold(torus.data)
    evaluated_surface(torus)          # Blender's tessellation of the new faces is a manifold surface too
    mesh = torus.data
    flags = np.zeros(len(mesh.edges), dtype=bool)
    mesh.attributes["Cut"].data.foreach_get("value", flags)
    seams = np.zeros(len(mesh.edges), dtype=bool)
    mesh.edges.foreach_get("use_seam", seams)
    assert flags.sum() > 0 and np.array_equal(seams, flags)
    crease = np.empty(len(mesh.edges))
    mesh.attributes["crease_edge"].data.foreach_get("value", crease)
    assert np.allclose(crease[flags], 0.5) and np.all(crease[~flags] == 0)
    # new vertices mix their neighbours: weights and colours stay within the old ranges
    assert np.all((after["weights"] >= 0) & (after["weights"] <= 1))
    assert np.all((after["Paint"] >= 0) & (after["Paint"] <= 1))
    assert curve.manifold_bezier.mesh == torus


def loop_round(centre=(1.35, 0.0, 0.0), size=0.15, count=4):
    """Points round a spot on the torus's outer equator (a loop that bounds a small disc)."""
    angles = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.array(centre) + size * np.stack([0 * angles, np.cos(angles), np.sin(angles)], axis=1)


def test_a_smooth_mesh_stays_smooth_and_a_flat_one_flat(torus):
    """BMesh drops flag layers no element has (sharp_face on a smooth mesh): nothing is lost."""
    live_curve(torus, ring(3, span=np.pi), samples=16)
    activate(torus)
    bpy.ops.object.shade_smooth()
    torus.data.polygons[0].use_smooth = False                     # one flat face, far from the cut
    curve = [o for o in bpy.data.objects if o.type == 'CURVE'][0]
    activate(curve)
    assert cut() == {'FINISHED'}
    smooth = np.zeros(len(torus.data.polygons), dtype=bool)
    torus.data.polygons.foreach_get("use_smooth", smooth)
    assert not smooth[0] and smooth[1:].all()
    activate(torus)
    bpy.ops.object.shade_smooth()
    live_curve(torus, ring(3, span=np.pi, height=-0.225), samples=16)
    assert cut() == {'FINISHED'}                  # a second curve into the cut mesh, every face smooth
    smooth = np.zeros(len(torus.data.polygons), dtype=bool)
    torus.data.polygons.foreach_get("use_smooth", smooth)
    assert smooth.all() and manifold(torus.data)


def test_a_closed_cut_selects_its_region_and_fills_a_group(torus):
    live_curve(torus, loop_round(), samples=32, cyclic=True)
    assert cut(region_group="Inside") == {'FINISHED'}
    mesh = torus.data
    selected = np.zeros(len(mesh.polygons), dtype=bool)
    mesh.polygons.foreach_get("select", selected)
    assert 0 < selected.sum() < 0.2 * len(mesh.polygons)
    centres = np.array([p.center[:] for p in mesh.polygons])
    assert np.all(np.linalg.norm(centres[selected] - [1.35, 0, 0], axis=1) < 0.2)     # the disc the loop bounds
    inside = torus.vertex_groups["Inside"]
    members = [v.index for v in mesh.vertices if any(g.group == inside.index for g in v.groups)]
    assert 0 < len(members) < 0.2 * len(mesh.vertices)


def sector(points, count=8):
    """Which of `count` sectors round the torus's axis each point is in (their borders are edges
    of the torus, so every face and every piece of one lies in one sector)."""
    angle = np.mod(np.arctan2(points[:, 1], points[:, 0]), 2 * np.pi)
    return (np.floor(angle / (2 * np.pi / count) + 1e-6) % count).astype(np.int32) + 1


def test_a_closed_cut_makes_a_face_set_and_keeps_the_others(torus):
    mesh = torus.data
    sets = mesh.attributes.new(".sculpt_face_set", 'INT', 'FACE')
    sets.data.foreach_set("value", sector(np.array([p.center[:] for p in mesh.polygons])))
    live_curve(torus, loop_round(), samples=32, cyclic=True)
    assert cut(face_set=True) == {'FINISHED'}
    values = np.zeros(len(mesh.polygons), dtype=np.int32)
    mesh.attributes[".sculpt_face_set"].data.foreach_get("value", values)
    selected = np.zeros(len(mesh.polygons), dtype=bool)
    mesh.polygons.foreach_get("select", selected)
    assert selected.any() and np.all(values[selected] == 9) and not np.any(values[~selected] == 9)
    centres = np.array([p.center[:] for p in mesh.polygons])
    assert np.array_equal(values[~selected], sector(centres[~selected]))     # every other face keeps its set


def test_a_loop_that_bounds_nothing_says_so(torus):
    live_curve(torus, ring(4, radius=1.0, height=0.35), samples=32, cyclic=True)
    faces = len(torus.data.polygons)
    assert cut() == {'FINISHED'}
    assert len(torus.data.polygons) > faces                      # cut all the same, with no region
    selected = np.zeros(len(torus.data.polygons), dtype=bool)
    torus.data.polygons.foreach_get("select", selected)
    assert not selected.any()


def test_split_along_the_cut_opens_the_mesh(torus):
    live_curve(torus, ring(4, radius=1.0, height=0.35), samples=32, cyclic=True)
    assert cut(split=True) == {'FINISHED'}
    bm = bmesh.new()
    bm.from_mesh(torus.data)
    boundary = sum(e.is_boundary for e in bm.edges)
    bm.free()
    assert boundary > 0                                            # the torus had none


def test_undo_restores_the_mesh_exactly(torus, undo):
    live_curve(torus, ring(3, span=np.pi), samples=24)
    bpy.ops.ed.undo_push(message="before the cut")
    before = snapshot(torus)
    assert cut() == {'FINISHED'}
    assert len(torus.data.vertices) > len(before["co"])
    with undo():
        bpy.ops.ed.undo()
    restored = snapshot(bpy.data.objects[torus.name])
    assert restored.keys() == before.keys()
    for name, values in before.items():
        assert np.array_equal(restored[name], values), name


def test_a_modifier_that_adds_faces_is_an_error(torus):
    curve = live_curve(torus, ring(3, span=np.pi), samples=16)
    torus.modifiers.new("Subdivision", 'SUBSURF')
    bpy.context.view_layer.update()
    activate(curve)
    faces = len(torus.data.polygons)
    with pytest.raises(RuntimeError, match="modifiers change its faces"):
        cut()
    assert len(torus.data.polygons) == faces


def test_a_cut_on_a_deformed_surface_lands_on_the_curve_there(torus):
    """With a shape key at work the curve lies on the deformed surface; the cut goes into the
    mesh's faces at the same places, so the deformed new vertices lie on the curve."""
    torus.data.shape_keys.key_blocks["Puff"].value = 1.0
    bpy.context.view_layer.update()
    curve = live_curve(torus, ring(3, span=np.pi), samples=24)
    surface = evaluated_surface(torus)                            # the deformed surface, before the cut
    curve_world = np.array([curve.matrix_world @ p.co.xyz for p in curve.data.splines[0].points])
    samples, gaps = surface.closest_points(curve_world)
    assert gaps.max() < 1e-5
    triangles, starts, ends = trace(surface, samples).segments(surface)
    corners = surface.vertices[surface.triangles[triangles]]
    a, b = np.einsum("ni,nij->nj", starts, corners), np.einsum("ni,nij->nj", ends, corners)
    old = len(torus.data.vertices)
    assert cut() == {'FINISHED'}
    bpy.context.view_layer.update()
    evaluated = torus.evaluated_get(bpy.context.evaluated_depsgraph_get())
    shown = np.array([v.co[:] for v in evaluated.data.vertices[old:]])    # the torus sits at the origin
    s = np.clip(np.einsum("kij,ij->ki", shown[:, None] - a, b - a) / np.maximum(np.einsum("ij,ij->i", b - a, b - a),
                                                                               1e-30), 0, 1)
    off = np.linalg.norm(a + s[..., None] * (b - a) - shown[:, None], axis=2).min(axis=1)
    assert len(shown) > 0 and off.max() < 1e-5                   # float32 positions


def test_band_on_a_plane_is_the_distance_to_the_segment(scene):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=40, y_subdivisions=40, size=2.0)
    grid = bpy.context.active_object
    a, b = np.array([-0.5, -0.2, 0.0]), np.array([0.6, 0.3, 0.0])
    live_curve(grid, np.array([a, b]), samples=8, geodesic='SHORTEST')
    radius = 0.3
    assert bpy.ops.mbezier.geodesic_band('EXEC_DEFAULT', True, radius=radius, falloff='LINEAR') == {'FINISHED'}
    mesh = grid.data
    count = len(mesh.vertices)
    co = np.empty(3 * count)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    s = np.clip((co - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
    exact = np.linalg.norm(a + s[:, None] * (b - a) - co, axis=1)
    found = np.empty(count)
    mesh.attributes["Geodesic Distance"].data.foreach_get("value", found)
    inside = exact < radius * (1 - 1e-6)
    # the distance to the continuous segment, to float32 rounding of the attribute and positions
    assert np.abs(found[inside] - exact[inside]).max() <= 1e-6
    assert np.all(found[exact > radius] == np.float32(radius))
    group = grid.vertex_groups["Geodesic Band"]
    weights = np.array([group.weight(i) for i in np.flatnonzero(inside)])
    assert np.allclose(weights, 1 - found[inside] / radius, atol=1e-6)


def test_band_and_cut_need_a_live_curve(scene):
    bpy.ops.mesh.primitive_cube_add()
    assert not bpy.ops.mbezier.cut_curve_into_mesh.poll()
    assert not bpy.ops.mbezier.geodesic_band.poll()


def edge_lengths(mesh, chosen):
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    ends = np.empty(2 * len(mesh.edges), dtype=np.int64)
    mesh.edges.foreach_get("vertices", ends)
    ends = ends.reshape(-1, 2)[chosen]
    co = co.reshape(-1, 3)
    return float(np.linalg.norm(co[ends[:, 0]] - co[ends[:, 1]], axis=1).sum())


def test_the_pieces_of_a_split_edge_keep_its_flags(torus):
    live_curve(torus, ring(3, span=np.pi), samples=24)
    mesh = torus.data
    rng = np.random.default_rng(1)
    sharp = rng.uniform(size=len(mesh.edges)) < 0.5
    mesh.edges.foreach_set("use_edge_sharp", sharp)
    length = edge_lengths(mesh, sharp)
    assert cut(edge_attribute="") == {'FINISHED'}
    after = np.zeros(len(mesh.edges), dtype=bool)
    mesh.edges.foreach_get("use_edge_sharp", after)
    assert abs(edge_lengths(mesh, after) - length) < 1e-5 * length     # split sharp edges are sharp in pieces
    assert "Cut" not in mesh.attributes


def test_an_svg_square_drawn_on_a_plane_is_the_square(scene, tmp_path):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=4.0)
    grid = bpy.context.active_object
    svg = tmp_path / "square.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 H 1 V 1 H 0 Z"/>'
                   '<circle cx="0.5" cy="0.5" r="0.25"/></svg>')
    bpy.context.scene.cursor.location = (0.3, 0.2, 0.0)
    assert bpy.ops.mbezier.draw_svg_on_mesh('EXEC_DEFAULT', filepath=str(svg), size=1.0) == {'FINISHED'}
    drawing = bpy.context.active_object
    assert drawing.parent == grid and len(drawing.data.splines) == 2
    bpy.context.view_layer.update()
    matrix = np.array(drawing.matrix_world)
    square, circle = (np.array([matrix[:3, :3] @ p.co[:3] + matrix[:3, 3] for p in s.points])
                      for s in drawing.data.splines)
    centre = np.array([0.3, 0.2, 0.0])
    corners = [square[np.argmin(np.linalg.norm(square - (centre + c), axis=1))] - centre
               for c in ([0.5, 0.5, 0], [-0.5, 0.5, 0], [0.5, -0.5, 0], [-0.5, -0.5, 0])]
    assert np.allclose(corners, [[0.5, 0.5, 0], [-0.5, 0.5, 0], [0.5, -0.5, 0], [-0.5, -0.5, 0]], atol=1e-5)
    offsets = square - centre
    assert np.all(np.isclose(np.abs(offsets[:, :2]).max(axis=1), 0.5, atol=1e-5))   # on the square's sides
    assert np.abs(np.linalg.norm(circle - centre, axis=1) - 0.25).max() < 0.25 * 3e-4 + 1e-5


def test_svg_drawing_errors(scene, tmp_path):
    bpy.ops.mesh.primitive_grid_add()
    bad = tmp_path / "bad.svg"
    bad.write_text("not svg")
    with pytest.raises(RuntimeError, match="not an SVG"):
        bpy.ops.mbezier.draw_svg_on_mesh('EXEC_DEFAULT', filepath=str(bad))
    with pytest.raises(RuntimeError, match="No such file"):
        bpy.ops.mbezier.draw_svg_on_mesh('EXEC_DEFAULT', filepath=str(tmp_path / "missing.svg"))


def test_a_drawing_is_cut_in_stroke_by_stroke(scene, tmp_path):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=4.0)
    grid = bpy.context.active_object
    svg = tmp_path / "cross.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 H 1 V 1 H 0 Z"/>'
                   '<path d="M -0.2 0.3 L 1.2 0.6"/></svg>')
    bpy.context.scene.cursor.location = (0.13, 0.07, 0.0)
    assert bpy.ops.mbezier.draw_svg_on_mesh('EXEC_DEFAULT', filepath=str(svg), size=1.4, samples=4) == {'FINISHED'}
    faces = len(grid.data.polygons)
    assert cut() == {'FINISHED'}
    mesh = grid.data
    flags = np.zeros(len(mesh.edges), dtype=bool)
    mesh.attributes["Cut"].data.foreach_get("value", flags)
    square = 4 * 1.0                                  # size 1.4 is the drawing's longer side: the line's
    line = 1.0 * math.hypot(1.4, 0.3)
    assert abs(edge_lengths(mesh, flags) - (square + line)) < 1e-4
    assert len(mesh.polygons) > faces and manifold(mesh)


PROFILES = {"V": lambda x: 1 - x, "FLAT": lambda x: np.minimum(1, 2 * (1 - x)),
            "ROUND": lambda x: np.sqrt(np.maximum(1 - x * x, 0))}


def test_a_closed_curve_grooved_and_cut_again(scene):
    """A groove round a closed curve on Blender's float32 grid (the level lines found with the
    operator's snapping), and the curve cut in once more afterwards."""
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=2.0)
    grid = bpy.context.active_object
    loop = np.array([[-0.5, -0.4, 0], [0.5, -0.45, 0], [0.45, 0.5, 0], [-0.4, 0.45, 0]])
    curve = live_curve(grid, loop, samples=12, cyclic=True)
    assert cut(groove_width=0.04, groove_depth=0.01) == {'FINISHED'}
    co = np.array([v.co[:] for v in grid.data.vertices])
    assert co[:, 2].min() == pytest.approx(-0.01, abs=1e-6) and manifold(grid.data)
    assert min(p.normal.z for p in grid.data.polygons) > 0
    activate(curve)
    assert cut() == {'FINISHED'} and manifold(grid.data)


@pytest.mark.parametrize("profile", list(PROFILES))
def test_a_groove_sinks_by_its_profile_of_the_distance(scene, profile):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=2.0)
    grid = bpy.context.active_object
    grid.scale = (2.0, 2.0, 2.0)                    # widths and depths in scene units
    a, b = np.array([-1.2, -0.26, 0.0]), np.array([1.4, 0.42, 0.0])
    live_curve(grid, np.array([a, b]), samples=6)
    width, depth = 0.08, 0.02
    assert cut(groove_width=width, groove_depth=depth, groove_profile=profile) == {'FINISHED'}
    co = 2.0 * np.array([v.co[:] for v in grid.data.vertices])
    s = (co - a) @ (b - a) / ((b - a) @ (b - a))
    off = np.linalg.norm((a + np.clip(s, 0, 1)[:, None] * (b - a) - co)[:, :2], axis=1)
    # along the straight part, an edge (0.28 at most) away from its ends, the distance is linear
    # along every edge: the level lines are exact there
    inner = (s > 0.15) & (s < 0.85)
    expected = -depth * PROFILES[profile](np.minimum(off / (0.5 * width), 1.0))
    # (not at the rim itself, where the round profile's slope is infinite: float32 positions
    # there are at the rim, and sunk 0, below)
    checked = inner & (off < 0.5 * width * (1 - 1e-4))
    assert np.abs(co[checked, 2] - expected[checked]).max() < 1e-6
    assert np.all(co[off > 0.5 * width * (1 - 1e-6), 2] == 0)                      # nothing from the rim out
    levels = {"V": [0.0, 1.0], "FLAT": [0.0, 0.5, 1.0], "ROUND": [0.0, 0.25, 0.5, 0.75, 1.0]}[profile]
    for level in levels:                                                         # rows where the profile bends
        assert np.sum(inner & (np.abs(off - level * 0.5 * width) < 1e-6)) >= 10
    assert manifold(grid.data)
    assert min(p.normal.z for p in grid.data.polygons) > 0                       # no face folded over
    with pytest.raises(RuntimeError, match="Split or a groove"):
        cut(groove_width=width, split=True)


def cut_edges(mesh, name):
    """The edges (vertex pairs) a cut put in a boolean edge attribute."""
    values = np.zeros(len(mesh.edges), dtype=bool)
    mesh.attributes[name].data.foreach_get("value", values)
    return {tuple(sorted(e.vertices)) for e, value in zip(mesh.edges, values) if value}


def test_cutting_a_curve_again_marks_the_edges_it_made(scene):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=30, y_subdivisions=30, size=2.0)
    grid = bpy.context.active_object
    corners = np.array([[-0.7, -0.5, 0.0], [0.2, -0.6, 0.0], [0.6, 0.4, 0.0], [-0.3, 0.7, 0.0]])
    curve = live_curve(grid, corners, samples=40, geodesic='SHORTEST', cyclic=True)
    assert cut() == {'FINISHED'}
    count, first = len(grid.data.vertices), cut_edges(grid.data, "Cut")
    activate(curve)
    # the curve, evaluated again on the cut mesh, runs along its new edges up to float32 rounding
    assert cut(mark_seam=True, edge_attribute="Again") == {'FINISHED'}
    assert len(grid.data.vertices) == count
    assert cut_edges(grid.data, "Again") == first
    assert {tuple(sorted(e.vertices)) for e in grid.data.edges if e.use_seam} == first


ARCS = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
        '<path d="M 10 50 A 40 40 0 0 1 90 50 A 40 40 0 0 1 10 50 Z"/>'
        '<path d="m 30 30 a 10 5 30 1 0 20 0 l 10 10 q 5 -10 10 0 t 10 0 s 5 5 10 0 c 0 5 5 5 5 0 z"/></svg>')


def test_drawings_cut_in_again_and_one_after_another_keep_the_mesh_whole(scene, tmp_path):
    """A drawing cut into a UV sphere, cut in once more, then a second drawing over it: each cut
    finishes, and the mesh Blender tessellates stays a manifold surface for the next curve (a
    cut crossing two fan diagonals in a row used to join the wrong points)."""
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24)
    sphere = bpy.context.active_object
    bpy.context.scene.cursor.location = (0.0, 0.0, 1.5)
    for name, text, size in (("arcs", ARCS, 1.0), ("circle", '<svg xmlns="http://www.w3.org/2000/svg">'
                                                              '<circle cx="0" cy="0" r="1"/></svg>', 0.5)):
        svg = tmp_path / f"{name}.svg"
        svg.write_text(text)
        activate(sphere)
        assert bpy.ops.mbezier.draw_svg_on_mesh('EXEC_DEFAULT', filepath=str(svg), size=size) == {'FINISHED'}
        drawing = bpy.context.active_object
        assert cut() == {'FINISHED'}
        count = len(sphere.data.vertices)
        activate(drawing)
        assert cut(edge_attribute="Again") == {'FINISHED'}
        assert len(sphere.data.vertices) - count <= 2                    # along the edges it made
        evaluated_surface(sphere)                                         # raises where not manifold
        assert manifold(sphere.data)


def freestyle_edges(mesh):
    """The edges Blender marks as Freestyle edges: its edge flag up to 4.x, its attribute from 5.0."""
    if "use_freestyle_mark" in bpy.types.MeshEdge.bl_rna.properties:
        return {tuple(sorted(e.vertices)) for e in mesh.edges if e.use_freestyle_mark}
    return cut_edges(mesh, "freestyle_edge")


def test_freestyle_marks_are_the_ones_blender_reads(scene):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=10, y_subdivisions=10, size=2.0)
    grid = bpy.context.active_object
    live_curve(grid, np.array([[-0.6, -0.3, 0.0], [0.7, 0.25, 0.0]]), samples=6)
    assert cut(mark_freestyle=True) == {'FINISHED'}
    marked = freestyle_edges(grid.data)
    assert marked and marked == cut_edges(grid.data, "Cut")


def test_names_of_other_data_are_refused_and_nothing_changes(torus):
    curve = live_curve(torus, ring(3, span=np.pi), samples=12)
    torus.data.uv_layers.new(name="UVMap") if not torus.data.uv_layers else None
    count = len(torus.data.vertices)
    for name, match in (("UVMap", "holding other data"), ("Paint", "holding other data"),
                        ("position", "Blender's own"), ("sharp_face", "Blender's own"), (".hidden", "Blender's own")):
        activate(curve)
        with pytest.raises(RuntimeError, match=match):
            cut(edge_attribute=name)
        assert len(torus.data.vertices) == count and torus.data.uv_layers
    for name, match in (("Paint", "holding other data"), ("position", "Blender's own")):
        with pytest.raises(RuntimeError, match=match):
            bpy.ops.mbezier.geodesic_band('EXEC_DEFAULT', True, radius=0.2, distance_attribute=name)
    assert torus.data.attributes["Paint"].data_type == 'FLOAT_COLOR'
    with pytest.raises(RuntimeError, match="radius must be positive"):
        bpy.ops.mbezier.geodesic_band('EXEC_DEFAULT', True, radius=0.0)
    with pytest.raises(RuntimeError, match="nothing to write"):
        bpy.ops.mbezier.geodesic_band('EXEC_DEFAULT', True, radius=0.2, distance_attribute="", group="")


def test_a_new_face_set_leaves_the_other_faces_in_set_one(torus):
    live_curve(torus, loop_round(), samples=16, cyclic=True)
    assert cut(face_set=True) == {'FINISHED'}
    values = np.zeros(len(torus.data.polygons), dtype=np.int32)
    torus.data.attributes[".sculpt_face_set"].data.foreach_get("value", values)
    assert sorted(set(values.tolist())) == [1, 2] and np.sum(values == 2) < len(values) / 2
