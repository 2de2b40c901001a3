"""Issue 18 §4: long work shows progress and can be cancelled. Evaluations go in parts that report
how far they are (and that give the same points as one go); an update in the worker thread is
cancelled by Esc (the watcher) or the panel's Cancel and stops within moments, the curve keeping
its last shape; a new curve made in the worker thread is handed to its operator, or dropped.

Background Blender sends no events and runs no timers: the watcher's and the operator's modal
steps are called here with a synthetic Esc, and the worker's results are collected by calling
the timer function; starting the watcher from that timer needs a window and is not exercised."""

import sys
import time
from types import SimpleNamespace

import bpy
import numpy as np
import pytest
import sandbox

import manifolds as mf
from test_live_updates import in_worker  # noqa: F401  (the fixture)
from test_mesh_curve_ops import add_curve, curve_points, ring_empties
from test_mesh_curve_ops import torus  # noqa: F401  (the fixture)


def extension(module):
    return sys.modules[f"{sandbox.MODULE}.{module}"]


def test_evaluations_in_parts_report_progress_and_give_the_same_points(addon):
    splines = extension("manifolds.splines")
    phi = mf.Euclidean(3).geodesic
    segments = np.random.default_rng(7).normal(size=(2, 4, 3))
    heard = []
    points = splines.evaluate(phi, segments, "SUBDIVISION", depth=11, progress=heard.append)
    whole = mf.trace_by_subdivision(phi, segments, 11)
    assert np.array_equal(points, np.concatenate([whole[:, :-1].reshape(-1, 3), whole[-1, -1:]]))
    assert len(heard) == 2 * 2 ** 3 and np.all(np.diff(heard) > 0) and heard[-1] == 1.0
    heard.clear()
    points = splines.evaluate(phi, segments, "DIRECT", samples=1000, progress=heard.append)
    whole = mf.bezier(phi, segments, np.linspace(0, 1, 1000))
    assert np.array_equal(points, np.concatenate([whole[:, :-1].reshape(-1, 3), whole[-1, -1:]]))
    assert heard == [0.256, 0.512, 0.768, 1.0]


def test_an_update_reports_its_progress(torus, in_worker):
    curve = add_curve(samples=9, picked=[{"name": f"p{i}", "co": c} for i, c in enumerate(
        [(1.268, 0.0, 0.225), (0.0, 1.268, 0.225), (-1.268, 0.0, 0.225)])])
    curve.manifold_bezier.samples = 600
    assert in_worker.updating(curve)
    assert in_worker.WORKER.wait(120)
    assert in_worker.progress_of(curve) == 1.0                    # done, not yet kept
    in_worker.apply_finished()
    assert len(curve_points(curve)) == 600 and in_worker.progress_of(curve) == 0.0


@pytest.mark.parametrize("largest", [{"samples": 100000}, {"evaluation": 'SUBDIVISION', "depth": 16}])
def test_esc_cancels_a_long_update_and_the_curve_keeps_its_shape(torus, in_worker, largest):
    """The panel's largest values (100,000 samples, depth 16) take minutes; the update reports its
    first parts, and Esc in the watcher stops it within seconds."""
    ring_empties(torus, 4)
    curve = add_curve(samples=9)
    shape = curve_points(curve).copy()
    with extension("operators.sphere_curves").updates_suspended(curve.manifold_bezier) as settings:
        for name, value in largest.items():
            setattr(settings, name, value)
    in_worker.rebuild_later(curve)
    deadline = time.monotonic() + 30
    while in_worker.progress_of(curve) == 0.0 and time.monotonic() < deadline:
        time.sleep(0.05)                                          # under way: its first part done
    assert 0.0 < in_worker.progress_of(curve) < 0.1 and in_worker.updating(curve)
    assert "updating 1 curve" in in_worker.long_work_text() and "Esc cancels" in in_worker.long_work_text()
    watcher = SimpleNamespace(_end=lambda context, result: result)
    esc = SimpleNamespace(type='ESC', value='PRESS')
    assert in_worker.MBEZIER_OT_watch_updates.modal(watcher, bpy.context, esc) == {'CANCELLED'}
    started = time.monotonic()
    assert in_worker.WORKER.wait(10) and time.monotonic() - started < 10
    in_worker.apply_finished()
    assert np.array_equal(curve_points(curve), shape)
    assert "cancelled" in curve.manifold_bezier.status and not in_worker.updating(curve)
    with extension("operators.sphere_curves").updates_suspended(curve.manifold_bezier) as settings:
        settings.evaluation, settings.samples = 'DIRECT', 13
    in_worker.rebuild_later(curve)                                 # a new setting updates again
    assert in_worker.WORKER.wait(60)
    in_worker.apply_finished()
    assert len(curve_points(curve)) == 13 and curve.manifold_bezier.status == ""


def test_the_panels_cancel_stops_updates(torus, in_worker):
    ring_empties(torus, 4)
    curve = add_curve(samples=9)
    curve.manifold_bezier.samples = 100000
    assert bpy.ops.mbezier.cancel_updates() == {'FINISHED'}
    assert in_worker.WORKER.wait(10)
    in_worker.apply_finished()
    assert len(curve_points(curve)) == 9 and "cancelled" in curve.manifold_bezier.status


def test_a_new_curve_made_in_the_worker_goes_to_its_operator_or_is_dropped(torus, in_worker):
    """What the operator's modal steps wait on: the creation work's result, collected by the
    timer function into `made` under the operator's key; superseded (Esc), it never arrives."""
    mesh_curves = extension("operators.mesh_curves")
    reading = extension("operators.mesh_reading")
    geometry = reading.read_geometry(torus, bpy.context.evaluated_depsgraph_get())
    positions = np.array([(1.268, 0.0, 0.225), (0.0, 1.268, 0.225)])
    options = SimpleNamespace(geodesic='SHORTEST', evaluation='DIRECT', samples=300, depth=6, layout='SINGLE',
                              degree=3, cyclic=False, offset=0.0)
    kept, dropped = ("new curve", -1), ("new curve", -2)
    in_worker.submit(kept, mesh_curves.creation_job(geometry, None, positions, options, in_worker.reporter(kept)))
    assert in_worker.WORKER.wait(60)
    in_worker.apply_finished()
    shape, controls, points, note = in_worker.made.pop(kept)
    assert len(points) == 300 and shape.surface.closest_points(points)[1].max() < 1e-6 and note == ""
    options.samples = 100000
    in_worker.submit(dropped, mesh_curves.creation_job(geometry, None, positions, options))
    in_worker.WORKER.supersede(dropped)                          # what Esc does
    assert in_worker.WORKER.wait(10)
    in_worker.apply_finished()
    assert dropped not in in_worker.made and not in_worker.WORKER.pending(dropped)
