"""Live updates in the worker thread: the thread's rules (newest job per curve, the main thread
stopping a job to use the engine, superseded and failed work), then curves on a mesh updated
through it after a modifier change and a panel edit, and results dropped on undo."""

import sys
import threading

import bpy
import numpy as np
import pytest
import sandbox

import manifolds
from test_mesh_curve_ops import (activate, add_curve, curve_points, curve_with_tube, evaluated_surface, ring_empties,
                                 tube_radius_error)
from test_mesh_curve_ops import torus  # noqa: F401  (the fixture)


def extension(module):
    return sys.modules[f"{sandbox.MODULE}.operators.{module}"]


def engine():
    """The engine package as the extension loaded it."""
    return sys.modules[f"{sandbox.MODULE}.manifolds"]


@pytest.fixture
def worker(addon):
    thread = extension("worker").Worker()
    yield thread
    thread.close()


def test_a_newer_job_replaces_one_not_started(worker):
    """While the main thread holds the engine (even twice over) nothing starts; of two jobs for
    one key only the newer runs; a job of another key runs too."""
    runs = []
    with worker.engine(), worker.engine():           # re-entered, as by a handler on the main thread
        worker.submit("curve", lambda should_stop: runs.append(1) or 1)
        worker.submit("curve", lambda should_stop: runs.append(2) or 2)
        worker.submit("other", lambda should_stop: runs.append(3) or 3)
        assert worker.pending("curve") and not runs
    assert worker.wait(10)
    assert sorted(runs) == [2, 3] and sorted(worker.finished()) == [("curve", 2), ("other", 3)]
    assert not worker.busy() and not worker.pending("curve")


def test_the_main_thread_stops_a_running_job_which_runs_again(worker):
    """A job under way stops at its next check when the main thread asks for the engine, which it
    gets; afterwards the job runs again from the start and its result is handed back."""
    started, calls = threading.Event(), []

    def work(should_stop):
        calls.append(len(calls))
        started.set()
        if len(calls) == 1:
            while not should_stop():
                pass
            raise engine().Interrupted("asked to stop")      # the extension's own class
        return "done"

    worker.submit("curve", work)
    assert started.wait(10)
    with worker.engine():
        assert len(calls) == 1                 # the job waits for the main thread
    assert worker.wait(10)
    assert worker.finished() == [("curve", "done")] and len(calls) == 2 and worker.interruptions == 1


def test_superseded_and_failed_work(worker):
    """Superseded work is not handed back; an error is handed back as the result."""
    with worker.engine():
        worker.submit("dropped", lambda should_stop: "stale")
        worker.supersede("dropped")
        worker.submit("broken", lambda should_stop: manifolds.Sphere(2).check(np.zeros(3)))
    assert worker.wait(10)
    ((key, error),) = worker.finished()
    assert key == "broken" and isinstance(error, manifolds.ManifoldError)


@pytest.fixture
def in_worker(monkeypatch):
    """Live updates sent to the extension's worker thread, as outside background mode."""
    live = extension("live")
    monkeypatch.setattr(live, "UPDATES_IN_WORKER", True)
    yield live
    live.WORKER.supersede()
    live.WORKER.wait(30)
    live.WORKER.finished()


def test_a_modifier_change_updates_the_curve_through_the_worker(torus, in_worker):
    """The change starts an update; the curve stays as it was until the main thread applies the
    result, then lies on the displaced mesh, and a tube along it follows."""
    curve, tube = curve_with_tube(torus)
    shape = curve_points(curve).copy()
    torus.modifiers.new("Displace", 'DISPLACE').strength = 0.2
    bpy.context.view_layer.update()
    assert in_worker.WORKER.wait(60) and not in_worker.updating(curve)
    assert np.array_equal(curve_points(curve), shape)            # not applied yet
    assert in_worker.apply_finished() is None                    # nothing left to look for
    assert np.abs(curve_points(curve) - shape).max() > 0.1 and curve.manifold_bezier.status == ""
    bpy.context.view_layer.update()                              # reported to the tube's handler
    assert tube_radius_error(tube, curve) < 1e-5
    fresh = evaluated_surface(torus)
    lifted = curve_points(curve) - 0.05 * fresh.normals_at(fresh.closest_points(curve_points(curve))[0])
    assert fresh.closest_points(lifted)[1].max() < 1e-3


def test_a_panel_edit_updates_through_the_worker_and_undo_drops_it(torus, in_worker):
    ring_empties(torus, 4)
    curve = add_curve(samples=17)
    curve.manifold_bezier.samples = 21
    assert in_worker.WORKER.wait(60)
    in_worker.apply_finished()
    assert len(curve_points(curve)) == 21
    curve.manifold_bezier.samples = 13
    assert in_worker.WORKER.wait(60)
    in_worker.drop_updates()                                     # as after an undo
    in_worker.apply_finished()
    assert len(curve_points(curve)) == 21


def test_an_operator_takes_the_engine_from_a_running_update(torus, in_worker):
    """Inserting a control point while an update runs: the operator's result is kept and the
    older update's is not (the operator supersedes it)."""
    ring_empties(torus, 4)
    curve = add_curve(samples=17, layout='C0', degree=1)
    curve.manifold_bezier.samples = 29                           # an update in the worker
    activate(curve)
    assert bpy.ops.mbezier.insert_control('EXEC_DEFAULT', index=0) == {'FINISHED'}
    assert in_worker.WORKER.wait(60)
    in_worker.apply_finished()
    assert len(curve.manifold_bezier.controls) == 5
    assert len(curve_points(curve)) == 29 * 4 - 3               # four segments sharing their ends


def test_an_edit_away_from_the_curve_reuses_its_paths(torus):
    """Moving vertices on the far side of the torus: the update sets the mesh up from the last
    one and finds every path of the curve kept (its control points are read back as stored), so
    the curve is the same bit for bit."""
    reading = extension("mesh_reading")
    reading._surfaces.clear()                          # only this curve's paths remembered
    angles = np.array([0.2, 0.45, 0.7])                    # a short curve up the torus' outside
    picked = [{"name": f"p{i}", "co": (1.268 * np.cos(a), 1.268 * np.sin(a), 0.225)} for i, a in enumerate(angles)]
    curve = add_curve(samples=17, picked=picked)
    shape = curve_points(curve).copy()
    before = next(reversed(reading._surfaces.values())).surface
    flat = np.empty(3 * len(torus.data.vertices))
    torus.data.vertices.foreach_get("co", flat)
    positions = flat.reshape(-1, 3)
    gaps = np.linalg.norm(positions[:, None] - (np.array(curve.matrix_world.inverted()) @ np.c_[
        curve_points(curve), np.ones(len(shape))].T).T[None, :, :3], axis=2)
    far = gaps.min(axis=1) > 0.6
    assert 20 < far.sum() < len(positions)
    positions[far] *= 1.05
    torus.data.vertices.foreach_set("co", positions.ravel())
    torus.data.update()
    bpy.context.view_layer.update()
    after = next(reversed(reading._surfaces.values())).surface
    assert after is not before and after.topology is before.topology
    assert len(after._recent[True]) == len(before._recent[True]) > 0
    assert np.array_equal(curve_points(curve), shape) and curve.manifold_bezier.status == ""


def test_the_evaluated_mesh_is_read_as_blender_triangulates_it(scene):
    """Both ways of reading a mesh give Blender's loop triangles: the attribute arrays of a mesh
    of triangles, and the loop triangles themselves for quads (a torus) after its triangulation."""
    import bmesh
    io = extension("blender_io")
    bpy.ops.mesh.primitive_torus_add(major_segments=24, minor_segments=8)
    obj = bpy.context.active_object
    depsgraph = bpy.context.evaluated_depsgraph_get()

    def loop_triangles():
        mesh = obj.evaluated_get(depsgraph).to_mesh()
        triangles = np.array([t.vertices[:] for t in mesh.loop_triangles])
        polygons = np.array([t.polygon_index for t in mesh.loop_triangles])
        positions = np.array([v.co[:] for v in mesh.vertices])
        obj.evaluated_get(depsgraph).to_mesh_clear()
        return positions, triangles, polygons

    for _ in range(2):                                   # quads, then the same torus in triangles
        vertices, triangles, polygons = io.mesh_triangles(obj, depsgraph)
        expected = loop_triangles()
        assert np.array_equal(vertices, expected[0]) and vertices.dtype == np.float64
        assert np.array_equal(triangles, expected[1]) and np.array_equal(polygons, expected[2])
        bm = bmesh.new()
        bm.from_mesh(obj.data)
        bmesh.ops.triangulate(bm, faces=bm.faces)
        bm.to_mesh(obj.data)
        bm.free()
        obj.data.update()
        depsgraph = bpy.context.evaluated_depsgraph_get()
    assert len(obj.data.polygons) == len(triangles)
