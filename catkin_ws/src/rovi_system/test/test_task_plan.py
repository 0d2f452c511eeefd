"""The task plan (rovi_system.pipeline.task_plan, regrasp), planning only (no physics): the strategies in their
order, the fallbacks named, infeasible with the furthest step's code, the planning scene left as it was."""
import math
from pathlib import Path

import numpy as np
import pytest

from ros_utils import transforms as tf
from ros_utils.params import ConfigError
from rovi_system.pipeline.config import load_pipeline_config, package_dir
from rovi_system.pipeline.perception import make_estimator
from rovi_system.pipeline.pick_and_place import PickAndPlace
from rovi_system.pipeline.regrasp import set_down_candidates, standing_pose
from rovi_system.pipeline.scene import PAD_TOP_Z_M, scene_from_scenario
from rovi_system.pipeline.status import Fallback, Feasibility, fallback_names
from rovi_system.pipeline.task_plan import shorten
from rovi_system.scenario import PICK_AREA_XY, load_scenario

BASE = tf.make_transform((0.40, 0.55, 0.74))
BEHIND_CRATE = (0.618, 0.979, -0.61)     # the first reachable face has no upright carry at either lift


class _Workcell:
    """Just enough of a Workcell for planning: the base pose and the arm at home."""

    def __init__(self, home):
        self.home = np.asarray(home, dtype=float)

    def joint_positions(self):
        return self.home.copy()

    def world_T_base(self):
        return BASE


@pytest.fixture(scope="module")
def pipeline():
    config = load_pipeline_config()
    return PickAndPlace(_Workcell(config.motion.home_q_rad), config, estimator=make_estimator("ground_truth", {}, []))


def _scene(name="pick_location_0.yaml", pose=None, folder=None):
    return scene_from_scenario(load_scenario((folder or package_dir() / "scenarios") / name), pose)


def _plan(pp, scene, strategies=None):
    return pp.plan_task(scene, scene.world_T_obj, pp.workcell.joint_positions(), strategies)


def test_fallback_names_follow_the_enum_and_each_appears_once():
    assert fallback_names([]) == ""
    assert fallback_names([Fallback.REGRASP, Fallback.OTHER_GRASP_FACE, Fallback.REGRASP]) == \
        "other_grasp_face;regrasp"


def test_shorten_counts_repeats_rounds_distances_and_cuts():
    text = shorten(["a collides: [('link4', 'crate1', 0.004713080823421478)]"] * 3 + ["b"], 200)
    assert text == "a collides: [('link4', 'crate1', 0.004)] (x3); b"
    long = shorten([f"reason {i}" for i in range(100)], 60)
    assert len(long) <= 60 and long.endswith("(100 reasons)")


def test_config_rejects_unknown_strategies_by_name(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(Path(package_dir() / "config" / "pick_and_place.yaml").read_text()
                    .replace("strategies: [upright, regrasp, roll_over, ompl]", "strategies: [upright, teleport]"))
    with pytest.raises((ConfigError, ValueError), match="strategies"):
        load_pipeline_config(path)


def test_a_report_location_is_the_first_strategy_and_leaves_the_scene_as_it_was(pipeline):
    scene = _scene("pick_location_0.yaml")
    plan = _plan(pipeline, scene)
    assert plan.feasible and plan.carry_kind == "upright" and plan.regrasp is None, plan.reason
    assert plan.fallback == ""                          # the first reachable face, lift and carry
    assert np.allclose(pipeline.motion.scene.object_pose(scene.object_name), scene.world_T_obj)
    assert scene.object_name not in pipeline.motion.scene.attached_objects()


def test_behind_the_crate_upright_alone_is_infeasible_and_the_regrasp_finds_a_way(pipeline):
    scene = _scene(pose=BEHIND_CRATE)
    upright_only = _plan(pipeline, scene, ["upright"])
    assert not upright_only.feasible and upright_only.code == Feasibility.NO_UPRIGHT_CARRY
    assert "upright: no carry" in upright_only.reason
    plan = _plan(pipeline, scene)
    assert plan.feasible and Fallback.REGRASP in plan.fallbacks, plan.reason
    # the set-down stands the carton upright on the pick pad, away from where it stood
    standing = standing_pose(plan.place)
    x0, x1, y0, y1 = PICK_AREA_XY
    assert x0 < standing[0, 3] < x1 and y0 < standing[1, 3] < y1 and standing[2, 3] == pytest.approx(PAD_TOP_Z_M)
    assert math.hypot(*(standing[:2, 3] - scene.world_T_obj[:2, 3])) >= pipeline.config.task_plan.regrasp_min_move_m
    # the second pick was planned with the carton standing there, from the set-down's retreat: upright carry
    assert plan.regrasp.feasible and plan.regrasp.carry_kind == "upright" and plan.regrasp.regrasp is None
    assert np.allclose(pipeline.motion.scene.object_pose(scene.object_name), scene.world_T_obj)


def test_set_down_candidates_turn_with_the_approach_and_skip_the_spot_it_stands_on(pipeline):
    scene = _scene("pick_location_1.yaml")
    plan = _plan(pipeline, scene)
    cfg = pipeline.config
    candidates = set_down_candidates(plan.grasp, scene.world_T_obj, [(0.40, 1.05), (0.25, 1.05)], cfg.motion,
                                     0.05, 0.05)
    assert len(candidates) == 4                       # (0.40, 1.05) is where it stands: skipped
    yaws = sorted(tf.wrap_angle(c.approach_yaw_rad - plan.grasp.approach_yaw_rad) for c in candidates)
    assert np.allclose(yaws, sorted(tf.wrap_angle(k * math.pi / 2) for k in (0, 1, -1, 2)), atol=1e-9)
    for c in candidates:
        assert c.pre_place[2, 3] - c.place[2, 3] == pytest.approx(0.05)
        assert c.world_T_obj_place[2, 3] == pytest.approx(PAD_TOP_Z_M + cfg.motion.place_height_m)


def test_a_walled_off_pick_is_infeasible_with_every_face_named(pipeline):
    scene = _scene("walled_off_pick.yaml", folder=Path(__file__).resolve().parent / "scenarios")
    plan = _plan(pipeline, scene)
    assert not plan.feasible and plan.code == Feasibility.UNREACHABLE and plan.fallback == ""
    assert all(f"face {i}" in plan.reason for i in range(4))
