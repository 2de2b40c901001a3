"""Render the demo figures headlessly: a Bézier curve on S² with its control polygon, a Bézier
curve of diffusion tensors in SPD(3) drawn as ellipsoids (Fig. 3 of the paper), a canal and a
ruled surface (Examples 20 and 21), and curves on a sculpted mesh by shortest, straightest and
tangent-projection geodesics (Fig. 4 and 5) with a tube along one of them.

    python dev/render_demo.py [--output out] [--resolution 960 640]
"""

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sandbox  # noqa: E402  (before bpy)

sys.path.insert(0, sandbox.REPO)
import bpy  # noqa: E402
import numpy as np  # noqa: E402
from mathutils import Matrix, Vector  # noqa: E402

import manifolds as mf  # noqa: E402


def material(name, rgb):
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.diffuse_color = (*rgb, 1.0)
    return mat


def set_material(obj, mat):
    obj.data.materials.clear()
    obj.data.materials.append(mat)


def uv_sphere(name, radius, location=(0, 0, 0), segments=64, rings=32):
    bpy.ops.mesh.primitive_uv_sphere_add(radius=radius, location=location, segments=segments, ring_count=rings)
    obj = bpy.context.active_object
    obj.name = name
    for polygon in obj.data.polygons:
        polygon.use_smooth = True
    return obj


def polyline_object(name, points, bevel):
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '3D'
    curve.bevel_depth = bevel
    curve.bevel_resolution = 3
    spline = curve.splines.new('POLY')
    spline.points.add(len(points) - 1)
    spline.points.foreach_set("co", np.hstack([points, np.ones((len(points), 1))]).ravel())
    obj = bpy.data.objects.new(name, curve)
    bpy.context.collection.objects.link(obj)
    return obj


def look_from(location, target=(0, 0, 0), lens=50):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.collection.objects.link(camera)
    camera.location = location
    direction = Vector(target) - Vector(location)
    camera.rotation_euler = direction.to_track_quat('-Z', 'Y').to_euler()
    camera.data.lens = lens
    bpy.context.scene.camera = camera
    return camera


def setup_render(path, resolution):
    scene = bpy.context.scene
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.display.shading.light = 'STUDIO'
    scene.display.shading.color_type = 'MATERIAL'
    scene.display.shading.show_shadows = True
    scene.display.shading.show_cavity = True
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = path
    world = scene.world or bpy.data.worlds.new("World")
    scene.world = world
    world.color = (1.0, 1.0, 1.0)


def render(path, resolution):
    setup_render(path, resolution)
    bpy.ops.render.render(write_still=True)
    return path


def sphere_figure(path, resolution):
    """The operator's default curve on S², its geodesic control polygon and control points."""
    sandbox.fresh_scene()
    globe = uv_sphere("Sphere", 0.985)
    set_material(globe, material("Globe", (0.82, 0.84, 0.86)))
    bpy.ops.mbezier.add_sphere_curve(samples=200, bevel_depth=0.018)
    curve = bpy.context.active_object
    set_material(curve, material("Curve", (0.85, 0.18, 0.12)))
    s2 = mf.Sphere(2)
    controls = s2.from_directions([c.co[:] for c in curve.manifold_bezier.controls])
    arcs = mf.polygon(s2.geodesic, controls, 64).reshape(-1, 3)
    polygon = polyline_object("Control polygon", arcs, 0.007)
    set_material(polygon, material("Polygon", (0.15, 0.3, 0.7)))
    for i, point in enumerate(controls):
        dot = uv_sphere(f"p{i}", 0.035, tuple(point), 24, 12)
        set_material(dot, material("Control", (0.1, 0.2, 0.55)))
    centre = controls.mean(axis=0) / np.linalg.norm(controls.mean(axis=0))
    look_from(tuple(4.2 * centre + (0.4, -0.9, 0.3)), target=tuple(0.35 * centre), lens=50)
    return render(path, resolution)


def spd_figure(path, resolution, samples=9):
    """Four diffusion tensors and the SPD(3) Bézier curve between them, as ellipsoids whose axes
    are the eigenvectors scaled by the eigenvalues (Example 18, Fig. 3)."""
    sandbox.fresh_scene()
    spd = mf.SPD(3)
    axes = [np.diag(d) for d in ((1.2, 0.3, 0.3), (0.35, 1.0, 0.35), (0.8, 0.8, 0.2), (0.3, 0.3, 1.1))]
    turn = [mf.Rotations().exp(np.eye(3), mf.linalg.hat(w)) for w in
            ((0, 0, 0.3), (0.4, 0, 0), (0, 0.5, 0.2), (0.2, 0.3, 0))]
    controls = np.stack([q @ a @ q.T for q, a in zip(turn, axes)])
    tensors = mf.bezier(spd.geodesic, controls, np.linspace(0, 1, samples))
    interpolated, given = material("Interpolated", (0.95, 0.65, 0.2)), material("Given", (0.2, 0.45, 0.8))
    spacing = 1.15
    for row, (label, items, mat) in enumerate((("control", controls, given), ("curve", tensors, interpolated))):
        offsets = np.linspace(-(len(tensors) - 1) / 2, (len(tensors) - 1) / 2, len(items)) * spacing
        for k, (tensor, x) in enumerate(zip(items, offsets)):
            values, vectors = np.linalg.eigh(tensor)
            if np.linalg.det(vectors) < 0:
                vectors[:, 0] *= -1
            ellipsoid = uv_sphere(f"{label}{k}", 0.5, segments=40, rings=20)
            transform = np.eye(4)
            transform[:3, :3] = vectors @ np.diag(values)
            transform[:3, 3] = (x, 0.0, 1.35 * (1 - row))
            ellipsoid.matrix_world = Matrix(transform.tolist())
            set_material(ellipsoid, mat)
    look_from((0.0, -13.0, 2.2), target=(0.0, 0.0, 0.65), lens=42)
    return render(path, resolution)


def surfaces_figure(path, resolution):
    """A canal surface (Example 20) and a ruled surface (Example 21) from the default points."""
    sandbox.fresh_scene()
    bpy.ops.mbezier.add_surface(kind='CANAL', samples=96, sides=48, radius=0.28)
    set_material(bpy.context.active_object, material("Canal", (0.35, 0.62, 0.45)))
    bpy.ops.mbezier.add_surface(kind='RULED', samples=96, sides=2, s_min=-0.6, s_max=0.6)
    ruled = bpy.context.active_object
    ruled.location = (0.0, 0.0, -2.0)
    set_material(ruled, material("Ruled", (0.85, 0.55, 0.25)))
    look_from((4.6, -5.6, 2.4), target=(1.6, 0.0, -0.8), lens=38)
    return render(path, resolution)


def add_mesh_curve(mesh_obj, positions, rgb, **options):
    """A curve on `mesh_obj` through the surface points nearest `positions` (its local space)."""
    bpy.context.view_layer.objects.active = mesh_obj
    picked = [{"name": f"p{i}", "co": tuple(p)} for i, p in enumerate(positions)]
    bpy.ops.mbezier.add_mesh_curve(picked=picked, **options)
    curve = bpy.context.active_object
    set_material(curve, material(f"Curve {rgb}", rgb))
    return curve


def sculpt_figure(path, resolution):
    """Curves on a bumpy sculpt-like sphere (a Displace modifier on an icosphere): one control
    polygon joined by the shortest and tangent-projection geodesics (nearly the same curve here;
    on a surface this rough, straightest geodesics reach few of the de Casteljau triangle's points),
    and a closed C¹ chain drawn as a canal tube."""
    sandbox.fresh_scene()
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=6, radius=1.0)
    sculpt = bpy.context.active_object
    for polygon in sculpt.data.polygons:
        polygon.use_smooth = True
    texture = bpy.data.textures.new("Bumps", 'CLOUDS')
    texture.noise_scale = 0.45
    displace = sculpt.modifiers.new("Displace", 'DISPLACE')
    displace.texture, displace.strength, displace.mid_level = texture, 0.25, 0.5
    set_material(sculpt, material("Clay", (0.78, 0.74, 0.7)))
    around = np.array([(-0.42, -1.0, 0.2), (-0.2, -1.0, 0.68), (0.2, -1.0, 0.12), (0.42, -1.0, 0.6)])
    colours = {'SHORTEST': (0.85, 0.18, 0.12), 'TANGENT_PROJECTION': (0.2, 0.6, 0.3)}
    for geodesic, rgb in colours.items():
        add_mesh_curve(sculpt, around, rgb, geodesic=geodesic, samples=160, offset=0.01, bevel_depth=0.01)
    for i, point in enumerate(bpy.context.active_object.manifold_bezier.controls):
        dot = uv_sphere(f"p{i}", 0.04, tuple(point.co), 24, 12)
        set_material(dot, material("Control", (0.1, 0.1, 0.1)))
    # a closed C¹ chain of two cubic segments below, drawn as a canal tube around it
    angles = np.linspace(0, 2 * np.pi, 7)[:-1]
    ring = np.stack([0.42 * np.cos(angles), -np.ones(6), 0.3 * np.sin(angles) - 0.45], axis=1)
    loop = add_mesh_curve(sculpt, ring, (0.9, 0.6, 0.2), layout='C1', cyclic=True, samples=64, offset=0.03)
    bpy.context.view_layer.objects.active = loop
    bpy.ops.mbezier.add_surface(kind='CANAL', along_curve=True, radius=0.03, sides=24)
    set_material(bpy.context.active_object, material("Tube", (0.95, 0.65, 0.2)))
    loop.hide_render = True
    look_from((0.3, -4.4, 0.6), target=(0.0, 0.0, 0.0), lens=48)
    return render(path, resolution)


def render_demo(output_dir, resolution=(960, 640)):
    """Render every demo figure into `output_dir`; returns the PNG paths."""
    os.makedirs(output_dir, exist_ok=True)
    if sandbox.MODULE not in bpy.context.preferences.addons:
        sandbox.enable()
    return [sphere_figure(os.path.join(output_dir, "sphere_bezier.png"), resolution),
            spd_figure(os.path.join(output_dir, "spd_ellipsoids.png"), resolution),
            surfaces_figure(os.path.join(output_dir, "surfaces.png"), resolution),
            sculpt_figure(os.path.join(output_dir, "curves_on_a_sculpt.png"), resolution)]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", default=os.path.join(sandbox.REPO, "out"))
    parser.add_argument("--resolution", nargs=2, type=int, default=(960, 640), metavar=("W", "H"))
    args = parser.parse_args(argv)
    for path in render_demo(args.output, tuple(args.resolution)):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
