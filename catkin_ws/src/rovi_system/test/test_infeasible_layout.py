"""Issue 13 acceptance: a layout that walls off the pick pad (test/scenarios/walled_off_pick.yaml: two crates 10 mm
from the carton's sides) is infeasible, decided before any motion, and nothing in the scene moved: SimWorkcell in
process, the ground-truth estimate, a fixed seed."""
from pathlib import Path

import numpy as np
import pytest

from rovi_system.pipeline.config import load_pipeline_config
from rovi_system.pipeline.perception import make_estimator
from rovi_system.pipeline.pick_and_place import PickAndPlace
from rovi_system.pipeline.scene import scene_from_scenario
from rovi_system.pipeline.status import FailureReason, Feasibility, failure_code
from rovi_system.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parent / "scenarios" / "walled_off_pick.yaml"


class _Recorder:
    """A Workcell that records the scene right after the reset and counts every command that could move it."""

    def __init__(self, workcell):
        self._wc = workcell
        self.commands = []
        self.after_reset = None

    def __getattr__(self, name):
        return getattr(self._wc, name)

    def reset(self, scene):
        self._wc.reset(scene)
        names = [scene.object_name] + [o.name for o in scene.obstacles]
        self.after_reset = ({n: self._wc.ground_truth(n) for n in names}, self._wc.joint_positions(),
                            self._wc.finger_width_m())

    def execute(self, *args, **kwargs):
        self.commands.append("execute")
        return self._wc.execute(*args, **kwargs)

    def set_gripper_effort(self, *args, **kwargs):
        self.commands.append("set_gripper_effort")
        return self._wc.set_gripper_effort(*args, **kwargs)


@pytest.fixture(scope="module")
def trial():
    from rovi_system.pipeline.sim_workcell import SimWorkcell
    sim = SimWorkcell()
    try:
        workcell = _Recorder(sim)
        scene = scene_from_scenario(load_scenario(SCENARIO))
        pipeline = PickAndPlace(workcell, load_pipeline_config(),
                                estimator=make_estimator("ground_truth", {}, []), vision_seed=13)
        result = pipeline.run_trial(0, scene)
        now = ({n: sim.ground_truth(n) for n in workcell.after_reset[0]}, sim.joint_positions(), sim.finger_width_m())
        yield result, workcell, now, scene
    finally:
        sim.close()


def test_walled_off_pick_is_infeasible_before_any_motion(trial):
    result, workcell, _, _ = trial
    assert result.infeasible and not result.success, result.message
    assert result.failed_phase == "compute_grasp"
    assert result.failed_reason == failure_code(FailureReason.INFEASIBLE, Feasibility.UNREACHABLE)
    assert result.fallback == ""
    # why: every face was tried, and the reason names each one's rejection
    assert all(f"face {i}" in result.message for i in range(4)), result.message
    assert "collision-free" in result.message
    assert [r.phase for r in result.phases] == ["reset", "estimate_pose", "compute_grasp"]
    assert workcell.commands == []            # no trajectory and no gripper command was ever sent


def test_nothing_in_the_scene_moved(trial):
    _, workcell, now, scene = trial
    before_poses, before_q, before_gap = workcell.after_reset
    now_poses, now_q, now_gap = now
    assert set(before_poses) == {scene.object_name, "crate_left", "crate_right"}
    for name, world_T_model in before_poses.items():
        assert world_T_model is not None, name
        assert np.allclose(now_poses[name][:3, 3], world_T_model[:3, 3], atol=1e-4), name
        assert np.allclose(now_poses[name][:3, :3], world_T_model[:3, :3], atol=1e-3), name
    assert np.allclose(now_q, before_q, atol=1e-4)
    assert now_gap == pytest.approx(before_gap, abs=1e-4)
