"""Operators whose engine work may take long: from the menus and buttons (invoke) it runs in the
worker thread, with progress in the status bar and Esc to cancel, and the operator finishes (one
undo step) when the result is kept; from the redo panel, scripts and background mode (execute) at
once, with Blender's progress cursor."""

from itertools import count

import bpy

from .. import manifolds
from . import live
from .live import WORKER

_jobs = count(1)


class InWorker:
    """A mix-in for an operator with `_prepare(context) → work(progress) → job(should_stop)` (the
    engine work, no bpy in the job), `_make(context, result) → {'FINISHED'} or a failure`,
    `_failed(context, message)` and `_doing()` (the status bar's words while it runs)."""

    def execute(self, context):
        window_manager = context.window_manager
        window_manager.progress_begin(0, 1000)
        try:
            work = self._prepare(context)
            with WORKER.engine():
                result = work(lambda fraction: window_manager.progress_update(int(1000 * fraction)))(lambda: False)
        except manifolds.ManifoldError as error:
            return self._failed(context, str(error))
        finally:
            window_manager.progress_end()
        return self._make(context, result)

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            work = self._prepare(context)
        except manifolds.ManifoldError as error:
            return self._failed(context, str(error))
        self.job = (self.bl_idname, next(_jobs))
        live.submit(self.job, work(live.reporter(self.job)))
        self.timer = context.window_manager.event_timer_add(0.1, window=context.window)
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if event.type == 'ESC' and event.value == 'PRESS':
            WORKER.supersede(self.job)
            self._end(context)
            return self._failed(context, "cancelled: nothing changed")
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}                       # the view still navigates meanwhile
        live.apply_finished()
        result = live.made.pop(self.job, None)
        if result is None:
            if not WORKER.pending(self.job):             # dropped (an undo, a file loaded)
                self._end(context)
                return {'CANCELLED'}
            context.workspace.status_text_set(
                f"{self._doing()}: {live.PROGRESS.get(self.job, 0.0):.0%} · Esc cancels")
            return {'RUNNING_MODAL'}
        self._end(context)
        if isinstance(result, Exception):
            return self._failed(context, str(result) if isinstance(result, manifolds.ManifoldError) else repr(result))
        return self._make(context, result)

    def _end(self, context):
        context.window_manager.event_timer_remove(self.timer)
        context.workspace.status_text_set(None)


def object_by_key(uid):
    """The object of a session uid (work keeps objects by identity, which survives renames), or None."""
    return next((obj for obj in bpy.data.objects if live.key(obj) == uid), None)
