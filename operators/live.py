"""The live-update path of curves on meshes, in one place: a change (a sculpt stroke, an edit, a
modifier, a panel edit) marks the curves it affects (`follow_meshes`, a depsgraph handler, and the
settings' update callbacks), which rebuild once the changes pause, in the worker thread
(`rebuild_later` → `curve_job` → `apply_finished`) or at once (`rebuild`)."""

import time
from types import SimpleNamespace

import bpy
from bpy.app.handlers import persistent

from .. import manifolds
from ..manifolds.mesh import curves
from . import sphere_curves, surfaces, worker
from .curve_state import CURVE_OPTIONS, evaluate, keep_curve, mesh_gone, stored_controls
from .mesh_reading import read_mesh, surface_for, surface_of

#: Seconds without further changes to a mesh before the curves on it rebuild (while sculpting,
#: once the stroke pauses rather than at every dab).
UPDATE_DELAY = 0.3
_pending = {}          # curve object name → when its mesh last changed

#: The engine's thread for live updates: a sculpt stroke or a panel edit starts one, and the
#: viewport stays responsive while it runs.
WORKER = worker.Worker()
#: Seconds between looks for finished updates while the worker is busy.
POLL_INTERVAL = 0.05
#: Whether live updates go to the worker thread; None: outside background mode, where timers run
#: to apply their results (tests set it and apply the results themselves).
UPDATES_IN_WORKER = None


def rebuild(obj, depsgraph=None):
    """Re-evaluate a curve on a mesh from the settings and control points stored on it, rebinding
    the controls to the mesh as it is now, at once. Returns an error text (kept in
    settings.status) or ""; on failure the last good curve stays."""
    settings = obj.manifold_bezier
    mesh_obj = settings.mesh
    if mesh_gone(settings):
        return settings.status
    WORKER.supersede(obj.name_full)
    window_manager = bpy.context.window_manager
    window_manager.progress_begin(0, 2)
    try:
        with WORKER.engine():
            surface = surface_of(mesh_obj, depsgraph or bpy.context.evaluated_depsgraph_get())
            window_manager.progress_update(1)
            controls = curves.bind(surface, *stored_controls(settings))
            positions, _, _ = evaluate(surface, controls, settings)
    except manifolds.ManifoldError as error:
        settings.status = str(error)
        return settings.status
    finally:
        window_manager.progress_end()
    keep_curve(obj, surface, controls, positions)
    return ""


def rebuild_curve(obj):
    """Rebuild a Manifold Bézier curve of any kind from its stored settings, at once."""
    return (rebuild if obj.manifold_bezier.kind == 'MESH' else sphere_curves.rebuild)(obj)


def _in_worker(asynchronous):
    if asynchronous is not None:
        return asynchronous
    return not bpy.app.background if UPDATES_IN_WORKER is None else UPDATES_IN_WORKER


def rebuild_later(obj, depsgraph=None, asynchronous=None):
    """Rebuild a curve after a change: a curve on a mesh in the worker thread (the result applied
    by `apply_finished` on the main thread), unless in background mode, where no timers run to
    apply it and the rebuild is done at once; other curves are fast and rebuilt at once."""
    settings = obj.manifold_bezier
    if settings.kind != 'MESH':
        return sphere_curves.rebuild(obj)
    if not _in_worker(asynchronous):
        return rebuild(obj, depsgraph)
    mesh_obj = settings.mesh
    if mesh_gone(settings):
        return settings.status
    try:
        geometry = read_mesh(mesh_obj, depsgraph or bpy.context.evaluated_depsgraph_get())
    except manifolds.ManifoldError as error:
        settings.status = str(error)
        return settings.status
    WORKER.submit(obj.name_full, curve_job(geometry, mesh_obj.name, stored_controls(settings),
                                          SimpleNamespace(**{name: getattr(settings, name) for name in CURVE_OPTIONS})))
    if not bpy.app.timers.is_registered(apply_finished):
        bpy.app.timers.register(apply_finished, first_interval=POLL_INTERVAL)
    return ""


def curve_job(geometry, mesh_name, stored, options):
    """The engine work of one curve update, for the worker thread: no bpy in here."""
    def work(should_stop):
        surface = surface_for(*geometry, mesh_name)
        surface.should_stop = should_stop
        try:
            controls = curves.bind(surface, *stored)
            positions, _, _ = evaluate(surface, controls, options)
        finally:
            surface.should_stop = None
        return surface, controls, positions
    return work


def apply_finished():
    """Keep the curves the worker finished (a timer on the main thread); look again while it is
    busy. A curve renamed, removed or changed again meanwhile is left to its newer update."""
    for name, result in WORKER.finished():
        obj = bpy.data.objects.get(name)
        if obj is None or obj.type != 'CURVE' or obj.manifold_bezier.kind != 'MESH':
            continue
        if isinstance(result, manifolds.ManifoldError):
            obj.manifold_bezier.status = str(result)
        elif isinstance(result, Exception):
            obj.manifold_bezier.status = f"the update failed: {result!r}"
        else:
            keep_curve(obj, *result)         # the depsgraph then reports it to surfaces along it
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            for region in area.regions if area.type == 'VIEW_3D' else ():
                if region.type == 'UI':
                    region.tag_redraw()     # the sidebar's "Updating" label, not the viewport
    return POLL_INTERVAL if WORKER.busy() else None


def updating(obj):
    """Whether an update of this curve is under way in the worker thread."""
    return WORKER.pending(obj.name_full)


@persistent
def drop_updates(*_):
    """Undo, redo and loading a file change the curves under the worker: drop its results."""
    WORKER.supersede()
    _pending.clear()


@persistent
def follow_meshes(scene, depsgraph):
    """Mark the curves on meshes whose geometry changed (a depsgraph_update_post handler) and
    rebuild them once the changes pause; at once in background mode, where no timers run."""
    changed = {update.id.original for update in depsgraph.updates
               if isinstance(update.id, (bpy.types.Object, bpy.types.Mesh)) and update.is_updated_geometry}
    if not changed:
        return
    now = time.monotonic()
    for obj in scene.objects:
        settings = getattr(obj, "manifold_bezier", None)
        if settings is None or settings.kind != 'MESH' or settings.building or settings.mesh is None:
            continue
        if settings.mesh in changed or settings.mesh.data in changed:
            _pending[obj.name_full] = now
    if not _pending:
        return
    if bpy.app.background:
        flush(depsgraph)
    elif not bpy.app.timers.is_registered(_flush_when_quiet):
        bpy.app.timers.register(_flush_when_quiet, first_interval=UPDATE_DELAY)


def _flush_when_quiet():
    wait = UPDATE_DELAY - (time.monotonic() - max(_pending.values(), default=0.0))
    if wait > 0:
        return wait                   # the mesh is still changing: look again later
    flush()
    return None


def flush(depsgraph=None, asynchronous=None):
    """Rebuild every curve whose mesh changed since the last flush (in the worker thread outside
    background mode)."""
    asynchronous = _in_worker(asynchronous)
    names = list(_pending)
    _pending.clear()
    for name in names:
        obj = bpy.data.objects.get(name)
        if obj is None or obj.manifold_bezier.kind != 'MESH':
            continue
        if asynchronous:
            rebuild_later(obj, depsgraph, asynchronous=True)
        elif not rebuild(obj, depsgraph):
            surfaces.rebuild_along(obj, bpy.data.objects)


def unregister():
    WORKER.close()
    if bpy.app.timers.is_registered(apply_finished):
        bpy.app.timers.unregister(apply_finished)
