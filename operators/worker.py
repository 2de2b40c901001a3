"""Engine work off Blender's main thread, so that the viewport stays responsive while a curve on a
heavy sculpt updates.

One thread runs jobs, the newest per key (a curve), and hands their results back through a queue
for the main thread to apply: the pattern of bpy.app.timers' documentation for work in another
thread. A job may hand back results before its last one (a generator: each value it yields comes
back as an `Early` result), so that a fast answer is seen while a better one is on its way. Jobs are pure engine work (numpy) and never touch bpy. The engine has one user at a time:
when the main thread needs it (an operator), the running job stops at its next geodesic and runs
again afterwards.
"""

import itertools
import queue
import threading
import types
from contextlib import contextmanager

from ..manifolds import Interrupted


class Early:
    """A result handed back before a job's last one."""

    def __init__(self, value):
        self.value = value


class Worker:
    def __init__(self):
        self._engine = threading.RLock()      # re-entered by handlers the main thread runs
        self._state = threading.Condition()
        self._stop_running = threading.Event()
        self._waiting = {}              # key → (generation, work) not started yet
        self._latest = {}               # key → the generation whose result is wanted
        self._running = None            # key of the job under way
        self._main_waiting = 0          # main-thread users waiting for or holding the engine
        self._closing = False
        self._done = queue.Queue()
        self._generations = itertools.count(1)
        self._thread = None
        self.interruptions = 0

    def submit(self, key, work):
        """Run `work(should_stop)` in the worker thread, in place of any job of this key not
        started yet (one under way is stopped: its inputs are stale). `should_stop` is a function
        to hand to the engine (MeshSurface.should_stop). A generator's yielded values come back
        as Early results, its return value as the result."""
        with self._state:
            generation = next(self._generations)
            self._latest[key] = generation
            self._waiting[key] = (generation, work)
            if self._running == key:
                self._stop_running.set()
            self._closing = False
            self._state.notify_all()
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._run, name="Manifold Bézier engine", daemon=True)
                self._thread.start()

    def supersede(self, key=None):
        """Drop the pending work of `key` (of every key when None): its result is not handed back."""
        with self._state:
            for name in (list(self._latest) if key is None else [key]):
                self._latest[name] = next(self._generations)
                self._waiting.pop(name, None)
                if self._running == name:
                    self._stop_running.set()

    def pending(self, key):
        """Whether work for `key` is waiting or under way."""
        with self._state:
            return key in self._waiting or self._running == key

    def busy(self):
        with self._state:
            return bool(self._waiting) or self._running is not None or not self._done.empty()

    @contextmanager
    def engine(self):
        """Hold the engine on the main thread: a job under way stops at its next geodesic and
        runs again once the main thread is done."""
        with self._state:
            self._main_waiting += 1
            self._stop_running.set()
        try:
            with self._engine:
                yield
        finally:
            with self._state:
                self._main_waiting -= 1
                self._state.notify_all()

    def finished(self):
        """[(key, result or the exception it raised, or an Early result)] of the jobs done or
        advanced since the last call whose result is still wanted, in the order they came."""
        results = []
        while True:
            try:
                key, generation, result = self._done.get_nowait()
            except queue.Empty:
                return results
            with self._state:
                wanted = self._latest.get(key) == generation
            if wanted:
                results.append((key, result))

    def wait(self, timeout=None):
        """Block until no job is waiting or under way (for tests and shutdown); whether it is so."""
        with self._state:
            return self._state.wait_for(lambda: not self._waiting and self._running is None, timeout)

    def close(self, timeout=5.0):
        """Stop the thread (unregistering): pending work is dropped, a job under way is stopped."""
        self.supersede()
        with self._state:
            self._closing = True
            self._state.notify_all()
        thread = self._thread
        if thread is not None:
            thread.join(timeout)
        self._thread = None

    def _next_job(self):
        with self._state:
            self._state.wait_for(lambda: self._closing or (self._waiting and not self._main_waiting))
            if self._closing:
                return None
            key = next(iter(self._waiting))
            generation, work = self._waiting.pop(key)
            self._running = key
            self._stop_running.clear()
            return key, generation, work

    def _drain(self, key, generation, steps):
        """Run a generator job to its end, handing back each value it yields; its return value."""
        while True:
            try:
                value = next(steps)
            except StopIteration as stop:
                return stop.value
            self._done.put((key, generation, Early(value)))

    def _run(self):
        while (job := self._next_job()) is not None:
            key, generation, work = job
            try:
                with self._engine:
                    result = work(self._stop_running.is_set)
                    if isinstance(result, types.GeneratorType):
                        result = self._drain(key, generation, result)
            except Interrupted:
                with self._state:
                    self.interruptions += 1
                    if self._latest.get(key) == generation and key not in self._waiting:
                        self._waiting[key] = (generation, work)      # stopped for the main thread
                    self._running = None
                    self._state.notify_all()
                continue
            except Exception as error:     # handed back: the main thread reports it
                result = error
            with self._state:
                self._done.put((key, generation, result))
                self._running = None
                self._state.notify_all()
