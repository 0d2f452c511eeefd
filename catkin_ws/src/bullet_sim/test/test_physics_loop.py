"""PhysicsLoop: requests run in the physics thread, pause/step semantics and the on_pause hook."""
import threading

import pytest

from bullet_sim.exceptions import BulletSimError
from bullet_sim.physics_loop import PhysicsLoop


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
