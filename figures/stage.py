"""The stage every figure is built on: a fresh scene, materials, markers, a camera, and the
render and save of the result."""

import math
import os

import bpy
import numpy as np
from mathutils import Matrix, Vector

ENGINES = {"workbench": 'BLENDER_WORKBENCH', "cycles": 'CYCLES'}


def fresh_scene():
    """Blender's factory start-up scene with every object removed; the extension stays enabled."""
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for collection in (bpy.data.meshes, bpy.data.curves, bpy.data.cameras, bpy.data.lights,
                       bpy.data.materials):
        for block in list(collection):
            collection.remove(block)
    return bpy.context.scene


def material(name, rgb, roughness=0.45):
    """A plain material that Workbench (its viewport colour) and Cycles (its base colour) agree on:
    the one called `name` (or `name.001`, ...) of that colour, made when there is none."""
    colour = (*rgb, 1.0)
    for mat in bpy.data.materials:
        if mat.name.split(".")[0] == name and np.allclose(mat.diffuse_color, colour):
            return mat
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = colour
    _use_nodes(mat)
    shader = mat.node_tree.nodes.get("Principled BSDF") if mat.node_tree else None
    if shader is not None:
        shader.inputs["Base Color"].default_value = (*rgb, 1.0)
        shader.inputs["Roughness"].default_value = roughness
    return mat


def _use_nodes(block):
    """Shader nodes on a material or world (always on from Blender 5.0, where the switch is deprecated)."""
    if bpy.app.version < (5, 0, 0):
        block.use_nodes = True


def paint(obj, rgb, name=None):
    obj.data.materials.clear()
    obj.data.materials.append(material(name or obj.name, rgb))
    return obj


def mesh_object(name, vertices, faces, smooth=False):
    """A mesh object from vertices (n, 3) and triangles or quads (m, k), linked to the scene."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(np.asarray(vertices, dtype=float).tolist(), [], np.asarray(faces).tolist())
    mesh.validate()
    mesh.polygons.foreach_set("use_smooth", [smooth] * len(mesh.polygons))
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.collection.objects.link(obj)
    return obj


def shade_smooth(obj):
    obj.data.polygons.foreach_set("use_smooth", [True] * len(obj.data.polygons))
    return obj


def marker(name, location, radius, rgb):
    """A small sphere marking a point (a control point, a source)."""
    bpy.ops.mesh.primitive_uv_sphere_add(radius=radius, location=tuple(location), segments=24, ring_count=12)
    obj = shade_smooth(bpy.context.active_object)
    obj.name = name
    return paint(obj, rgb, "Marker")


def polyline(name, points, bevel, rgb):
    """A curve object through points (k, 3), drawn as a tube of radius `bevel`."""
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '3D'
    curve.bevel_depth = bevel
    curve.bevel_resolution = 3
    spline = curve.splines.new('POLY')
    spline.points.add(len(points) - 1)
    spline.points.foreach_set("co", np.hstack([points, np.ones((len(points), 1))]).ravel())
    obj = bpy.data.objects.new(name, curve)
    bpy.context.collection.objects.link(obj)
    return paint(obj, rgb)


def place(obj, location=(0.0, 0.0, 0.0), linear=None):
    """Set an object's world matrix from a 3×3 linear part and a location."""
    transform = np.eye(4)
    if linear is not None:
        transform[:3, :3] = linear
    transform[:3, 3] = location
    obj.matrix_world = Matrix(transform.tolist())
    return obj


def camera(location, target=(0.0, 0.0, 0.0), lens=50.0):
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.collection.objects.link(cam)
    cam.location = location
    cam.rotation_euler = (Vector(target) - Vector(location)).to_track_quat('-Z', 'Y').to_euler()
    cam.data.lens = lens
    bpy.context.scene.camera = cam
    return cam


def _lights(scene):
    """A key sun and a soft fill for Cycles (Workbench lights with its studio light)."""
    for name, energy, angles in (("Key", 3.5, (50, 10, 30)), ("Fill", 1.2, (70, 0, 200))):
        sun = bpy.data.lights.new(name, 'SUN')
        sun.energy = energy
        sun.angle = math.radians(8)
        obj = bpy.data.objects.new(name, sun)
        obj.rotation_euler = tuple(math.radians(a) for a in angles)
        scene.collection.objects.link(obj)


def configure(resolution, samples, engine):
    """Render settings of the current scene: white background, `engine` ('workbench' or 'cycles'),
    `samples` anti-aliasing or path-tracing samples."""
    scene = bpy.context.scene
    scene.render.engine = ENGINES[engine]
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.view_settings.view_transform = 'Standard'      # a white world renders white
    scene.render.image_settings.file_format = 'PNG'
    world = scene.world or bpy.data.worlds.new("World")
    scene.world = world
    world.color = (1.0, 1.0, 1.0)
    if engine == "workbench":
        shading = scene.display.shading
        shading.light, shading.color_type = 'STUDIO', 'MATERIAL'
        shading.show_shadows, shading.show_cavity = True, True
        scene.display.render_aa = _workbench_aa(samples)
    else:
        scene.cycles.device = 'CPU'
        scene.cycles.samples = samples
        scene.cycles.use_denoising = False
        _use_nodes(world)
        background = world.node_tree.nodes.get("Background") if world.node_tree else None
        if background is not None:
            background.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
            background.inputs["Strength"].default_value = 0.6
        _lights(scene)


def _workbench_aa(samples):
    """Workbench's anti-aliasing setting nearest `samples` (it offers 1, 5, 8, 11, 16 and 32)."""
    levels = ((1, 'OFF'), (5, '5'), (8, '8'), (11, '11'), (16, '16'), (32, '32'))
    return min(levels, key=lambda level: abs(level[0] - samples))[1]


def render_and_save(png_path, blend_path):
    """Render the scene's camera view to a PNG and save the scene as a .blend."""
    os.makedirs(os.path.dirname(os.path.abspath(png_path)), exist_ok=True)
    bpy.context.scene.render.filepath = os.path.abspath(png_path)
    bpy.ops.render.render(write_still=True)
    blend_path = os.path.abspath(blend_path)
    if os.path.exists(blend_path):
        os.remove(blend_path)              # replaced, not kept as a .blend1 backup
    bpy.ops.wm.save_as_mainfile(filepath=blend_path, check_existing=False, copy=True)
