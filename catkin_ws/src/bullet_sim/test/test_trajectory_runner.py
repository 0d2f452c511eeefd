"""TrajectoryRunner: tracking, effort ratio, saturation and contacts of one executed joint trajectory."""
import numpy as np
import pytest

from bullet_sim import ARM_CONTROLLER, TimedContact, TrajectoryRunner, load_workcell
from ros_utils import transforms as tf

HOME = np.array([1.57, -1.57, 1.57, 1.57, 1.57, 0.0])


def quintic_move(dq, duration_s, dt_s=0.001):
    """A rest-to-rest quintic from HOME by ``dq`` sampled every ``dt_s`` (as a planner's 1 kHz trajectory)."""
    t = np.arange(0.0, duration_s + 0.5 * dt_s, dt_s)
    s = t / duration_s
    p, v = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5, (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / duration_s
    a = (60 * s - 180 * s ** 2 + 120 * s ** 3) / duration_s ** 2
    dq = np.asarray(dq, dtype=float)
    return t, HOME + np.outer(p, dq), np.outer(v, dq), np.outer(a, dq)


@pytest.fixture(scope="module")
def sim():
    s = load_workcell()
    yield s
    s.close()


def test_free_motion_tracks_without_contacts(sim):
    sim.reset_world()
    runner = TrajectoryRunner(sim)
    t, q, qd, qdd = quintic_move([0.4, 0.0, 0.0, 0.0, 0.0, 0.3], 1.5)
    r = runner.run(t, q, qd, qdd, watch_models=("table",))
    assert r.success and r.error_code == 0 and r.message == ""
    assert 1.5 <= r.duration_s <= 1.5 + 0.5
    assert 0.0 < r.max_tracking_error_rad < 0.01
    assert 0.0 < r.max_effort_ratio < 1.0 and r.saturated_cycles == 0
    assert r.contacts == [] and r.contact_steps == {"table": 0} and r.max_penetration_m == {"table": 0.0}
    assert r.contact_links == {}
    np.testing.assert_allclose(sim.hardware.position[:6], q[-1], atol=0.01)


def test_effort_ratio_reaches_one_when_saturated(sim):
    sim.reset_world()
    t, q, qd, qdd = quintic_move([0.0, 0.4, 0.0, 0.0, 0.0, 0.0], 0.25)
    r = TrajectoryRunner(sim).run(t, q, qd, qdd)
    assert r.saturated_cycles > 0
    assert r.max_effort_ratio == pytest.approx(1.0)


def test_contacts_found_when_driven_into_an_obstacle(sim):
    sim.reset_world()
    t, q, qd, qdd = quintic_move([0.5, 0.0, 0.0, 0.0, 0.0, 0.0], 1.5)
    sim.set_joint_positions(dict(zip(sim.controller(ARM_CONTROLLER).joint_names, q[-1])))
    world_T_tcp = sim.get_link_state("ur5", "tcp")[0]
    sim.reset_world()
    # a milk carton standing (static) where the gripper ends, so the jaws sweep into it
    sim.spawn_model("wall", "milk", tf.make_transform(world_T_tcp[:3, 3] - (0.0, 0.0, 0.1)), static=True)
    try:
        calls = []
        r = TrajectoryRunner(sim, check_every_steps=10).run(t, q, qd, qdd, watch_models=("wall", "table"),
                                                           on_steps=calls.append)
        assert r.contact_steps["wall"] > 0 and r.contact_steps["table"] == 0
        assert r.max_penetration_m["wall"] >= 0.0 and set(r.contact_links) == {"wall"}
        assert r.contact_links["wall"] and all(link in sim.link_names("ur5") for link in r.contact_links["wall"])
        assert all(isinstance(c, TimedContact) and c.model_a == "ur5" and c.model_b == "wall" for c in r.contacts)
        times = [c.t_s for c in r.contacts]
        assert times == sorted(times)
        assert set(calls) <= {1, 10} and sum(calls) == round(r.duration_s / sim.dt_s)
    finally:
        sim.delete_model("wall")
        sim.reset_world()


def test_resample_false_sends_the_samples_as_given(sim):
    sim.reset_world()
    t, q, qd, qdd = quintic_move([0.2, 0.0, 0.0, 0.0, 0.0, 0.0], 1.0, dt_s=0.01)
    r = TrajectoryRunner(sim).run(t[1:], q[1:], qd[1:], qdd[1:], resample=False, goal_tolerance_rad=0.005)
    assert r.success
    with pytest.raises(ValueError):
        TrajectoryRunner(sim, check_every_steps=0)
    with pytest.raises(ValueError):
        TrajectoryRunner(sim).run(t, q, qd, watch_models=("nobody",))
