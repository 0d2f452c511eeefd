"""The physics thread: steps a Simulator, runs requests from other threads between steps, and paces to real time.

pybullet is not thread-safe, so every call that touches the Simulator from a service or action thread goes through
:meth:`PhysicsLoop.call`, which queues it and waits until the physics thread has run it between two steps.
Pacing uses the wall clock only to sleep; it never feeds into the physics, so results do not depend on it.
"""
import collections
import threading
import time

from .exceptions import BulletSimError


class _Request:
    __slots__ = ("fn", "done", "result", "error")

    def __init__(self, fn):
        self.fn = fn
        self.done = threading.Event()
        self.result = None
        self.error = None


class PhysicsLoop:
    """Runs ``sim.step()`` in :meth:`run` (the physics thread) with ``on_step(sim)`` after every step.

    Args:
        sim: the Simulator.
        real_time_factor: sim seconds per wall second (1.0 real time; 0 as fast as possible).
        on_step: called after each step with the simulator (publish clock, sensors, ...); keep it cheap.
        paused: start paused.
        on_pause: called with the simulator when the loop pauses and after each ``step(n)`` request (e.g. to
            publish the final clock that a rate-limited on_step skipped).
    """

    def __init__(self, sim, real_time_factor=1.0, on_step=None, paused=False, on_pause=None):
        if not real_time_factor >= 0.0:
            raise ValueError(f"real_time_factor must be >= 0, got {real_time_factor}")
        self.sim = sim
        self.real_time_factor = float(real_time_factor)
        self.on_step = on_step
        self.on_pause = on_pause
        self._paused = bool(paused)
        self._queue = collections.deque()
        self._wake = threading.Condition()
        self._stop = False
        self._pace_ref = None
        self.thread_id = None

    # --- from any thread --------------------------------------------------------------------------------------
    def call(self, fn, timeout_s=10.0):
        """Run ``fn()`` in the physics thread between steps and return its result (or raise its exception)."""
        if threading.get_ident() == self.thread_id:
            return fn()
        req = _Request(fn)
        with self._wake:
            self._queue.append(req)
            self._wake.notify()
        if not req.done.wait(timeout_s):
            raise BulletSimError(f"the physics thread did not run the request within {timeout_s} s")
        if req.error is not None:
            raise req.error
        return req.result

    @property
    def paused(self):
        return self._paused

    def pause(self):
        self.call(lambda: self._set_paused(True))

    def unpause(self):
        self.call(lambda: self._set_paused(False))

    def step(self, n):
        """Advance a paused simulation by ``n`` steps; returns the sim time after them."""
        def run():
            if not self._paused:
                raise BulletSimError("step needs a paused simulation (call pause_physics first)")
            for _ in range(int(n)):
                self._step_once()
            if self.on_pause is not None:
                self.on_pause(self.sim)
            return self.sim.time_s
        return self.call(run, timeout_s=max(10.0, 1e-3 * n))

    def stop(self):
        with self._wake:
            self._stop = True
            self._wake.notify()

    # --- the physics thread -----------------------------------------------------------------------------------
    def _set_paused(self, paused):
        self._paused = paused
        self._pace_ref = None
        if paused and self.on_pause is not None:
            self.on_pause(self.sim)

    def _drain(self):
        while self._queue:
            req = self._queue.popleft()
            try:
                req.result = req.fn()
            except Exception as e:      # handed back to the caller's thread, which raises it there
                req.error = e
            req.done.set()

    def _step_once(self):
        self.sim.step()
        if self.on_step is not None:
            self.on_step(self.sim)

    def _pace(self):
        if self.real_time_factor <= 0.0:
            return
        now = time.monotonic()
        if self._pace_ref is None:
            self._pace_ref = (now, self.sim.time_s)
            return
        wall0, sim0 = self._pace_ref
        ahead_s = (self.sim.time_s - sim0) / self.real_time_factor - (now - wall0)
        if ahead_s > 0.002:
            with self._wake:
                self._wake.wait(ahead_s)  # a queued request wakes us early
        elif ahead_s < -0.5:              # far behind (slower than real time): do not try to catch up
            self._pace_ref = (now, self.sim.time_s)

    def run(self, should_stop=lambda: False):
        """The loop; returns when :meth:`stop` is called or ``should_stop()`` is true."""
        self.thread_id = threading.get_ident()
        self._pace_ref = None
        while not self._stop and not should_stop():
            if self._queue:
                self._drain()
            if self._paused:
                with self._wake:
                    if not self._queue and not self._stop:
                        self._wake.wait(0.1)
                continue
            self._step_once()
            self._pace()
        self._drain()
