"""One live update of a curve on a sculpt, inside Blender: a sculpt-like edit of a noisy sphere of
10^4 to 10^6 triangles, after which the curve rebinds and rebuilds, and a moved control point.

    python bench/bench_curve_update.py [--levels 5 8]     (with the bpy wheel's Python)

Each update is timed as a whole (the live link's rebuild), then by its parts: reading the evaluated
mesh, its fingerprint, the surface set-up, rebinding the control points and evaluating the curve.
"""

import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.join(os.path.dirname(HERE), "dev")]
import sandbox  # noqa: E402  (before bpy)

import bpy  # noqa: E402
import numpy as np  # noqa: E402

from bench_mesh import icosphere, sculpt  # noqa: E402


def extension(module):
    return sys.modules[f"{sandbox.MODULE}.{module}"]


def timed(function):
    start = time.perf_counter()
    result = function()
    return result, time.perf_counter() - start


def sculpt_object(level):
    vertices, faces = icosphere(level)
    vertices = sculpt(vertices)
    mesh = bpy.data.meshes.new("Sculpt")
    extension("operators.blender_io").write_polygons(mesh, vertices, list(faces), smooth=True)
    obj = bpy.data.objects.new("Sculpt", mesh)
    bpy.context.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    return obj, vertices


def stroke(obj, vertices, centre, radius=0.15, height=0.02):
    """A sculpt-like dab: vertices near `centre` pushed out along the radial direction."""
    weight = np.exp(-np.sum((vertices - centre) ** 2, axis=1) / radius ** 2)
    moved = vertices * (1 + height * weight)[:, None]
    obj.data.vertices.foreach_set("co", moved.ravel())
    obj.data.update()
    return moved


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", type=int, default=[5, 6, 8])
    args = parser.parse_args(argv)
    sandbox.enable()
    mesh_curves = extension("operators.mesh_curves")
    curves = extension("manifolds.mesh.curves")
    print("| mesh | update | seconds |")
    print("|---|---|---:|")
    for level in args.levels:
        sandbox.fresh_scene()
        mesh_curves._surfaces.clear()
        obj, vertices = sculpt_object(level)
        name = f"sculpt {len(obj.data.polygons):,} tris"
        rng = np.random.default_rng(level)
        start = vertices[rng.integers(len(vertices))]
        picked = [{"name": f"p{i}", "co": tuple(p)} for i, p in enumerate(start + 0.2 * rng.normal(size=(4, 3)))]

        def row(what, seconds):
            print(f"| {name} | {what} | {seconds:.3g} |", flush=True)

        _, seconds = timed(lambda: bpy.ops.mbezier.add_mesh_curve(picked=picked, samples=128))
        curve = bpy.context.active_object
        row("new curve (mesh set up, 128 samples)", seconds)
        vertices = stroke(obj, vertices, start)
        _, seconds = timed(bpy.context.view_layer.update)       # the live link rebuilds here
        assert curve.manifold_bezier.status == "", curve.manifold_bezier.status
        row("after a sculpt stroke: whole update", seconds)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        (read, _), seconds = timed(lambda: (extension("operators.blender_io").mesh_triangles(obj, depsgraph), 0))
        row("  read evaluated mesh", seconds)
        _, seconds = timed(lambda: curves.fingerprint(read[0], read[1]))
        row("  fingerprint", seconds)
        surface, seconds = timed(lambda: extension("manifolds.mesh").MeshSurface(
            read[0], triangles=read[1], triangle_face=read[2]))
        _, more = timed(lambda: (surface.shortest_paths, surface.grid))
        row("  surface set-up", seconds + more)
        stored = mesh_curves.stored_controls(curve.manifold_bezier)
        controls, seconds = timed(lambda: curves.bind(surface, stored[0] * 1.001, stored[1]))
        row("  rebind 4 control points", seconds)
        _, seconds = timed(lambda: mesh_curves.evaluate(surface, controls, curve.manifold_bezier))
        row("  evaluate the curve", seconds)
        moved = np.array(curve.manifold_bezier.controls[1].co) * 1.02 + 0.01
        _, seconds = timed(lambda: setattr(curve.manifold_bezier.controls[1], "co", tuple(moved)))
        assert curve.manifold_bezier.status == "", curve.manifold_bezier.status
        row("a moved control point (surface kept)", seconds)


if __name__ == "__main__":
    main()
