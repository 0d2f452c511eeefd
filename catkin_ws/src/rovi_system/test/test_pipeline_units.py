"""Unit tests of the pick-and-place pipeline library (no simulator, no ROS): grasp geometry, phases, scenes,
configuration, the experiment's summary and resume, and the report."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from ros_utils import transforms as tf
from ros_utils.params import ConfigError
from rovi_system.experiments import pick_and_place as exp
from rovi_system.pipeline import (PHASES, GraspSpec, MotionConfig, PhaseFailure, grasp_at_yaw, grasp_candidates,
                                  load_pipeline_config, place_at_yaw, random_pick_pose, scene_from_scenario,
                                  side_tcp_rotation)
from rovi_system.pipeline.grasp import box_yaw_from_jaw_gap, candidate_approach_yaws, turned_about_vertical
from rovi_system.pipeline.phases import PhaseClock
from rovi_system.report import render_report
from rovi_system.scenario import load_scenario

PKG = Path(__file__).resolve().parents[1]
BASE = tf.make_transform((0.40, 0.55, 0.74))


def test_side_tcp_rotation_points_the_approach_axis_and_tcp_z_down():
    for yaw in np.linspace(-math.pi, math.pi, 9):
        R = side_tcp_rotation(yaw)
        assert np.allclose(R.T @ R, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
        assert np.allclose(R[:, 1], [math.cos(yaw), math.sin(yaw), 0.0], atol=1e-12)   # approach (TCP +y)
        assert np.allclose(R[:, 2], [0.0, 0.0, -1.0], atol=1e-12)
    assert np.allclose(side_tcp_rotation(math.pi / 2), np.diag([-1.0, 1.0, -1.0]))


def test_candidate_yaws_are_the_box_faces_nearest_first():
    yaws = candidate_approach_yaws(0.3, math.pi / 2, 4)
    assert len(yaws) == 4
    assert yaws[0] == pytest.approx(0.3 + math.pi / 2)
    offsets = [abs(float(tf.wrap_angle(y - math.pi / 2))) for y in yaws]
    assert offsets == sorted(offsets)
    for y in yaws:          # every candidate is a face normal: the object yaw plus k * 90 deg
        k = (y - 0.3) / (math.pi / 2)
        assert k == pytest.approx(round(k), abs=1e-9)
    assert len(candidate_approach_yaws(0.0, 1.0, 0, math.radians(15))) == 24


def test_grasp_geometry_tcp_at_the_offset_and_pre_pick_backed_off():
    spec, motion = GraspSpec(), MotionConfig()
    world_T_obj = tf.make_transform((0.4, 1.05, 0.75)) @ tf.rot_z(0.2)
    tilted = world_T_obj @ tf.rot_x(0.05)                 # a slightly tilted estimate must not tilt the gripper
    g = grasp_at_yaw(tilted, 0.2 + math.pi / 2, spec, motion)
    assert np.allclose(g.grasp[:3, 3], [0.4, 1.05, 0.85])
    approach = g.grasp[:3, 1]
    assert np.allclose(g.pre_pick[:3, 3], g.grasp[:3, 3] - spec.pre_pick_distance_m * approach)
    assert np.allclose(g.lift[:3, 3], g.grasp[:3, 3] + [0, 0, motion.lift_m])
    assert np.allclose(g.grasp[:3, 2], [0, 0, -1])
    # T_grasp in the (upright) object frame: the TCP 0.10 above the base, approach along a face normal (obj y)
    assert np.allclose(g.obj_T_tcp[:3, 3], [0, 0, 0.10], atol=1e-12)
    assert np.allclose(g.obj_T_tcp[:3, 1], [0, 1, 0], atol=1e-12)


def test_grasp_candidates_prefer_the_direction_from_the_base():
    spec, motion = GraspSpec(), MotionConfig()
    world_T_obj = tf.make_transform((0.65, 1.05, 0.75))
    grasps = grasp_candidates(world_T_obj, spec, motion, BASE)
    radial = math.atan2(1.05 - 0.55, 0.65 - 0.40)
    gaps = [abs(float(tf.wrap_angle(g.approach_yaw_rad - radial))) for g in grasps]
    assert gaps == sorted(gaps) and len(grasps) == 4


def test_the_jaw_gap_on_a_square_box_gives_its_yaw_off_square():
    width = 0.071
    for yaw in (0.0, 0.001, 0.02, 0.07, 0.5):
        gap = width * (math.cos(yaw) + math.sin(yaw))
        assert box_yaw_from_jaw_gap(gap, width) == pytest.approx(yaw, abs=1e-9)
    assert box_yaw_from_jaw_gap(0.070, width) == 0.0                    # squeezed a little: square
    assert box_yaw_from_jaw_gap(0.2, width) == pytest.approx(math.pi / 4)   # beyond the diagonal: the most


def test_turned_about_vertical_keeps_the_pivot_and_turns_the_yaw():
    grasp = grasp_at_yaw(tf.make_transform((0.3, 1.0, 0.75)) @ tf.rot_z(0.2), 0.2 + math.pi / 2, GraspSpec(),
                         MotionConfig())
    turned = turned_about_vertical(grasp.lift, grasp.grasp[:3, 3], 0.03)
    assert tf.yaw_of(turned) == pytest.approx(tf.yaw_of(grasp.lift) + 0.03)
    assert np.allclose(turned[:2, 3], grasp.lift[:2, 3]) and turned[2, 3] == pytest.approx(grasp.lift[2, 3])
    assert np.allclose(turned[:3, 2], grasp.lift[:3, 2])                  # still pointing down


def test_place_keeps_the_grasp_and_puts_the_object_upright_on_the_target():
    spec, motion = GraspSpec(), MotionConfig()
    g = grasp_at_yaw(tf.make_transform((0.4, 1.05, 0.75)), math.pi / 2, spec, motion)
    p = place_at_yaw((0.70, 0.10), -0.7, tf.invert(g.obj_T_tcp), motion)
    world_T_obj = p.place @ tf.invert(g.obj_T_tcp)
    assert np.allclose(world_T_obj[:3, 3], [0.70, 0.10, motion.place_surface_z_m + motion.place_height_m])
    assert np.allclose(world_T_obj[:3, 2], [0, 0, 1])
    assert np.allclose(p.pre_place[:3, 3], p.place[:3, 3] + [0, 0, motion.pre_place_height_m])
    assert np.allclose(p.retreat[:3, 3], p.place[:3, 3] - motion.retreat_distance_m * p.place[:3, 1])


def test_phase_clock_times_retries_and_names_the_failing_phase():
    t = [0.0]
    events = []
    clock = PhaseClock(3, lambda: t[0], events.append)
    with clock.phase("reset"):
        t[0] += 0.5
    with pytest.raises(PhaseFailure) as info:
        with clock.phase("plan_pick") as p:
            p.retry("timeout")
            p.fail("still no plan", "PLAN_FAILED:TIMEOUT")
    assert info.value.phase == "plan_pick" and info.value.reason == "PLAN_FAILED:TIMEOUT"
    assert [r.phase for r in clock.records] == ["reset", "plan_pick"]
    assert clock.records[0].success and clock.records[0].sim_s == pytest.approx(0.5)
    assert not clock.records[1].success and clock.records[1].attempts == 2
    assert [(e.phase, e.event) for e in events] == [("reset", "start"), ("reset", "success"), ("plan_pick", "start"),
                                                    ("plan_pick", "retry"), ("plan_pick", "failure")]
    with pytest.raises(ValueError, match="unknown phase"):
        clock.phase("teleport")
    with pytest.raises(PhaseFailure, match="ZeroDivisionError") as info:   # an unexpected error names its phase
        with clock.phase("grasp"):
            1 / 0
    assert info.value.reason == "EXCEPTION:ZeroDivisionError"


def test_scene_from_scenario_and_random_poses():
    scenario = load_scenario(PKG / "scenarios" / "pick_location_1.yaml")
    scene = scene_from_scenario(scenario)
    assert scene.object_name == "milk1" and [o.name for o in scene.obstacles] == ["coffecan1", "mug1", "crate1"]
    assert np.allclose(scene.world_T_obj[:3, 3], [0.40, 1.05, 0.75])
    assert scene_from_scenario(scenario, object_present=False).world_T_obj is None
    rng = np.random.default_rng(4)
    poses = np.array([random_pick_pose(rng, (0.1, 0.7, 0.96, 1.14), 0.0) for _ in range(500)])
    assert poses[:, 0].min() >= 0.1 and poses[:, 0].max() <= 0.7 and poses[:, 1].min() >= 0.96
    assert poses[:, 2].min() < -3.0 and poses[:, 2].max() > 3.0
    a = exp.trial_scene(scenario, 7, 0, True, (0.1, 0.7, 0.96, 1.14), 0.0)
    b = exp.trial_scene(scenario, 7, 0, True, (0.1, 0.7, 0.96, 1.14), 0.0)
    c = exp.trial_scene(scenario, 8, 0, True, (0.1, 0.7, 0.96, 1.14), 0.0)
    assert np.array_equal(a.world_T_obj, b.world_T_obj) and a.noise_seed == b.noise_seed     # --trial K is exact
    assert not np.allclose(a.world_T_obj, c.world_T_obj)


def test_pipeline_config_loads_and_rejects_bad_values(tmp_path):
    config = load_pipeline_config()
    assert config.estimator == "ransac" and config.grasp("milk").symmetry_order == 4
    with pytest.raises(ValueError, match="no grasp for object 'mug'"):
        config.grasp("mug")
    with pytest.raises(ConfigError, match="estimator"):
        load_pipeline_config(None, {"estimator": "oracle"})
    bad = tmp_path / "bad.yaml"
    bad.write_text("motion: {grasp_effort_n: 5.0}\n")
    with pytest.raises(ConfigError, match="grasp_effort_n"):
        load_pipeline_config(bad)
    bad.write_text("budget: {plan_attempts: 0}\n")
    with pytest.raises(ConfigError, match="plan_attempts"):
        load_pipeline_config(bad)


def _row(scenario, trial, success, phase="", xy=0.002, wall=5.0, contacts=0):
    row = {k: "" for k in exp.FIELDS}
    row.update(scenario=scenario, trial=str(trial), success="1" if success else "0", failed_phase=phase,
               xy_error_m=str(xy), wall_s=str(wall), sim_s="10", rss_mb=str(300 + trial), contacts=str(contacts))
    return row


def test_summary_counts_wilson_failures_and_targets():
    config = exp.ExperimentConfig(reference=exp.Reference([25, 28, 24], [30, 30, 30], [0.01] * 3, [0.01] * 3,
                                                          0.0179, 0.0262))
    rows = [_row("pick_location_1", k, k != 3, "plan_pick" if k == 3 else "", 0.002 + 0.001 * k) for k in range(10)]
    summary = exp.summarize(rows, ["pick_location_1"], config, False, {})
    s = summary["per_scenario"]["pick_location_1"]
    assert (s["trials"], s["successes"]) == (10, 9)
    lo, hi = s["wilson95"]
    assert lo == pytest.approx(0.5958, abs=1e-3) and hi == pytest.approx(0.9821, abs=1e-3)
    assert s["failures_by_phase"] == {"plan_pick": 1}
    assert s["xy_error_m_successes"]["count"] == 9
    assert summary["reference"]["pick_location_1"]["success"] == 28
    assert not summary["targets"]["success_rate"]["met"]          # 90 % < 98 %
    assert summary["targets"]["robot_obstacle_contacts"]["met"]


def test_cli_rejects_a_malformed_scenario_with_exit_code_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("object: milk\npick: {x: 0.4, y: 0.5}\nplace: {x: 0.7, y: 0.1}\nseed: 1\n")   # off the pick area
    assert exp.main(["--scenario", str(bad), "--trials", "1", "--out", str(tmp_path / "out")]) == 2
    assert "field 'pick'" in capsys.readouterr().err
    bad.write_text("object: milk\npick: {x: 0.4, y: 1.05}\nseed: 1\n")
    assert exp.main(["--scenario", str(bad), "--trials", "1", "--out", str(tmp_path / "out")]) == 2
    assert "place" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()                        # nothing started


def test_report_renders_tables_beside_the_original(tmp_path):
    config = exp.ExperimentConfig(reference=exp.Reference([25, 28, 24], [30, 30, 30], [0.01] * 3, [0.01] * 3,
                                                          0.0179, 0.0262))
    rows = [_row("pick_location_1", k, True) for k in range(3)]
    summary = exp.summarize(rows, ["pick_location_1"], config, False, {"experiment": "pick_and_place", "seed": 0})
    run = tmp_path / "fixed"
    run.mkdir()
    (run / "summary.json").write_text(json.dumps(summary))
    (run / "fig22_success.png").write_bytes(b"")
    text = render_report(tmp_path)
    assert "28/30 (93.3 %)" in text and "3/3 (100.0 %)" in text and "fixed/fig22_success.png" in text
    with pytest.raises(FileNotFoundError):
        render_report(tmp_path / "missing")
