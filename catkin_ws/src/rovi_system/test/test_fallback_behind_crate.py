"""Issue 13 acceptance: a carton behind the crate (0.618, 0.979), yaw -0.61 rad, where the first reachable grasp
has no upright carry from its lift (the crate and the over-the-shoulder place leave none). The task plan falls
back to a regrasp (set it down on the pick pad, pick it again) and the trial succeeds; the trial row names the
fallbacks. SimWorkcell in process, the ground-truth estimate, a fixed seed."""
import numpy as np
import pytest

from rovi_system.pipeline.config import load_pipeline_config, package_dir
from rovi_system.pipeline.perception import make_estimator
from rovi_system.pipeline.pick_and_place import PickAndPlace
from rovi_system.pipeline.scene import scene_from_scenario
from rovi_system.pipeline.status import Fallback
from rovi_system.pipeline.trial_row import trial_row
from rovi_system.scenario import load_scenario

POSE = (0.618, 0.979, -0.61)      # measured (planning only): face 2's upright carry blocked at both lifts


@pytest.fixture(scope="module")
def setup():
    from rovi_system.pipeline.sim_workcell import SimWorkcell
    workcell = SimWorkcell()
    try:
        scene = scene_from_scenario(load_scenario(package_dir() / "scenarios" / "pick_location_0.yaml"), POSE)
        pipeline = PickAndPlace(workcell, load_pipeline_config(), estimator=make_estimator("ground_truth", {}, []),
                                vision_seed=13)
        yield pipeline, workcell, scene
    finally:
        workcell.close()


def test_first_grasp_has_no_upright_carry_so_the_plan_falls_back(setup):
    pipeline, workcell, scene = setup
    plan = pipeline.plan_task(scene, scene.world_T_obj, pipeline.config.motion.home_q_rad)
    assert plan.feasible, plan.reason
    assert "upright: no carry" in plan.tried            # the first reachable grasp's upright carry is blocked
    assert plan.regrasp is not None and Fallback.REGRASP in plan.fallbacks
    assert plan.regrasp.feasible and plan.regrasp.carry_kind == "upright"
    set_down = plan.place.world_T_obj_place
    assert 0.0 < set_down[0, 3] < 0.8 and 0.9 < set_down[1, 3] < 1.2      # on the pick pad


def test_the_trial_succeeds_through_the_fallback_and_the_row_names_it(setup):
    pipeline, workcell, scene = setup
    result = pipeline.run_trial(0, scene)
    assert result.success, f"{result.failed_phase}: {result.message}"
    assert not result.infeasible and result.contact_count == 0
    assert result.xy_error_m <= 0.005
    assert Fallback.REGRASP.value in result.fallback.split(";")
    known = {f.value for f in Fallback}
    assert set(result.fallback.split(";")) <= known
    phases = [r.phase for r in result.phases]
    assert phases.count("release") == 2 and phases.count("estimate_pose") == 2   # set down, looked at again
    row = trial_row("behind_the_crate", result, scene)
    assert row["fallback"] == result.fallback and row["infeasible"] in ("0", "False", "false")
    assert np.isfinite(float(row["xy_error_m"]))
