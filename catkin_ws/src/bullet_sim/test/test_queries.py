"""The Simulator's queries and state API (contacts, closest points, AABBs, kinematic joints, friction anchors,
snapshots): what other packages use instead of pybullet."""
import numpy as np
import pytest

from bullet_sim import ARM_CONTROLLER, BulletSimError, ContactPoint, ModelError, load_workcell
from ros_utils import transforms as tf

HOME = np.array([1.57, -1.57, 1.57, 1.57, 1.57, 0.0])
ARM_JOINTS = [f"joint{i}" for i in range(1, 7)]


@pytest.fixture(scope="module")
def sim():
    s = load_workcell(physics={"obstacles": True})
    yield s
    s.close()


def test_contacts_of_a_resting_object(sim):
    sim.spawn_model("milk1", "milk", tf.make_transform((0.3, 1.0, 0.77)))
    try:
        sim.step(400)                                   # falls 2 cm onto the pick pad and rests
        points = sim.contacts("milk1", "table")
        assert points and all(isinstance(p, ContactPoint) for p in points)
        for p in points:
            assert (p.model_a, p.model_b, p.link_b) == ("milk1", "table", "table_link")
            assert p.distance_m <= 0.0 and p.normal_force_n > 0.0
            assert p.position_world.shape == (3,) and p.position_world[2] == pytest.approx(0.75, abs=2e-3)
        assert sum(p.normal_force_n for p in points) == pytest.approx(1.011 * 9.80665, rel=0.05)
        any_other = sim.contacts("milk1")
        assert {p.model_b for p in any_other} == {"table"}
        # the other side sees the same points with the roles swapped
        swapped = sim.contacts("table", "milk1")
        assert len(swapped) == len(points) and all(p.model_a == "table" and p.model_b == "milk1" for p in swapped)
        assert sim.contacts("ur5", "milk1") == []
    finally:
        sim.delete_model("milk1")


def test_closest_points_and_aabb(sim):
    points = sim.closest_points("ur5", "table", 0.10)
    assert points and all(p.distance_m <= 0.10 for p in points)
    # the robot's base link stands on the table: reported like any other, named by its URDF link
    base = sim.root_link("ur5")
    assert base == "world" and any(p.link_a == base for p in points)
    assert all(p.link_a in sim.link_names("ur5") for p in points)
    assert all(p.normal_force_n == 0.0 for p in points)
    assert all(p.distance_m <= 0.0 for p in sim.closest_points("ur5", "table", 0.0))
    lo, hi = sim.aabb("table")
    assert lo.shape == hi.shape == (3,) and np.all(lo < hi)
    assert hi[2] == pytest.approx(0.75, abs=2e-3)
    for bad in (lambda: sim.closest_points("ur5", "table", -0.1), lambda: sim.closest_points("ur5", "table", np.nan),
                lambda: sim.closest_points("ur5", "nobody", 0.1), lambda: sim.aabb("nobody"),
                lambda: sim.contacts("nobody")):
        with pytest.raises(ValueError):
            bad()


def test_set_joint_positions_is_kinematic(sim):
    q = HOME + 0.1
    sim.set_joint_positions(dict(zip(ARM_JOINTS, q)))
    try:
        np.testing.assert_allclose(sim.hardware.position[:6], q, atol=1e-12)
        np.testing.assert_allclose(sim.hardware.velocity[:6], 0.0, atol=1e-12)
        tcp_moved = sim.get_link_state("ur5", "tcp")[0]
        with pytest.raises(BulletSimError):
            sim.set_joint_positions({"no_joint": 0.0})
        with pytest.raises(ValueError):
            sim.set_joint_positions({"joint1": "left"})
    finally:
        sim.reset_world()
    assert not np.allclose(sim.get_link_state("ur5", "tcp")[0], tcp_moved)


def test_friction_anchor_switching_is_tracked_and_restored(sim):
    sim.set_friction_anchors("ur5", False, links=["wsg50_tip_l", "wsg50_tip_r"])
    switched = sim.friction_anchor_overrides("ur5")
    assert len(switched) == 2 and not any(switched.values())      # the tips' carriers (the merged fingers)
    assert set(switched) <= set(sim.link_names("ur5"))
    sim.restore_contact_settings("ur5")
    assert sim.friction_anchor_overrides("ur5") == {}
    sim.restore_contact_settings("ur5")                 # nothing switched: a no-op
    with pytest.raises(ModelError):
        sim.set_friction_anchors("ur5", False, links=["no_link"])
    with pytest.raises(ModelError):
        sim.set_friction_anchors("nobody", False)


def _states(sim, names):
    return np.concatenate([sim.get_model_state(n)[0].ravel() for n in names] +
                          [sim.hardware.position, sim.hardware.velocity])


def test_save_and_restore_return_the_exact_state():
    sim = load_workcell(physics={"objects": True})
    try:
        names = sim.model_names()
        sim.set_model_state("milk", tf.make_transform((0.3, 1.05, 0.9)))    # falling
        sim.controller(ARM_CONTROLLER).command_setpoint(HOME + 0.2)
        sim.step(100)
        saved = _states(sim, names)
        state = sim.save_state()
        sim.step(300)
        later = _states(sim, names)
        assert not np.array_equal(later, saved)
        sim.restore_state(state)
        np.testing.assert_array_equal(_states(sim, names), saved)
        sim.step(10)
        sim.restore_state(state, restart_clock=True)         # sim time from 0 again (in-process campaigns)
        assert sim.time_s == 0.0 and sim.step_count == 0
        np.testing.assert_array_equal(_states(sim, names), saved)
        sim.remove_state(state)
        for bad in (lambda: sim.restore_state(state), lambda: sim.remove_state(state)):
            with pytest.raises(BulletSimError):
                bad()
    finally:
        sim.close()


def test_contact_points_are_frozen():
    p = ContactPoint("a", "l", "b", "m", -0.001, 2.0, np.zeros(3))
    with pytest.raises(AttributeError):
        p.distance_m = 0.0
