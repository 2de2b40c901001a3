"""Figures 1, 4, 5 and 6: Bézier curves and geodesics on a torus and on a polyhedron, made by the
Add Curve on Mesh tool (the curves stay live in the saved .blend) and by the mesh engine's exp and
log (the geodesic fans)."""

import bpy
import numpy as np

from ..manifolds.mesh import MeshSurface
from . import stage

CURVE, POLYGON, CONTROL = (0.85, 0.16, 0.1), (0.14, 0.3, 0.72), (0.08, 0.14, 0.4)
STRAIGHTEST, SHORTEST = (0.9, 0.5, 0.08), (0.12, 0.5, 0.3)


def curve_on_mesh(mesh_obj, positions, rgb, **options):
    """A live curve on `mesh_obj` through the surface points nearest `positions` (its own space),
    made by the Add Curve on Mesh operator with `options`."""
    bpy.context.view_layer.objects.active = mesh_obj
    picked = [{"name": f"p{i}", "co": tuple(map(float, p))} for i, p in enumerate(positions)]
    result = bpy.ops.mbezier.add_mesh_curve(picked=picked, **options)
    if result != {'FINISHED'}:
        raise RuntimeError(f"Add Curve on Mesh did not finish ({result}) on {mesh_obj.name}")
    curve = bpy.context.active_object
    return stage.paint(curve, rgb, f"{curve.name} colour")


def bezier_with_polygon(mesh_obj, positions, bevel, **options):
    """The Bézier curve of the control points at `positions`, its control polygon of geodesic legs
    (a chain of degree-one segments by the same geodesic), and markers at the control points."""
    curve = curve_on_mesh(mesh_obj, positions, CURVE, bevel_depth=bevel, **options)
    polygon = curve_on_mesh(mesh_obj, positions, POLYGON, bevel_depth=0.45 * bevel, layout='C0', degree=1,
                            **options)
    polygon.name = "Control polygon"
    for i, point in enumerate(curve.manifold_bezier.controls):
        stage.marker(f"Control point {i}", mesh_obj.matrix_world @ point.co, 3.2 * bevel, CONTROL)
    return curve, polygon


def torus_point(major, minor, u, v):
    """The point of the torus at angle u round its axis and v round its tube (degrees)."""
    u, v = np.radians(u), np.radians(v)
    ring = major + minor * np.cos(v)
    return np.stack([ring * np.cos(u), ring * np.sin(u), minor * np.sin(v)], axis=-1)


def figure_1():
    """A geodesic Bézier curve on a torus (Example 15): a cubic whose de Casteljau steps follow the
    exact shortest geodesics of a finely tessellated torus."""
    major, minor = 1.0, 0.42
    bpy.ops.mesh.primitive_torus_add(major_segments=160, minor_segments=56, major_radius=major,
                                     minor_radius=minor)
    torus = stage.paint(stage.shade_smooth(bpy.context.active_object), (0.8, 0.8, 0.78), "Torus")
    torus.name = "Torus"
    controls = torus_point(major, minor, np.array([-160.0, -95.0, -40.0, 25.0]), np.array([60.0, 165.0, 0.0, 120.0]))
    bezier_with_polygon(torus, controls, 0.014, geodesic='SHORTEST', samples=200, offset=0.004)
    stage.camera((0.0, -2.4, 3.7), target=(0.0, -0.15, 0.0), lens=40)


def polyhedron(subdivisions=2, roughness=0.16, seed=7):
    """A polyhedron with spherical and saddle vertices: an icosphere whose vertices are pushed in or
    out along their radii by seeded random amounts, flat shaded."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=subdivisions, radius=1.0)
    obj = bpy.context.active_object
    obj.name = "Polyhedron"
    mesh = obj.data
    positions = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", positions)
    positions = positions.reshape(-1, 3)
    scale = 1.0 + roughness * np.random.default_rng(seed).uniform(-1.0, 1.0, len(positions))
    mesh.vertices.foreach_set("co", (positions * scale[:, None]).ravel())
    mesh.update()
    return stage.paint(obj, (0.82, 0.8, 0.76), "Polyhedron")


def surface_of(mesh_obj):
    """The mesh engine's surface of a mesh object, in its own space (from foreach_get)."""
    mesh = mesh_obj.data
    mesh.calc_loop_triangles()
    vertices = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", vertices)
    triangles = np.empty(3 * len(mesh.loop_triangles), dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", triangles)
    return MeshSurface(vertices.reshape(-1, 3), triangles.reshape(-1, 3))


#: The source of the geodesic fans of Figs. 4 and 5, and their length.
FAN_SOURCE, FAN_COUNT, FAN_LENGTH = (0.25, -0.85, 0.3), 28, 1.5


def fan_source(surface):
    return surface.closest_points(np.array(FAN_SOURCE))[0][0]


def draw_paths(name, paths, rgb, bevel=0.008):
    """Polylines, each (k, 3) in the mesh's space."""
    for i, points in enumerate(paths):
        stage.polyline(f"{name} {i}", points, bevel, rgb)


def straightest_fan(surface, source):
    """Straightest geodesics from `source` in FAN_COUNT directions, FAN_LENGTH long (exp, Fig. 4),
    each as the polyline of its walk, lifted, and their end points."""
    directions = surface.tangent_directions(source, np.linspace(0.0, 2 * np.pi, FAN_COUNT, endpoint=False))
    walks = [surface.straightest_path(source, FAN_LENGTH * direction) for direction in directions]
    return [_lifted(surface, walk) for walk in walks], np.array([walk[-1] for walk in walks])


def _lifted(surface, points, lift=0.006):
    """Positions of surface points, lifted a little off the surface along its normals."""
    return surface.positions(points) + lift * surface.normals_at(points)


def figure_4():
    """exp: straightest geodesics from one point of a polyhedron, at equal angles (Example 19)."""
    solid = polyhedron()
    surface = surface_of(solid)
    source = fan_source(surface)
    walks, _ = straightest_fan(surface, source)
    draw_paths("Straightest", walks, STRAIGHTEST)
    stage.marker("Source", surface.positions(source), 0.035, CONTROL)
    _polyhedron_camera()


def figure_5():
    """log: shortest geodesics from the same point to the ends of Fig. 4's straightest geodesics:
    past a spherical vertex the two differ."""
    solid = polyhedron()
    surface = surface_of(solid)
    source = fan_source(surface)
    _, ends = straightest_fan(surface, source)
    paths = [_lifted(surface, surface.path(source, end).points()) for end in ends]
    draw_paths("Shortest", paths, SHORTEST)
    for i, end in enumerate(ends):
        stage.marker(f"Target {i}", surface.positions(end), 0.018, SHORTEST)
    stage.marker("Source", surface.positions(source), 0.035, CONTROL)
    _polyhedron_camera()


def figure_6():
    """A Bézier curve on a polyhedron: a cubic by shortest geodesics, with its control polygon."""
    solid = polyhedron()
    controls = np.array([(-0.75, -0.6, 0.35), (-0.25, -1.0, -0.55), (0.45, -0.9, 0.75), (0.85, -0.45, -0.3)])
    bezier_with_polygon(solid, controls, 0.012, geodesic='SHORTEST', samples=200, offset=0.006)
    _polyhedron_camera()


def _polyhedron_camera():
    stage.camera((1.0, -4.6, 1.6), target=(0.0, 0.0, 0.0), lens=45)
