"""The WSG50's width mode in pybullet: the jaws move to a gap, stall on the milk carton with the max force and report
it (the controller's own unit tests use a fake gripper; this checks the same against the simulated contacts)."""
import numpy as np
import pytest

from bullet_sim import GRIPPER_CONTROLLER, load_workcell
from ros_utils import transforms as tf

CARTON_M = 0.071                                    # the milk carton's width between the pads
OBJ_T_TCP = tf.make_transform((0.0, 0.0, 0.10), R=np.diag([-1.0, 1.0, -1.0]))   # test_grasp's grasp, carton upright


@pytest.fixture(scope="module")
def sim():
    s = load_workcell(physics={"obstacles": False})
    yield s
    s.close()


def run(sim, gripper, command_id, timeout_s=5.0):
    """Step until the command is reached or stalled (sim time bounded); returns its status."""
    t_end = sim.time_s + timeout_s
    while sim.time_s < t_end:
        sim.step(5)
        s = gripper.status()
        if s.command_id == command_id and (s.reached or s.stalled):
            return s
    raise AssertionError(f"command {command_id} neither reached nor stalled within {timeout_s} s: {gripper.status()}")


def test_width_mode_moves_stalls_on_the_carton_and_reopens(sim):
    gripper = sim.controller(GRIPPER_CONTROLLER)
    s = run(sim, gripper, gripper.command_width(0.050, 0.1))             # nothing between the jaws yet
    assert s.reached and s.gap_m == pytest.approx(0.050, abs=1e-3)
    s = run(sim, gripper, gripper.command_width(0.100, 0.1))
    assert s.reached
    world_T_tcp = sim.get_link_state("ur5", "tcp")[0]
    sim.spawn_model("milk1", "milk", world_T_tcp @ tf.invert(OBJ_T_TCP), static=True)
    s = run(sim, gripper, gripper.grasp_part(CARTON_M + 0.004, 0.1, 10.0))
    assert s.stalled and not s.reached
    assert s.gap_m == pytest.approx(CARTON_M, abs=1e-3) and s.effort_n == pytest.approx(-10.0)
    sim.step(200)
    assert gripper.status().stalled and gripper.status().effort_n == pytest.approx(-10.0)   # it keeps squeezing
    s = run(sim, gripper, gripper.command_width(0.030, 0.1, 5.0))        # a move into the carton stalls too
    assert s.stalled and s.effort_n == pytest.approx(-5.0)
    s = run(sim, gripper, gripper.command_width(0.102, 0.42))
    assert s.reached and s.gap_m == pytest.approx(0.102, abs=1e-3)
