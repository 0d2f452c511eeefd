"""pose_estimation's Kinect noise model (ransac.noise_model kinect): bullet_sim's depth noise on the clean
world-frame cloud, each point moved along its pixel's ray; dropout and edge noise as configured; config checks."""
import argparse

import numpy as np
import pytest

from rovi_system.experiments import pose_estimation as pe
from rovi_vision.depth import synthetic

pytest.importorskip("bullet_sim.sensors")


@pytest.fixture(scope="module")
def camera_and_clean():
    camera = synthetic.DepthCamera()
    milk = synthetic.SceneObject(synthetic.MILK, synthetic.object_pose(0.42, 1.05, 0.7))
    return camera, synthetic.render_depth_scene([milk], camera=camera)


def _noise(camera, dropout=0.0, edge_sigma_m=0.0):
    return pe.KinectDepthNoise(camera.world_T_optical, camera.focal_px, (camera.height_px, camera.width_px),
                               dropout, edge_sigma_m)


def test_depth_noise_moves_each_point_along_its_ray_by_sigma(camera_and_clean):
    camera, clean = camera_and_clean
    noisy = _noise(camera).apply(clean, 0.01, np.random.default_rng(1))
    valid = np.isfinite(clean).all(1)
    assert np.array_equal(np.isfinite(noisy).all(1), valid)  # no dropout: the same pixels
    ray = clean[valid] - camera.origin_world_m
    ray /= np.linalg.norm(ray, axis=1, keepdims=True)
    step = (noisy[valid] - clean[valid]).astype(np.float64)
    along = (step * ray).sum(1)
    across = np.linalg.norm(step - along[:, None] * ray, axis=1)
    assert np.percentile(across, 99) < 1e-4            # along the ray only (float32 rounding aside)
    # sigma is on the optical depth z; along the ray it is z's step times the ray's length per unit z (>= 1)
    assert 0.01 <= np.std(along) < 0.0115


def test_dropout_edges_and_seeding(camera_and_clean):
    camera, clean = camera_and_clean
    valid = np.isfinite(clean).all(1)
    model = _noise(camera, dropout=0.2, edge_sigma_m=0.02)
    a = model.apply(clean, 0.0, np.random.default_rng(5))
    lost = valid & ~np.isfinite(a).all(1)
    assert lost.sum() / valid.sum() == pytest.approx(0.2, abs=0.01)
    moved = valid & np.isfinite(a).all(1) & (np.abs(a - clean).max(1) > 1e-4)  # beyond float32 rounding
    assert 0 < moved.sum() < 0.2 * valid.sum()          # sigma 0: only the edge pixels move
    np.testing.assert_array_equal(a, model.apply(clean, 0.0, np.random.default_rng(5)))
    assert not np.array_equal(a, model.apply(clean, 0.0, np.random.default_rng(6)), equal_nan=True)


def test_the_noise_flags_configure_ransac_and_are_checked():
    config = pe.load_experiment_config()
    assert config.ransac.noise_model == "isotropic"
    args = argparse.Namespace(method="ransac", quick=True, seed=0, poses=None, iterations=None, sigmas=None,
                              empty_scenes=None, noise_model="kinect", kinect_dropout_ratio=0.1,
                              kinect_edge_sigma_m=0.01)
    chosen = pe.configure(config, args)
    assert (chosen.ransac.noise_model, chosen.ransac.kinect_dropout_ratio, chosen.ransac.kinect_edge_sigma_m) == \
        ("kinect", 0.1, 0.01)
    chosen.validate()
    bad = {"noise_model": "speckle", "kinect_dropout_ratio": 1.0, "kinect_edge_sigma_m": -0.01}
    for name, value in bad.items():
        ransac = pe.dataclasses.replace(chosen.ransac, **{name: value})
        with pytest.raises(ValueError, match=name):
            pe.dataclasses.replace(chosen, ransac=ransac).validate()
    isotropic = pe.dataclasses.replace(chosen.ransac, noise_model="isotropic")
    with pytest.raises(ValueError, match="need noise_model 'kinect'"):
        pe.dataclasses.replace(chosen, ransac=isotropic).validate()
