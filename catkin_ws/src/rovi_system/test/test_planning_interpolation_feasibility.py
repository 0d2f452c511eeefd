"""planning_interpolation: the waypoint frames against the original's logged waypoints, the kinematic scene used to
tell whether the spec's trajectories can be executed, the waypoints inside the crate, and the labelled
joint_move_to_orient variant (kinematically table-free for pick 1, still through the crate)."""
import dataclasses

import numpy as np
import pytest

from rovi_system.experiments import planning_interpolation as pi

ur5 = pytest.importorskip("ur5_dynamics", reason="ur5_dynamics is not built: no FK/IK for the home start")

# Spec §4.3: rows 1-6 of the original's waypoints.csv (b_T_ee translations, identity rotation), pick 1 (x = 0.40).
SPEC_ROWS_PICK1 = [(0.25, -0.1007, 0.46), (0.25, -0.1007, 0.26), (0.25, -0.0007, 0.06), (0.25, 0.0993, 0.06),
                   (0.0, 0.2493, 0.11), (0.0, 0.3493, 0.11)]


@pytest.fixture(scope="module")
def config():
    return dataclasses.replace(pi.load_config(), feasibility_stride=10)


@pytest.fixture(scope="module")
def scene(config):
    s = pi.load_scene(config.feasibility_obstacles)
    yield s
    s.sim.close()


def test_waypoints_are_the_originals_base_frame_flange_poses(config):
    W = pi.waypoints_base_T_ee(config, 1, pi.home_base_T_ee(config, ur5))
    np.testing.assert_allclose(W[1:, :3, 3], SPEC_ROWS_PICK1, atol=1e-9)
    np.testing.assert_allclose(W[1:, :3, :3], np.broadcast_to(np.eye(3), (6, 3, 3)), atol=1e-12)


def test_kinematic_scene_sees_the_table_but_not_the_base_standing_on_it(scene, config):
    home = np.asarray(config.home_q_rad)
    hits = pi.sweep(scene, np.array([0.0]), home[None])
    assert all(h["contact_samples"] == 0 for h in hits.values())
    down = home + np.array([0.0, 1.4, 0.0, 0.0, 0.0, 0.0])    # shoulder lift down: forearm onto the table
    hits = pi.sweep(scene, np.array([0.0, 1.0]), np.array([home, down]))
    assert hits["table"]["contact_samples"] == 1 and hits["table"]["first_contact_s"] == 1.0
    assert hits["table"]["min_distance_m"] < 0.0 and "world" not in hits["table"]["contact_links"]
    assert scene.sim.root_link(scene.sim.config.robot_name) not in hits["table"]["contact_links"]


def test_pre_fork_and_fork_put_flange_and_tcp_inside_the_crate(scene, config):
    W = pi.waypoints_base_T_ee(config, 1, pi.home_base_T_ee(config, ur5))
    inside = {(r["row"], r["frame"]) for r in pi.waypoint_obstacle_report(config, W, scene) if r["inside"] == "crate1"}
    assert inside == {(3, "flange"), (3, "tcp"), (4, "flange"), (4, "tcp")}


def test_joint_move_variant_is_table_free_for_pick1_but_not_obstacle_free(scene, config):
    import rovi_planner as rp

    W = pi.waypoints_base_T_ee(config, 1, pi.home_base_T_ee(config, ur5))
    summary, samples = pi.joint_move_variant(rp, config, ur5, scene, W, "lin")
    assert summary["chosen"] is not None and samples is not None
    chosen = summary["candidates"][summary["chosen"]]
    assert chosen["table_free"] and not chosen["obstacles_free"]
    assert chosen["contacts"]["crate1"]["contact_samples"] > 0
    assert chosen["q_start_rad"][2] > 0.0 and abs(abs(chosen["q_start_rad"][5]) - np.pi) < 1e-3  # elbow up, wrist up
    t, q, qd = samples
    assert np.all(np.diff(t) > 0) and np.all(np.isfinite(q)) and np.max(np.abs(qd)) < np.pi
    np.testing.assert_allclose(q[0], config.home_q_rad, atol=1e-9)
    np.testing.assert_allclose(ur5.fwd_kin(q[-1]), W[-1], atol=1e-6)          # ends at the spec's pick pose
    assert summary["total_duration_s"] == pytest.approx(chosen["joint_move_s"] + summary["cartesian_duration_s"],
                                                        abs=0.02)
    # the spec's own trajectory from the home joints touches the table on the same pick
    traj = pi.plan(rp, "lin", W, config)
    result = rp.to_joint_trajectory(traj, config.joint_dt_s, config.home_q_rad, kinematics=ur5)
    assert pi.sweep(scene, result.times_s, result.q_rad, 10)["table"]["contact_samples"] > 0


def test_pre_execution_check_rejects_a_trajectory_that_touches_anything(monkeypatch):
    """A trajectory the collision model says touches an obstacle is not sent to the controller."""
    import types
    from rovi_system.experiments.planning_interpolation import scene as scene_module

    free = {"table": {"contact_samples": 0, "first_contact_s": None, "contact_links": []}}
    touching = {"table": {"contact_samples": 0, "first_contact_s": None, "contact_links": []},
                "crate1": {"contact_samples": 3, "first_contact_s": 2.95, "contact_links": ["link2"]}}
    config = types.SimpleNamespace(feasibility_stride=5)
    monkeypatch.setattr(scene_module, "sweep", lambda scene, times_s, q_rad, stride=1: scene)
    assert pi.pre_execution_check(free, config, [0.0], [[0.0] * 6]) is None
    rejected = pi.pre_execution_check(touching, config, [0.0], [[0.0] * 6])
    assert rejected["status"] == "rejected"
    assert "link2 touches crate1 from t = 2.95 s" in rejected["reason"]


def test_scene_knows_no_unknown_obstacle(scene):
    with pytest.raises(ValueError, match="not in the sim's world"):
        scene.with_models(["no_such_obstacle"])
