"""Issue 17 §2: fast first, exact next. The Locally Shortest geodesic is a choice of its own; a
live update of a curve by Shortest geodesics shows the curve of locally shortest paths first (no
exact search has run when it is handed back) and replaces it by the exact curve when that is
ready; a dropped exact update leaves the curve marked for a rebuild."""

import os
from types import SimpleNamespace

import bpy
import numpy as np
import pytest

from test_live_updates import in_worker  # noqa: F401  (the fixture)
from test_mesh_curve_ops import add_curve, curve_points, evaluated_surface, extension, ring_empties
from test_mesh_curve_ops import torus  # noqa: F401  (the fixture)


def test_the_worker_hands_back_early_results_in_order(addon):
    worker = extension("operators.worker")
    pool = worker.Worker()
    try:
        def job(should_stop):
            yield "fast"
            yield "faster still"
            return "exact"
        pool.submit("curve", job)
        assert pool.wait(10)
        results = pool.finished()
        assert [(key, type(r).__name__) for key, r in results] == [("curve", "Early"), ("curve", "Early"),
                                                                    ("curve", "str")]
        assert [r.value for _, r in results[:2]] == ["fast", "faster still"] and results[2][1] == "exact"
        pool.submit("curve", job)
        pool.supersede("curve")                       # dropped: neither its early nor its last result
        assert pool.wait(10) and pool.finished() == []
    finally:
        pool.close()


def _job_of(curve):
    live = extension("operators.live")
    state = extension("operators.curve_state")
    settings = curve.manifold_bezier
    geometry = extension("operators.mesh_reading").read_geometry(settings.mesh, bpy.context.evaluated_depsgraph_get())
    options = state.checked_options(settings)
    return live.curve_job(live.key(curve), geometry, state.stored_controls(settings), options), options


def test_a_shortest_curve_is_first_made_from_locally_shortest_paths(torus, in_worker):
    torus.modifiers.new("Displace", 'DISPLACE').strength = 0.15
    ring_empties(torus, 4)
    curve = add_curve(samples=17)
    for prepared in extension("operators.mesh_reading")._surfaces.values():
        prepared.surface.forget_paths()                     # as on a mesh the stroke has just changed
    work, options = _job_of(curve)
    steps = work(lambda: False)
    shape, controls, fast = next(steps)
    assert len(shape.surface._recent[True]) == 0             # no exact search yet: the stroke does not wait
    with pytest.raises(StopIteration) as finished:
        next(steps)
    _, _, exact = finished.value.value
    assert len(shape.surface._recent[True]) > 0
    evaluate = extension("operators.curve_state").evaluate
    locally = SimpleNamespace(**{**vars(options), "geodesic": 'LOCALLY_SHORTEST'})
    assert np.array_equal(fast, evaluate(shape.surface, controls, locally)[0])
    assert np.array_equal(exact, evaluate(shape.surface, controls, options)[0])
    assert np.allclose(exact, curve_points(curve), atol=1e-6)          # the curve the operator made
    _, gaps = evaluated_surface(torus).closest_points(fast)
    assert gaps.max() < 1e-6                                            # the fast curve is on the surface


def test_the_early_curve_is_shown_then_replaced(torus, in_worker, monkeypatch):
    ring_empties(torus, 4)
    curve = add_curve(samples=17)
    settings = curve.manifold_bezier
    exact_fingerprint = settings.built_from
    torus.modifiers.new("Displace", 'DISPLACE').strength = 0.15
    in_worker.flush()
    assert in_worker.WORKER.wait(120)
    results = in_worker.WORKER.finished()
    assert [type(r).__name__ for _, r in results] == ["Early", "tuple"]
    early, final = results
    monkeypatch.setattr(in_worker.WORKER, "finished", lambda: [early])
    in_worker.apply_finished()
    assert np.allclose(curve_points(curve), early[1].value[2], atol=1e-6)
    assert settings.built_from == "" and settings.status == ""         # rebuilt if the exact update is dropped
    monkeypatch.setattr(in_worker.WORKER, "finished", lambda: [final])
    in_worker.apply_finished()
    assert np.allclose(curve_points(curve), final[1][2], atol=1e-6)
    assert settings.built_from not in ("", exact_fingerprint)           # the displaced mesh, exactly


def test_locally_shortest_is_a_choice_kept_in_the_file(torus, tmp_path):
    ring_empties(torus, 4)
    curve = add_curve(geodesic='LOCALLY_SHORTEST', evaluation='INTERPOLATE', samples=13)
    controls = np.array([c.co[:] for c in curve.manifold_bezier.controls])
    assert np.abs(curve_points(curve)[::4] - controls).max() < 1e-5     # Aitken through every point
    path = os.path.join(tmp_path, "locally.blend")
    name = curve.name
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    settings = bpy.data.objects[name].manifold_bezier
    assert settings.geodesic == 'LOCALLY_SHORTEST' and settings.evaluation == 'INTERPOLATE'
