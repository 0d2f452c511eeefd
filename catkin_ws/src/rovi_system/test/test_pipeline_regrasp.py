"""The regrasp's execution on the FakeWorkcell (no physics: the arm follows every trajectory, the object moves only
while the jaws hold it): pick, set down on the pick pad, release, retreat, a fresh estimate, a new plan, the pick
and place; a failure after the set-down is a failure, not an infeasible trial (the arm has moved)."""
import numpy as np
import pytest

from rovi_system.pipeline.config import load_pipeline_config, package_dir
from rovi_system.pipeline.fake_workcell import FakeScript, FakeWorkcell, ScriptedEstimator
from rovi_system.pipeline.phases import PhaseEvent
from rovi_system.pipeline.pick_and_place import PickAndPlace
from rovi_system.pipeline.scene import PAD_TOP_Z_M, scene_from_scenario
from rovi_system.pipeline.status import Fallback, FailureReason
from rovi_system.scenario import PICK_AREA_XY, load_scenario

BEHIND_CRATE = (0.618, 0.979, -0.61)


@pytest.fixture(scope="module")
def setup():
    workcell = FakeWorkcell()
    pipeline = PickAndPlace(workcell, load_pipeline_config(), estimator=ScriptedEstimator())
    scene = scene_from_scenario(load_scenario(package_dir() / "scenarios" / "pick_location_0.yaml"), BEHIND_CRATE)
    released = []

    def sink(event: PhaseEvent):     # where the object stands after each release (the fake's ground truth)
        if event.phase == "release" and event.event == "success":
            released.append(workcell.ground_truth(scene.object_name))
    pipeline.event_sink = sink
    return pipeline, workcell, scene, released


def _run(setup, **script):
    pipeline, workcell, scene, released = setup
    workcell.script = FakeScript(**script)
    released.clear()
    return pipeline.run_trial(0, scene)


def test_the_regrasp_sets_the_object_down_on_the_pad_and_picks_it_again(setup):
    result = _run(setup)
    assert result.success and not result.infeasible, f"{result.failed_phase}: {result.message}"
    assert Fallback.REGRASP.value in result.fallback.split(";")
    phases = [r.phase for r in result.phases]
    assert phases.count("release") == 2 and phases.count("estimate_pose") == 2 and phases.count("lift") == 2
    assert phases.index("estimate_pose", 2) > phases.index("retreat")     # looked at again after the retreat
    set_down, placed = setup[3]
    x0, x1, y0, y1 = PICK_AREA_XY
    assert x0 < set_down[0, 3] < x1 and y0 < set_down[1, 3] < y1          # set down on the pick pad
    assert abs(set_down[2, 3] - PAD_TOP_Z_M) < 0.005 and set_down[2, 2] > 0.999   # standing upright
    assert np.hypot(*(set_down[:2, 3] - np.asarray(BEHIND_CRATE[:2]))) > 0.05    # moved by the gripper
    assert result.xy_error_m < 0.005 and np.allclose(placed, result.final_world_T_obj)


def test_a_failure_after_the_set_down_is_not_infeasible(setup):
    attempts = load_pipeline_config().budget.estimate_attempts
    result = _run(setup, estimates_found=[True] + [False] * attempts)    # the second look never finds it
    assert not result.success and not result.infeasible
    assert result.failed_phase == "estimate_pose"
    assert result.failed_reason.startswith(FailureReason.ESTIMATE_NOT_FOUND.value)
    assert [r.phase for r in result.phases].count("release") == 1
