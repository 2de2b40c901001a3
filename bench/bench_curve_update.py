"""Live updates of a curve on a sculpt, inside Blender: sculpt-like strokes on a noisy sphere of
10^4 to 10^6 triangles (one on the far side, one across the curve), after which the curve rebinds
and rebuilds, a moved control point, and an update in the worker thread.

    python bench/bench_curve_update.py [--levels 5 8]     (with the bpy wheel's Python; writes
    docs/benchmarks/curve-updates.md)

Each update is timed as a whole (the live link's rebuild, at once), the one across the curve also
by its parts: reading the evaluated mesh, its fingerprint, the incremental surface set-up,
rebinding the control points and evaluating the curve, beside a fresh set-up. In the worker thread:
how long the main thread is held, how long until the curve is kept, and how late a main-thread tick
every 10 ms runs meanwhile (the interpreter is shared with the worker).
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

import report  # noqa: E402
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
    """A sculpt-like dab: vertices near `centre` pushed out along the radial direction (a brush
    reaches about 2.6 radii)."""
    weight = np.exp(-np.sum((vertices - centre) ** 2, axis=1) / radius ** 2)
    weight[weight < 1e-3] = 0.0
    moved = vertices * (1 + height * weight)[:, None]
    obj.data.vertices.foreach_set("co", moved.ravel())
    obj.data.update()
    return moved


def main_thread_ticks(running, period=0.01):
    """Delays (s) of a main-thread tick every `period` while `running()`: how long Python on the
    main thread (a panel drawing, a handler) waits for the interpreter the worker shares."""
    delays = []
    while running():
        start = time.perf_counter()
        time.sleep(period)
        delays.append(time.perf_counter() - start - period)
    return np.array(delays) if delays else np.zeros(1)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", type=int, default=[5, 6, 8])
    args = parser.parse_args(argv)
    sandbox.enable()
    reading = extension("operators.mesh_reading")
    state = extension("operators.curve_state")
    live = extension("operators.live")
    curves = extension("manifolds.mesh.curves")
    rows = ["| mesh | update | seconds |", "|---|---|---:|"]
    print("\n".join(rows))
    for level in args.levels:
        sandbox.fresh_scene()
        reading._surfaces.clear()
        live.UPDATES_IN_WORKER = False
        obj, vertices = sculpt_object(level)
        name = f"sculpt {len(obj.data.polygons):,} tris"
        rng = np.random.default_rng(level)
        start = vertices[rng.integers(len(vertices))]
        picked = [{"name": f"p{i}", "co": tuple(p)} for i, p in enumerate(start + 0.2 * rng.normal(size=(4, 3)))]

        def row(what, seconds):
            rows.append(f"| {name} | {what} | {seconds:.3g} |")
            print(rows[-1], flush=True)

        _, seconds = timed(lambda: bpy.ops.mbezier.add_mesh_curve(picked=picked, samples=128))
        curve = bpy.context.active_object
        row("new curve (mesh set up, 128 samples)", seconds)
        far_side = -start
        vertices = stroke(obj, vertices, far_side)
        _, seconds = timed(bpy.context.view_layer.update)       # the live link rebuilds here
        assert curve.manifold_bezier.status == "", curve.manifold_bezier.status
        row("a stroke on the far side: whole update", seconds)
        across = np.mean([p["co"] for p in picked[1:3]], axis=0)
        surface_before = reading._surfaces[next(reversed(reading._surfaces))].surface
        vertices = stroke(obj, vertices, across * np.linalg.norm(start) / np.linalg.norm(across))
        _, seconds = timed(bpy.context.view_layer.update)
        assert curve.manifold_bezier.status == "", curve.manifold_bezier.status
        row("a stroke across the curve: whole update", seconds)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        read, seconds = timed(lambda: reading.read_geometry(obj, depsgraph))
        row("  read evaluated mesh", seconds)
        _, seconds = timed(lambda: curves.fingerprint(read.vertices, read.triangles))
        row("  fingerprint", seconds)
        surface, seconds = timed(lambda: extension("manifolds.mesh").MeshSurface(
            read.vertices, triangles=read.triangles, triangle_face=read.polygons, like=surface_before))
        row(f"  surface set-up after the stroke ({len(surface._recent[True])} of "
            f"{len(surface_before._recent[True])} paths kept)", seconds)
        stored = state.stored_controls(curve.manifold_bezier)
        stored.moved[:] = True                  # rebound to the nearest points, as after a new topology
        shape = reading.shape_for(read)
        controls, seconds = timed(lambda: state.bind_controls(shape, stored))
        row("  rebind 4 control points", seconds)
        _, seconds = timed(lambda: state.evaluate(shape.surface, controls, curve.manifold_bezier))
        row("  evaluate the curve", seconds)
        fresh, seconds = timed(lambda: extension("manifolds.mesh").MeshSurface(
            read.vertices, triangles=read.triangles, triangle_face=read.polygons))
        _, more = timed(lambda: fresh.shortest_paths)
        row("  (a fresh set-up of the same mesh)", seconds + more)
        moved = np.array(curve.manifold_bezier.controls[1].co) * 1.02 + 0.01
        _, seconds = timed(lambda: setattr(curve.manifold_bezier.controls[1], "co", tuple(moved)))
        assert curve.manifold_bezier.status == "", curve.manifold_bezier.status
        row("a moved control point (surface kept)", seconds)

        live.UPDATES_IN_WORKER = True
        vertices = stroke(obj, vertices, start, height=-0.02)
        _, seconds = timed(bpy.context.view_layer.update)
        row("in the worker thread: a stroke across, main thread busy", seconds)
        start_wait = time.perf_counter()
        delays = main_thread_ticks(lambda: live.updating(curve))
        live.apply_finished()
        row("  until the curve is kept", seconds + time.perf_counter() - start_wait)
        assert curve.manifold_bezier.status == "", curve.manifold_bezier.status
        row(f"  main-thread tick delay while it runs, median ({len(delays)} ticks)", float(np.median(delays)))
        row("  main-thread tick delay, max", float(delays.max()))
        live.UPDATES_IN_WORKER = None
    print("wrote", report.write_page("curve-updates", "Live updates of curves on meshes", __file__,
                                     __doc__.split("\n\n", 2)[2], rows, f"Blender {bpy.app.version_string}",
                                     NOTES))


NOTES = """Seconds of wall-clock time (what the artist waits), each update made at once unless it says the
worker thread. Python on the main thread (a panel, a handler) shares the interpreter with the worker,
so a main-thread tick can wait for the worker's garbage collection; the debounce and the
newest-job-only worker keep a stroke to one update at a time."""


if __name__ == "__main__":
    main()
