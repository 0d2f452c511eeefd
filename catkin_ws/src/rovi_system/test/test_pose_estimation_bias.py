"""The depth estimator has no noise bias (issue 13): on the pose_estimation experiment's own protocol (the
standard workcell rendered by bullet_sim, random milk poses in the pick area, zero-mean isotropic noise on every
point), the mean signed xy error at sigma = 12 mm is under 3 mm. Before the visibility-culled model it was
about +11 mm in y (toward the Kinect's side of the object). Fixed seed; a few dozen estimates."""
import math

import numpy as np
import pytest

from rovi_system.experiments import pose_estimation as pe

pytest.importorskip("bullet_sim.simulator")

SEED = 13
POSES = 12
DRAWS = 3           # noise draws per pose: 36 estimates
SIGMA_MM = 12.0


@pytest.fixture(scope="module")
def errors_mm():
    config = pe.load_experiment_config()
    ctx_scene = pe.Scene(config)
    try:
        estimator = pe.make_estimator(config, SEED)
        poses = pe.random_poses(config, POSES, SEED)
        errors, missed = [], 0
        for p, (x, y, yaw) in enumerate(poses):
            truth = ctx_scene.place(x, y, yaw)
            clean = ctx_scene.observe("ransac")
            for it in range(DRAWS):
                cloud = pe.noisy("ransac", clean, SIGMA_MM, pe.noise_rng(SEED, p, 0, it))
                result = estimator.estimate(cloud, config.model_name)
                if not result.found:
                    missed += 1
                    continue
                errors.append(1000.0 * (np.asarray(result.world_T_obj)[:3, 3] - truth[:3, 3]))
    finally:
        ctx_scene.close()
    return np.array(errors), missed


def test_mean_xy_bias_at_12_mm_is_under_3_mm(errors_mm):
    errors, missed = errors_mm
    assert missed <= POSES * DRAWS // 10, f"{missed} of {POSES * DRAWS} estimates not found"
    bias = errors[:, :2].mean(axis=0)
    assert math.hypot(*bias) < 3.0, f"mean (e_x, e_y) = {bias} mm over {len(errors)} estimates"


def test_the_estimates_still_scatter_as_the_noise_allows(errors_mm):
    # No bias bought with a worse spread: every estimate within the experiment's graspable 30 mm.
    errors, _ = errors_mm
    assert np.all(np.hypot(errors[:, 0], errors[:, 1]) < 30.0), errors
