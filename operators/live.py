"""The live-update path of curves on meshes, in one place.

A change marks the curves it affects: a mesh's geometry or stretch changing (`follow_meshes`, a
depsgraph handler), or a curve's own settings (their update callbacks call `rebuild_later`).
Marked curves rebuild once the changes pause (`flush`): their mesh is read once, and a curve
whose mesh is the geometry it was built from is left as it is. A rebuild runs in the worker
thread (`rebuild_later` → `curve_job` → `apply_finished`), or at once (`rebuild`) for operators
and in background mode. Work is keyed by the curve object's session_uid, which survives renames
and is never reused, and the newest request for a curve is the only one whose result is kept.
The same handler tidies after Blender's own operators: a converted curve is no longer live, a
deleted or joined mesh is let go of, and linked duplicates get their own curve data. Work in the
worker reports how far it is (PROGRESS), and can be cancelled (`cancel_updates`: the panel's
Cancel, and Esc in the watcher that long work starts)."""

import time
from types import SimpleNamespace

import bpy
from bpy.app.handlers import persistent

from .. import manifolds
from . import sphere_curves, surfaces, symmetry, worker
from .curve_state import (bind_controls, checked_options, evaluate, is_live, keep_curve, mesh_gone,
                          stored_controls)
from .mesh_reading import read_geometry, shape_for, stretch_changed

#: Seconds without further changes to a mesh before the curves on it rebuild (while sculpting,
#: once the stroke pauses rather than at every dab).
UPDATE_DELAY = 0.3
_pending = {}          # curve object's session_uid → when its mesh last changed

#: The engine's thread for live updates: a sculpt stroke or a panel edit starts one, and the
#: viewport stays responsive while it runs.
WORKER = worker.Worker()
#: Seconds between looks for finished updates while the worker is busy.
POLL_INTERVAL = 0.05
#: Whether live updates go to the worker thread; None: outside background mode, where timers run
#: to apply their results (tests set it and apply the results themselves).
UPDATES_IN_WORKER = None
#: Work handed to the worker: when it started, how far it is (0 to 1), by key; and the results of
#: new curves, for the operators making them.
_started = {}
PROGRESS = {}
made = {}
#: Other live objects whose work goes through the same worker, by kind: (whether an object is one,
#: how to keep a result of its work: keep(obj, result or exception, early)).
KEEPERS = {}


def key(obj):
    """The identity live work on a curve is kept under."""
    return obj.session_uid


def _failed(obj, error):
    """An update that cannot be made: the newest state of the curve, so pending work is dropped."""
    WORKER.supersede(key(obj))
    obj.manifold_bezier.status = str(error)
    return obj.manifold_bezier.status


def rebuild(obj, depsgraph=None, geometry=None, force=False):
    """Re-evaluate a curve on a mesh from the settings and control points stored on it, at once
    (on `geometry` when it was read already), with Blender's progress cursor. `force` drops
    changes made to its points by hand. Returns an error text (kept in settings.status) or "";
    on failure the last good curve stays."""
    settings = obj.manifold_bezier
    if mesh_gone(obj):
        return _failed(obj, settings.status)
    WORKER.supersede(key(obj))
    window_manager = bpy.context.window_manager
    window_manager.progress_begin(0, 1000)
    try:
        options = checked_options(settings)
        if geometry is None:
            geometry = read_geometry(settings.mesh, depsgraph or bpy.context.evaluated_depsgraph_get())
        job = curve_job(key(obj), geometry, stored_controls(settings), options,
                        lambda fraction: window_manager.progress_update(int(1000 * fraction)), fast_first=False)
        with WORKER.engine():
            shape, controls, positions = job(lambda: False)
    except manifolds.ManifoldError as error:
        return _failed(obj, error)
    finally:
        window_manager.progress_end()
    return "" if keep_curve(obj, shape, controls, positions, force) else settings.status


def rebuild_curve(obj, force=False):
    """Rebuild a Manifold Bézier curve of any kind from its stored settings, at once."""
    if obj.manifold_bezier.kind == 'MESH':
        return rebuild(obj, force=force)
    return sphere_curves.rebuild(obj)


def in_worker(asynchronous=None):
    """Whether live work goes to the worker thread (`asynchronous` None: the default)."""
    if asynchronous is not None:
        return asynchronous
    return not bpy.app.background if UPDATES_IN_WORKER is None else UPDATES_IN_WORKER


def rebuild_later(obj, depsgraph=None, asynchronous=None, geometry=None):
    """Rebuild a curve after a change: a curve on a mesh in the worker thread (the result applied
    by `apply_finished` on the main thread), unless in background mode, where no timers run to
    apply it and the rebuild is done at once; other curves are fast and rebuilt at once."""
    settings = obj.manifold_bezier
    if settings.kind != 'MESH':
        return sphere_curves.rebuild(obj)
    if not in_worker(asynchronous):
        return rebuild(obj, depsgraph, geometry)
    if mesh_gone(obj):
        return _failed(obj, settings.status)
    try:
        options = checked_options(settings)
        if geometry is None:
            geometry = read_geometry(settings.mesh, depsgraph or bpy.context.evaluated_depsgraph_get())
    except manifolds.ManifoldError as error:
        return _failed(obj, error)
    submit(key(obj), curve_job(key(obj), geometry, stored_controls(settings), options))
    return ""


def keeper(obj):
    """How to keep a result of the worker for `obj` when it is one of KEEPERS' kinds, or None."""
    return next((keep for owns, keep in KEEPERS.values() if obj is not None and owns(obj)), None)


def submit(job_key, work):
    """Hand work to the worker thread, note when, and look for its result on the main thread."""
    WORKER.submit(job_key, work)
    _started[job_key] = time.monotonic()
    PROGRESS[job_key] = 0.0
    if not bpy.app.timers.is_registered(apply_finished):
        bpy.app.timers.register(apply_finished, first_interval=POLL_INTERVAL)


def reporter(job_key):
    """A progress callback for work under `job_key` (the worker thread writes, the main thread reads)."""
    return lambda fraction: PROGRESS.__setitem__(job_key, fraction)


#: The share of an update's progress bar that the fast first curve takes, before the exact one.
FAST_SHARE = 0.1


def curve_job(job_key, geometry, stored, options, progress=None, fast_first=True):
    """The engine work of one curve update, for the worker thread: no bpy in here. With
    `fast_first`, a curve by Shortest geodesics is first made from Locally Shortest paths (fast,
    without the certificate) and handed back early, so a stroke never waits for the exact curve
    that follows it. `progress` (default: the worker's reporter for `job_key`) hears how far it is."""
    report = progress or reporter(job_key)

    def evaluated(should_stop, options_, share=(0.0, 1.0)):
        shape = shape_for(geometry)
        shape.surface.should_stop = should_stop
        try:
            controls = bind_controls(shape, stored)
            positions, _, _ = evaluate(shape.surface, controls, options_,
                                       lambda done: report(share[0] + (share[1] - share[0]) * done))
        finally:
            shape.surface.should_stop = None
        return shape, controls, positions

    def at_once(should_stop):
        return evaluated(should_stop, options)

    def fast_then_exact(should_stop):
        surface = shape_for(geometry).surface
        if surface.locally_shortest_geodesic is not surface.geodesic:     # one and the same off meshes
            fast = SimpleNamespace(**{**vars(options), "geodesic": 'LOCALLY_SHORTEST'})
            yield evaluated(should_stop, fast, (0.0, FAST_SHARE))
        return evaluated(should_stop, options, (FAST_SHARE, 1.0))

    return fast_then_exact if fast_first and options.geodesic == 'SHORTEST' else at_once


def apply_finished():
    """Keep the curves the worker finished (a timer on the main thread); look again while it is
    busy. A curve removed, or no longer a live curve, is left alone. The result of a new curve
    waits in `made` for the operator making it. Work that runs long gets the Esc watcher."""
    finished = WORKER.finished()
    objects = {key(obj): obj for obj in bpy.data.objects} if finished else {}
    for uid, result in finished:
        early = isinstance(result, worker.Early)
        if early:
            result = result.value
        else:
            _started.pop(uid, None)
            PROGRESS.pop(uid, None)
        if isinstance(uid, tuple):
            if not early:
                made[uid] = result
            continue
        obj = objects.get(uid)
        keep = keeper(obj)
        if keep is not None:
            keep(obj, result, early)
            continue
        if not is_live(obj) or mesh_gone(obj):
            continue
        if isinstance(result, manifolds.ManifoldError):
            obj.manifold_bezier.status = str(result)
        elif isinstance(result, Exception):
            obj.manifold_bezier.status = f"the update failed: {result!r}"
        elif keep_curve(obj, *result) and early:   # the depsgraph then reports it to surfaces along it
            settings = obj.manifold_bezier
            with sphere_curves.updates_suspended(settings):
                settings.built_from = ""     # not the exact curve yet: rebuilt if its update is dropped
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            for region in area.regions if area.type == 'VIEW_3D' else ():
                if region.type == 'UI':
                    region.tag_redraw()     # the sidebar's "Updating" label, not the viewport
    _watch_if_long()
    return POLL_INTERVAL if WORKER.busy() else None


def updating(obj):
    """Whether an update of this curve is under way in the worker thread."""
    return WORKER.pending(key(obj))


def progress_of(obj):
    """How far this curve's update in the worker thread is (0 to 1)."""
    return PROGRESS.get(key(obj), 0.0)


CANCELLED = "the update was cancelled: the curve shows its last shape (change a setting or Rebuild Curve to try again)"
CANCELLED_OTHER = "the update was cancelled: it shows its last shape (change a setting to try again)"


def cancel_updates():
    """Stop every update under way or waiting in the worker thread; the curves keep their last
    shape and say so. Returns how many were cancelled."""
    pending = [job_key for job_key in list(_started) if WORKER.pending(job_key)]
    objects = {key(obj): obj for obj in bpy.data.objects}
    for job_key in pending:
        WORKER.supersede(job_key)
        _started.pop(job_key, None)
        PROGRESS.pop(job_key, None)
        obj = objects.get(job_key)
        keep = keeper(obj)
        if keep is not None:
            keep(obj, manifolds.ManifoldError(CANCELLED_OTHER), False)
        elif is_live(obj):
            obj.manifold_bezier.status = CANCELLED
    return len(pending)


#: Seconds an update runs before the Esc watcher starts.
WATCH_AFTER = 1.0
_watching = []


def _watch_if_long():
    """Start the watcher (progress in the status bar, Esc cancels) once work has run a while; not
    in background mode, where there are no events."""
    if bpy.app.background or _watching or not _started or time.monotonic() - min(_started.values()) < WATCH_AFTER:
        return
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            region = next((r for r in area.regions if r.type == 'WINDOW'), None)
            if area.type == 'VIEW_3D' and region is not None:
                try:
                    with bpy.context.temp_override(window=window, area=area, region=region):
                        bpy.ops.mbezier.watch_updates('INVOKE_DEFAULT')
                except RuntimeError:
                    pass                     # no watcher: the sidebar still shows progress and Cancel
                return


def long_work_text():
    """The status bar's line while work runs in the worker thread."""
    count = len(_started)
    done = sum(PROGRESS.get(job_key, 0.0) for job_key in _started) / max(count, 1)
    return f"Manifold Bézier: updating {count} curve{'s' if count != 1 else ''}, {done:.0%} · Esc cancels"


class MBEZIER_OT_watch_updates(bpy.types.Operator):
    bl_idname = "mbezier.watch_updates"
    bl_label = "Watch Curve Updates"
    bl_description = "Show how far long curve updates are in the status bar, and cancel them with Esc"
    bl_options = {'INTERNAL'}

    def invoke(self, context, event):
        self.timer = context.window_manager.event_timer_add(0.2, window=context.window)
        context.window_manager.modal_handler_add(self)
        _watching.append(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            cancel_updates()
            return self._end(context, {'CANCELLED'})
        if not _started:
            return self._end(context, {'FINISHED'})
        if event.type == 'TIMER':
            context.workspace.status_text_set(long_work_text())
        return {'PASS_THROUGH'}

    def _end(self, context, result):
        context.window_manager.event_timer_remove(self.timer)
        context.workspace.status_text_set(None)
        _watching.remove(self)
        return result


class MBEZIER_OT_cancel_updates(bpy.types.Operator):
    bl_idname = "mbezier.cancel_updates"
    bl_label = "Cancel Updates"
    bl_description = "Stop the curve updates under way; the curves keep their last shape"

    def execute(self, context):
        self.report({'INFO'}, f"{cancel_updates()} update(s) cancelled")
        return {'FINISHED'}


classes = (MBEZIER_OT_watch_updates, MBEZIER_OT_cancel_updates)


@persistent
def drop_updates(*_):
    """Undo, redo and loading a file change the curves under the worker: drop its results."""
    WORKER.supersede()
    _pending.clear()
    _started.clear()
    PROGRESS.clear()


@persistent
def after_load(*_):
    """A file saved in the middle of an update (its settings being filled in) would keep those
    objects from ever updating: they are live again, and say so."""
    for obj in bpy.data.objects:
        for settings in (obj.manifold_bezier, obj.manifold_bezier_surface):
            if settings.building:
                settings.building = False
                settings.note = "the file was saved in the middle of an update; it updates again"


def tidy(scene):
    """After Blender's own operators (Convert, Delete, Join, Duplicate Linked): an object that is
    no longer a curve (a surface no longer a mesh) is no longer live; a curve whose mesh is gone
    lets go of it; a Curve datablock shared by live curves is copied for each but the first, so
    each keeps its own."""
    sharing = {}
    for obj in scene.objects:
        surface = getattr(obj, "manifold_bezier_surface", None)
        if surface is not None and surface.kind != 'NONE' and obj.type != 'MESH':
            with sphere_curves.updates_suspended(surface):
                surface.kind = 'NONE'
        settings = getattr(obj, "manifold_bezier", None)
        if settings is None or settings.kind == 'NONE':
            continue
        if obj.type != 'CURVE':
            with sphere_curves.updates_suspended(settings):
                settings.kind = 'NONE'
            settings.status = ""
            continue
        if settings.kind == 'MESH':
            mesh_gone(obj)
            symmetry.orphaned(obj)
        sharing.setdefault(obj.data, []).append(obj)
    for data, users in sharing.items():
        for obj in sorted(users, key=key)[1:]:
            obj.data = data.copy()


@persistent
def follow_meshes(scene, depsgraph):
    """Mark the curves on meshes whose geometry or stretch changed (a depsgraph_update_post
    handler), and those with a status whose own curve changed (a curve leaving Edit Mode); rebuild
    them once the changes pause; at once in background mode, where no timers run."""
    if depsgraph.id_type_updated('SCENE') or depsgraph.id_type_updated('COLLECTION'):
        tidy(scene)
    reshaped = {update.id.original for update in depsgraph.updates
                if isinstance(update.id, (bpy.types.Object, bpy.types.Mesh, bpy.types.Curve, bpy.types.MetaBall))
                and update.is_updated_geometry}
    moved = {update.id.original for update in depsgraph.updates
             if isinstance(update.id, bpy.types.Object) and update.is_updated_transform}
    if not reshaped and not moved:
        return
    now = time.monotonic()
    for obj in scene.objects:
        if not is_live(obj):
            continue
        settings = obj.manifold_bezier
        mesh_obj = settings.mesh
        if settings.building or mesh_obj is None or is_live(settings.mirror_of):
            continue                                      # a twin follows its source
        if (mesh_obj in reshaped or mesh_obj.data in reshaped or (mesh_obj in moved and stretch_changed(mesh_obj))
                or (settings.status and (obj in reshaped or obj.data in reshaped))):
            _pending[key(obj)] = now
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
    """Rebuild the curves marked since the last flush whose inputs changed, reading each mesh
    once (in the worker thread outside background mode). Curves on a mesh in Edit Mode wait:
    leaving Edit Mode marks them again."""
    asynchronous = in_worker(asynchronous)
    marked = set(_pending)
    _pending.clear()
    by_mesh = {}
    for obj in bpy.data.objects:
        if key(obj) in marked and is_live(obj) and not mesh_gone(obj):
            by_mesh.setdefault(obj.manifold_bezier.mesh, []).append(obj)
    depsgraph = depsgraph or bpy.context.evaluated_depsgraph_get()
    for mesh_obj, objects in by_mesh.items():
        if mesh_obj.mode == 'EDIT' and mesh_obj.type == 'MESH':
            continue
        try:
            geometry = read_geometry(mesh_obj, depsgraph)
        except manifolds.ManifoldError as error:
            for obj in objects:
                _failed(obj, error)
            continue
        for obj in objects:
            settings = obj.manifold_bezier
            if settings.built_from == geometry.fingerprint and not settings.status:
                continue                          # built on this very geometry already
            if asynchronous:
                rebuild_later(obj, depsgraph, asynchronous=True, geometry=geometry)
            elif not rebuild(obj, depsgraph, geometry):
                surfaces.rebuild_along(obj, bpy.data.objects)


def unregister():
    WORKER.close()
    for timer in (apply_finished, _flush_when_quiet):
        if bpy.app.timers.is_registered(timer):
            bpy.app.timers.unregister(timer)
