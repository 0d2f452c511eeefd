"""PhysicsLoop: requests run in the physics thread, pause/step semantics and the on_pause hook, the step limit,
stepping in chunks (requests served and shutdown noticed in the middle of a long step) and bounded waits."""
import resource
import threading
import time

import pytest

from bullet_sim.exceptions import BulletSimError
from bullet_sim.physics_loop import MAX_STEPS_PER_CALL, STEP_CHUNK, PhysicsLoop


class _CountingSim:
    dt_s = 0.001

    def __init__(self):
        self.steps = 0

    def step(self):
        self.steps += 1

    @property
    def time_s(self):
        return self.steps * self.dt_s


@pytest.fixture
def running_loop():
    sim = _CountingSim()
    paused_at = []
    loop = PhysicsLoop(sim, real_time_factor=0.0, paused=True, on_pause=lambda s: paused_at.append(s.steps))
    thread = threading.Thread(target=loop.run, daemon=True)
    thread.start()
    yield loop, sim, paused_at
    loop.stop()
    thread.join(5.0)


def test_step_advances_exactly_n_and_reports_the_final_time(running_loop):
    loop, sim, paused_at = running_loop
    assert loop.step(25) == pytest.approx(0.025)
    assert sim.steps == 25
    assert paused_at == [25]                # the hook sees the final state (e.g. to publish the last clock)


def test_step_needs_a_paused_loop_and_pause_calls_the_hook(running_loop):
    loop, sim, paused_at = running_loop
    loop.unpause()
    with pytest.raises(BulletSimError, match="paused"):
        loop.step(3)
    loop.pause()
    n = sim.steps
    assert paused_at[-1] == n and n > 0
    assert loop.call(lambda: sim.steps) == n    # paused: no more steps


def test_requests_run_in_the_physics_thread_and_errors_come_back(running_loop):
    loop, _, _ = running_loop
    assert loop.call(threading.get_ident) == loop.thread_id != threading.get_ident()
    with pytest.raises(ZeroDivisionError):
        loop.call(lambda: 1 / 0)


@pytest.mark.parametrize("steps", [2 ** 32 - 1, MAX_STEPS_PER_CALL + 1, -1, 2.5, "10"])
def test_a_step_beyond_the_limit_is_refused_before_anything_runs(running_loop, steps):
    loop, sim, paused_at = running_loop
    cpu0 = resource.getrusage(resource.RUSAGE_SELF).ru_utime
    with pytest.raises(BulletSimError, match=r"max_steps_per_call|integer") as info:
        loop.step(steps)
    assert sim.steps == 0 and paused_at == []
    if steps == 2 ** 32 - 1:
        assert f"[0, {MAX_STEPS_PER_CALL}]" in str(info.value)
        assert resource.getrusage(resource.RUSAGE_SELF).ru_utime - cpu0 < 1.0     # refused, not run (ms expected)
    assert loop.step(3) == pytest.approx(0.003)        # and the loop still steps normally
    assert loop.step(0) == pytest.approx(0.003) and sim.steps == 3


def test_the_limit_is_a_parameter():
    loop = PhysicsLoop(_CountingSim(), real_time_factor=0.0, paused=True, max_steps_per_call=10)
    with pytest.raises(BulletSimError, match=r"\[0, 10\]"):
        loop.step(11)
    with pytest.raises(ValueError, match="max_steps_per_call"):
        PhysicsLoop(_CountingSim(), max_steps_per_call=0)


class _SlowSim(_CountingSim):
    """Each step takes wall time (sleeps release the GIL), so that a long step is observably in progress."""

    def step(self):
        time.sleep(0.0005)
        super().step()


@pytest.fixture
def slow_loop():
    sim = _SlowSim()
    stop = threading.Event()
    loop = PhysicsLoop(sim, real_time_factor=0.0, paused=True)
    thread = threading.Thread(target=loop.run, kwargs=dict(should_stop=stop.is_set), daemon=True)
    thread.start()
    yield loop, sim, stop, thread
    loop.stop()
    thread.join(10.0)


def _wait_for(condition, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, "condition not met within the (generous) timeout"
        time.sleep(0.01)


def _start_long_step(loop, sim):
    """A thread running the longest allowed step, started and seen stepping; (thread, the errors it raised)."""
    errors = []

    def step():
        try:
            loop.step(MAX_STEPS_PER_CALL)
        except BulletSimError as e:
            errors.append(str(e))
    stepper = threading.Thread(target=step, daemon=True)
    stepper.start()
    _wait_for(lambda: sim.steps > 0)
    return stepper, errors


def test_requests_are_served_between_the_chunks_of_a_long_step(slow_loop):
    loop, sim, _, _ = slow_loop
    stepper, errors = _start_long_step(loop, sim)
    seen = loop.call(lambda: sim.steps)            # answered while the step is in progress, between two chunks
    assert 0 < seen < MAX_STEPS_PER_CALL and seen % STEP_CHUNK == 0
    with pytest.raises(BulletSimError, match="in progress"):
        loop.step(1)                               # one step request at a time
    loop.stop()
    stepper.join(30.0)
    assert not stepper.is_alive() and "stopped after" in errors[0]


def test_shutdown_in_the_middle_of_a_long_step_fails_the_step_and_later_requests(slow_loop):
    loop, sim, stop, thread = slow_loop
    stepper, errors = _start_long_step(loop, sim)
    stop.set()                                     # as rospy.is_shutdown() turning true on SIGTERM
    thread.join(30.0)
    stepper.join(30.0)
    assert not thread.is_alive() and not stepper.is_alive()
    assert sim.steps < MAX_STEPS_PER_CALL
    assert errors and "stopped after" in errors[0] and f"of {MAX_STEPS_PER_CALL} steps" in errors[0]
    cpu0 = resource.getrusage(resource.RUSAGE_SELF).ru_utime
    with pytest.raises(BulletSimError, match="stopped"):
        loop.call(lambda: None, timeout_s=1000.0)   # refused at once, not after its timeout
    with pytest.raises(BulletSimError, match="stopped"):
        loop.step(1)
    assert resource.getrusage(resource.RUSAGE_SELF).ru_utime - cpu0 < 1.0


def test_unpausing_in_the_middle_of_a_step_ends_it_with_an_error(slow_loop):
    loop, sim, _, _ = slow_loop
    stepper, errors = _start_long_step(loop, sim)
    loop.unpause()
    stepper.join(30.0)
    assert errors and "unpaused after" in errors[0]


def test_shutdown_is_noticed_while_pacing_a_very_slow_real_time_factor():
    """At real_time_factor 1e-6 one 1 ms step is paced to 1000 s of wall time: the wait must not hide shutdown."""
    sim = _CountingSim()
    stop = threading.Event()
    loop = PhysicsLoop(sim, real_time_factor=1e-6)
    thread = threading.Thread(target=loop.run, kwargs=dict(should_stop=stop.is_set), daemon=True)
    thread.start()
    _wait_for(lambda: sim.steps >= 2)          # the first step sets the reference, the second waits
    assert loop.call(lambda: sim.steps) >= 2   # a request is still served while pacing
    stop.set()
    thread.join(30.0)                          # a bound on waiting, not a measurement (a slice is 0.1 s)
    assert not thread.is_alive() and sim.steps < 10


def test_a_paused_loop_calls_on_idle_with_the_time_standing_still_and_not_while_running():
    """The hook behind /clock while paused: called again and again while paused and idle, sim time unchanged; a
    step request moves the time it sees; unpaused, the loop steps and never calls it. Only counts are asserted
    (wall-time limits are timeouts)."""
    sim = _CountingSim()
    seen, lock = [], threading.Lock()

    def on_idle(s):
        with lock:
            seen.append(s.steps)
    loop = PhysicsLoop(sim, real_time_factor=0.0, paused=True, on_idle=on_idle, idle_period_s=0.01)
    thread = threading.Thread(target=loop.run, daemon=True)
    thread.start()

    def wait_for(n):
        end = time.monotonic() + 10.0
        while len(seen) < n:
            assert time.monotonic() < end, f"on_idle called {len(seen)} times, not {n}"
            time.sleep(0.01)
    try:
        wait_for(3)
        with lock:
            assert set(seen) == {0}
        loop.step(7)
        n = len(seen)
        wait_for(n + 3)
        with lock:
            assert seen[-1] == 7 and set(seen[n:]) == {7}
        loop.unpause()
        with lock:
            n = len(seen)
        time.sleep(0.05)
        assert loop.call(lambda: sim.steps) > 7
        with lock:
            assert len(seen) <= n + 1              # at most one call that was under way as it unpaused
    finally:
        loop.stop()
        thread.join(5.0)
    with pytest.raises(ValueError, match="idle_period_s"):
        PhysicsLoop(_CountingSim(), idle_period_s=0.0)


def test_a_request_the_loop_never_runs_times_out_after_its_own_timeout():
    loop = PhysicsLoop(_CountingSim(), real_time_factor=0.0, paused=True)    # no physics thread
    with pytest.raises(BulletSimError, match="within 0.2 s"):
        loop.call(lambda: None, timeout_s=0.2)


def test_every_standard_controller_declares_a_ros_interface():
    """ros_bridge attaches what each controller declares (no list of controller types in the simulator)."""
    from rovi_control import ros_interface_factory
    from bullet_sim import load_workcell
    sim = load_workcell(world=False)
    try:
        factories = {name: ros_interface_factory(sim.controller(name)) for name in sim.controller_manager.names}
    finally:
        sim.close()
    assert factories and all(callable(f) for f in factories.values())
    assert {f.__module__ for f in factories.values()} == {"rovi_control.ros_interface", "ur5_controllers.ros_interface",
                                                           "wsg50.ros_interface"}
