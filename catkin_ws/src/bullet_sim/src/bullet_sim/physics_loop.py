"""The physics thread: steps a Simulator, runs requests from other threads between steps, and paces to real time.

pybullet is not thread-safe, so every call that touches the Simulator from a service or action thread goes through
:meth:`PhysicsLoop.call`, which queues it and waits until the physics thread has run it between two steps.
Pacing uses the wall clock only to sleep; it never feeds into the physics, so results do not depend on it.

No request can hold the physics thread for long: a ``step(n)`` request is bounded (``max_steps_per_call``) and runs
in chunks of ``STEP_CHUNK`` steps, between which the loop serves other requests and checks ``should_stop``, so the
node stays responsive to its services and to shutdown in the middle of a long step. A caller waits a bounded time
that does not grow with its request: ``call`` at most ``timeout_s``, ``step`` as long as the steps make progress.
"""
import collections
import threading
import time

from .exceptions import BulletSimError

MAX_STEPS_PER_CALL = 100_000      # 100 s of sim time at the default 1 kHz: one ~step request's upper bound
STEP_CHUNK = 100                  # steps of a step request between two looks at the queue and should_stop
STALL_TIMEOUT_S = 10.0            # a step request whose steps make no progress for this long fails
_WAIT_SLICE_S = 0.1               # callers look at whether the loop has stopped this often


class _Request:
    __slots__ = ("fn", "done", "result", "error")

    def __init__(self, fn):
        self.fn = fn
        self.done = threading.Event()
        self.result = None
        self.error = None


class _StepJob:
    """A step request in progress: ``n`` steps, ``done_steps`` of them run so far (by the physics thread)."""
    __slots__ = ("n", "done_steps", "done", "result", "error")

    def __init__(self, n):
        self.n = n
        self.done_steps = 0
        self.done = threading.Event()
        self.result = None
        self.error = None

    def finish(self, result=None, error=None):
        self.result, self.error = result, error
        self.done.set()


def check_steps(n, max_steps):
    """``n`` as an int in [0, max_steps]; raises BulletSimError naming the limit otherwise."""
    try:
        steps = int(n)
    except (TypeError, ValueError):
        raise BulletSimError(f"step: steps must be an integer, got {n!r}") from None
    if steps != n or not 0 <= steps <= max_steps:
        raise BulletSimError(f"step: steps {n!r} is outside [0, {max_steps}] (max_steps_per_call: the most steps "
                             f"one request may run; split a longer advance into several requests)")
    return steps


class PhysicsLoop:
    """Runs ``sim.step()`` in :meth:`run` (the physics thread) with ``on_step(sim)`` after every step.

    Args:
        sim: the Simulator.
        real_time_factor: sim seconds per wall second (1.0 real time; 0 as fast as possible).
        on_step: called after each step with the simulator (publish clock, sensors, ...); keep it cheap.
        paused: start paused.
        on_pause: called with the simulator when the loop pauses and after each ``step(n)`` request (e.g. to
            publish the final clock that a rate-limited on_step skipped).
        max_steps_per_call: the most steps one ``step(n)`` request may run (larger ones are refused).
        on_idle: called with the simulator while the loop is paused and idle, every ``idle_period_s`` of wall
            time (sim time stands still: e.g. to keep publishing /clock, as Gazebo does while paused).
        idle_period_s: the wall time between two on_idle calls (> 0).
    """

    def __init__(self, sim, real_time_factor=1.0, on_step=None, paused=False, on_pause=None,
                 max_steps_per_call=MAX_STEPS_PER_CALL, on_idle=None, idle_period_s=_WAIT_SLICE_S):
        if not real_time_factor >= 0.0:
            raise ValueError(f"real_time_factor must be >= 0, got {real_time_factor}")
        if not (isinstance(max_steps_per_call, int) and 1 <= max_steps_per_call <= 10 * MAX_STEPS_PER_CALL):
            raise ValueError(f"max_steps_per_call must be an integer in [1, {10 * MAX_STEPS_PER_CALL}], "
                             f"got {max_steps_per_call!r}")
        if not idle_period_s > 0.0:
            raise ValueError(f"idle_period_s must be > 0, got {idle_period_s}")
        self.max_steps_per_call = max_steps_per_call
        self.on_idle = on_idle
        self.idle_period_s = float(idle_period_s)
        self._next_idle_s = 0.0
        self.sim = sim
        self.real_time_factor = float(real_time_factor)
        self.on_step = on_step
        self.on_pause = on_pause
        self._paused = bool(paused)
        self._queue = collections.deque()
        self._wake = threading.Condition()
        self._stop = False
        self._stopped = False      # run has returned: requests are refused
        self._step_job = None      # the step request in progress (physics thread only)
        self._pace_ref = None
        self.thread_id = None

    # --- from any thread --------------------------------------------------------------------------------------
    def call(self, fn, timeout_s=10.0):
        """Run ``fn()`` in the physics thread between steps and return its result (or raise its exception).

        Raises BulletSimError if the physics thread has not run it within ``timeout_s`` or has stopped."""
        if threading.get_ident() == self.thread_id:
            return fn()
        req = _Request(fn)
        with self._wake:
            if self._stopped:
                raise BulletSimError("the physics loop has stopped (the node is shutting down)")
            self._queue.append(req)
            self._wake.notify()
        deadline = time.monotonic() + timeout_s
        while not req.done.wait(min(_WAIT_SLICE_S, max(0.0, deadline - time.monotonic()))):
            if self._stopped and not req.done.is_set():
                raise BulletSimError("the physics loop stopped before it ran the request (the node is shutting down)")
            if time.monotonic() >= deadline:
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
        """Advance a paused simulation by ``n`` steps (0 <= n <= ``max_steps_per_call``); returns the sim time
        after them. The steps run in chunks between other requests; the caller waits while they make progress
        (``STALL_TIMEOUT_S`` without a step is an error), and gets an error if the loop stops or is unpaused
        before they are done."""
        steps = check_steps(n, self.max_steps_per_call)
        job = _StepJob(steps)
        if threading.get_ident() == self.thread_id:      # a request of the physics thread itself: run it here
            self._start_step(job)
            while self._step_job is job:
                self._run_step_chunk()
        else:
            self.call(lambda: self._start_step(job))
            last, deadline = -1, time.monotonic() + STALL_TIMEOUT_S
            while not job.done.wait(_WAIT_SLICE_S):
                if self._stopped and not job.done.is_set():
                    raise BulletSimError(f"step: the physics loop stopped after {job.done_steps} of {steps} steps")
                if job.done_steps != last:
                    last, deadline = job.done_steps, time.monotonic() + STALL_TIMEOUT_S
                elif time.monotonic() > deadline:
                    raise BulletSimError(f"step: no progress for {STALL_TIMEOUT_S} s after {last} of {steps} steps")
        if job.error is not None:
            raise job.error
        return job.result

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

    def _start_step(self, job):
        if not self._paused:
            raise BulletSimError("step needs a paused simulation (call pause_physics first)")
        if self._step_job is not None:
            raise BulletSimError(f"step: a step of {self._step_job.n} steps is in progress "
                                 f"({self._step_job.done_steps} done)")
        self._step_job = job
        if job.n == 0:
            self._run_step_chunk()

    def _run_step_chunk(self):
        job = self._step_job
        if not self._paused:
            self._step_job = None
            job.finish(error=BulletSimError(f"step: the simulation was unpaused after {job.done_steps} of {job.n} "
                                            f"steps"))
            return
        for _ in range(min(STEP_CHUNK, job.n - job.done_steps)):
            self._step_once()
            job.done_steps += 1
        if job.done_steps >= job.n:
            self._step_job = None
            if self.on_pause is not None:
                self.on_pause(self.sim)
            job.finish(result=self.sim.time_s)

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

    def _pace(self, should_stop):
        if self.real_time_factor <= 0.0:
            return
        now = time.monotonic()
        if self._pace_ref is None:
            self._pace_ref = (now, self.sim.time_s)
            return
        wall0, sim0 = self._pace_ref
        ahead_s = (self.sim.time_s - sim0) / self.real_time_factor - (now - wall0)
        # wait in slices: a queued request (notify) ends the wait early, and shutdown is noticed within a slice even
        # when one step is long in wall time (a tiny real_time_factor)
        while ahead_s > 0.002 and not self._queue and not self._stop and not should_stop():
            with self._wake:
                self._wake.wait(min(ahead_s, _WAIT_SLICE_S))
            ahead_s = (self.sim.time_s - sim0) / self.real_time_factor - (time.monotonic() - wall0)
        if ahead_s < -0.5:                # far behind (slower than real time): do not try to catch up
            self._pace_ref = (time.monotonic(), self.sim.time_s)

    def _idle(self):
        """Paused with nothing to do: on_idle when it is due, else wait for a request (or the next due time)."""
        now = time.monotonic()
        if self.on_idle is not None and now >= self._next_idle_s:
            self._next_idle_s = now + self.idle_period_s
            self.on_idle(self.sim)
        wait_s = _WAIT_SLICE_S if self.on_idle is None else min(_WAIT_SLICE_S, max(0.0, self._next_idle_s - now))
        with self._wake:
            if not self._queue and not self._stop:
                self._wake.wait(wait_s)

    def run(self, should_stop=lambda: False):
        """The loop; returns when :meth:`stop` is called or ``should_stop()`` is true (checked between steps and
        between the chunks of a step request). Requests still queued then, and a step request in progress, fail
        with BulletSimError: after a shutdown nothing more touches the Simulator."""
        self.thread_id = threading.get_ident()
        self._pace_ref = None
        try:
            while not self._stop and not should_stop():
                if self._queue:
                    self._drain()
                if self._step_job is not None:
                    self._run_step_chunk()
                    continue
                if self._paused:
                    self._idle()
                    continue
                self._step_once()
                self._pace(should_stop)
        finally:
            self._shut()

    def _shut(self):
        with self._wake:
            self._stopped = True
            left, self._queue = list(self._queue), collections.deque()
        for req in left:
            req.error = BulletSimError("the physics loop stopped before it ran the request (shutting down)")
            req.done.set()
        job, self._step_job = self._step_job, None
        if job is not None:
            job.finish(error=BulletSimError(f"step: the physics loop stopped after {job.done_steps} of {job.n} steps"))
