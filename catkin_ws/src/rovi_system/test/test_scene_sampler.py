"""--random-poses over the whole pick pad (issue 13, item 1): every draw stands fully on the pad at its own yaw,
the draws reach the pad's edges where the yaw allows it, and trial K's pose depends only on (seed, scenario, K)."""
import math
from pathlib import Path

import numpy as np
import pytest

from rovi_system.experiments import pick_and_place as pp
from rovi_system.experiments import runner
from rovi_system.footprint import Placed, footprint_of, margin_inside_m
from rovi_system.pipeline.scene import random_pick_pose, random_pose_on_area
from rovi_system.scenario import GRASPABLE_OBJECTS, PICK_AREA_XY, load_scenario

PACKAGE = Path(__file__).resolve().parents[1]
OLD_STRIP = (0.10, 0.525, 0.96, 1.14)


def draws(model, count=1500, seed=5, **kwargs):
    rng = np.random.default_rng(seed)
    return np.array([random_pose_on_area(rng, footprint_of(model), **kwargs) for _ in range(count)])


@pytest.mark.parametrize("model", GRASPABLE_OBJECTS)
def test_every_draw_is_fully_on_the_pad_and_the_draws_cover_it(model):
    poses, footprint = draws(model), footprint_of(model)
    margins = [margin_inside_m(Placed(footprint, x, y, yaw), PICK_AREA_XY) for x, y, yaw in poses]
    assert min(margins) >= 0.0
    # the whole pad, not the old strip: within 2 cm of every edge, and past the old strip's x_max by far
    x0, x1, y0, y1 = PICK_AREA_XY
    edge_m = footprint.bounding_radius_m + 0.02
    assert poses[:, 0].min() < x0 + edge_m and poses[:, 0].max() > x1 - edge_m
    assert poses[:, 1].min() < y0 + edge_m and poses[:, 1].max() > y1 - edge_m
    assert (poses[:, 0] > 0.55).mean() > 0.25
    assert poses[:, 2].min() < -3.0 and poses[:, 2].max() > 3.0


def test_how_close_to_an_edge_the_carton_stands_depends_on_its_yaw():
    poses = draws("milk", count=3000)
    half_m = footprint_of("milk").half_x_m
    # the carton's half extent along x at yaw: half (|cos| + |sin|), from 0.0355 (square on) to 0.050 (diagonal)
    extent_m = half_m * (np.abs(np.cos(poses[:, 2])) + np.abs(np.sin(poses[:, 2])))
    near_edge = poses[:, 0] - PICK_AREA_XY[0] < 0.045
    assert near_edge.sum() >= 5                             # closer than the any-yaw radius (0.050) allows
    assert np.all(poses[near_edge, 0] - PICK_AREA_XY[0] >= extent_m[near_edge] - 1e-12)
    yaw_mod = np.abs((poses[near_edge, 2] + math.pi / 4) % (math.pi / 2) - math.pi / 4)
    assert yaw_mod.max() < 0.33             # only near square-on yaws (0, +-pi/2, pi): 0.045 m fits 0.325 rad off
    # a round bottle has no preferred yaw there
    bottle = draws("bottle", count=500)
    assert (bottle[:, 0] - PICK_AREA_XY[0]).min() >= footprint_of("bottle").radius_m


def test_the_old_strip_as_origin_area_draws_exactly_as_before():
    a, b = np.random.default_rng(9), np.random.default_rng(9)
    for _ in range(200):
        assert random_pose_on_area(a, footprint_of("milk"), origin_area=OLD_STRIP) == random_pick_pose(b, OLD_STRIP,
                                                                                                        0.0)


def test_an_area_without_room_is_refused_by_name():
    with pytest.raises(ValueError, match=r"no room for a 0.0710 m x 0.0710 m rectangle"):
        random_pose_on_area(np.random.default_rng(0), footprint_of("milk"), (0.0, 0.80, 0.95, 1.0))


def _configured(*argv):
    args = runner.build_parser(pp.EXPERIMENT).parse_args(["--out", "unused", *argv])
    return pp.configure(runner.load_experiment_config(pp.EXPERIMENT, None), args)


def test_trial_k_pose_depends_only_on_seed_scenario_and_k():
    scenario = load_scenario(PACKAGE / "scenarios" / "pick_location_1.yaml")
    config = _configured("--random-poses")
    assert tuple(config.random_pick_area_m) == PICK_AREA_XY and config.random_pick_origin_m is None
    a, b = pp.campaign_scene(config, scenario, 7, 0), pp.campaign_scene(config, scenario, 7, 0)
    assert np.array_equal(a.world_T_obj, b.world_T_obj) and a.noise_seed == b.noise_seed
    assert not np.allclose(a.world_T_obj, pp.campaign_scene(config, scenario, 8, 0).world_T_obj)
    assert not np.allclose(a.world_T_obj, pp.campaign_scene(config, scenario, 7, 1).world_T_obj)
    # the layout and the noise override have streams of their own: the pose does not move with them
    c = pp.campaign_scene(_configured("--random-poses", "--random-layout", "--kinect-depth-sigma", "0.008"),
                          scenario, 7, 0)
    assert np.array_equal(a.world_T_obj, c.world_T_obj) and a.noise_seed == c.noise_seed
    assert c.kinect_depth_sigma_m == 0.008 and a.kinect_depth_sigma_m == scenario.noise.kinect_depth_sigma_m


@pytest.mark.parametrize("sigma", ["-0.001", "0.5", "nan"])
def test_a_kinect_depth_sigma_out_of_range_is_refused(sigma):
    with pytest.raises(ValueError, match=r"--kinect-depth-sigma must be in \[0, 0.1\] m"):
        _configured("--kinect-depth-sigma", sigma)
