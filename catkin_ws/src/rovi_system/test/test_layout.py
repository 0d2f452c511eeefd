"""--random-layout (issue 13, item 2): rovi_system.layout draws obstacles in their zones, every layout a valid
scene clear of the pads and the robot's base, reproducible from the trial's seed."""
from pathlib import Path

import numpy as np
import pytest

import rovi_models
from ros_utils.params import ConfigError, load_config, load_yaml_file
from rovi_system.experiments import pick_and_place as pp
from rovi_system.experiments import runner
from rovi_system.footprint import ROBOT_BASE_RADIUS_M, Footprint, Placed, footprint_of, gap_m, margin_inside_m, yaw_of
from rovi_system.home_clearance import HomeClearance
from rovi_system.layout import LayoutConfig, LayoutError, random_layout
from rovi_system.scenario import CLEARANCE_M, PICK_AREA_XY, PLACE_AREA_XY, TABLE_XY, load_scenario

PACKAGE = Path(__file__).resolve().parents[1]
WORLD = rovi_models.load_world()
HOME = HomeClearance.of_world(WORLD)


def shipped_config() -> LayoutConfig:
    data = load_yaml_file(PACKAGE / "config" / "experiments" / "pick_and_place.yaml")
    return load_config(LayoutConfig, data["random_layout"], "random_layout")


def scenario(name="pick_location_1"):
    return load_scenario(PACKAGE / "scenarios" / f"{name}.yaml")


def box(area):
    return Placed(Footprint(half_x_m=(area[1] - area[0]) / 2, half_y_m=(area[3] - area[2]) / 2),
                  (area[0] + area[1]) / 2, (area[2] + area[3]) / 2)


def placed(pose):
    return Placed(footprint_of(pose.model), float(pose.world_T_model[0, 3]), float(pose.world_T_model[1, 3]),
                  yaw_of(pose.world_T_model))


def test_every_drawn_layout_is_clear_of_the_pads_the_base_and_itself_and_keeps_to_its_zones():
    config, rng = shipped_config(), np.random.default_rng(21)
    zones = {z.name: z for z in config.zones + config.extras}
    base_T = np.asarray(WORLD.robot.world_T_base)
    base = Placed(Footprint(radius_m=ROBOT_BASE_RADIUS_M), base_T[0, 3], base_T[1, 3])
    counts, yaws = {}, []
    for _ in range(150):
        layout = random_layout(rng, scenario(), config, WORLD)
        names = [o.name for o in layout]
        assert names[:3] == ["crate1", "coffecan1", "mug1"] and len(names) in (3, 4)
        for i, pose in enumerate(layout):
            p, zone = placed(pose), zones[pose.name]
            assert pose.model == zone.model
            assert zone.x_m[0] <= p.x <= zone.x_m[1] and zone.y_m[0] <= p.y <= zone.y_m[1]
            assert margin_inside_m(p, TABLE_XY) >= 0.0
            for keep_out in (box(PICK_AREA_XY), box(PLACE_AREA_XY), base):
                assert gap_m(p, keep_out) >= CLEARANCE_M
            for other in layout[:i]:
                assert gap_m(p, placed(other)) >= CLEARANCE_M
            assert HOME.touching(pose.model, pose.world_T_model) == []      # the arm at home, where trials start
            yaws.append(p.yaw)
        counts[names[3] if len(names) == 4 else ""] = counts.get(names[3] if len(names) == 4 else "", 0) + 1
    # the extra comes with probability 0.5, a mug or a can equally likely; yaws are free
    assert 45 <= counts.get("mug2", 0) + counts.get("coffecan2", 0) <= 105
    assert counts.get("mug2", 0) > 15 and counts.get("coffecan2", 0) > 15
    assert min(yaws) < -3.0 and max(yaws) > 3.0


def test_a_layout_is_reproducible_from_its_seed_and_each_trial_has_its_own():
    config = shipped_config()
    a = random_layout(np.random.default_rng(3), scenario(), config, WORLD)
    b = random_layout(np.random.default_rng(3), scenario(), config, WORLD)
    assert [o.name for o in a] == [o.name for o in b]
    assert all(np.array_equal(x.world_T_model, y.world_T_model) for x, y in zip(a, b))
    args = runner.build_parser(pp.EXPERIMENT).parse_args(["--out", "unused", "--random-layout"])
    experiment = pp.configure(runner.load_experiment_config(pp.EXPERIMENT, None), args)
    s = experiment.campaign.scenarios[0]
    one, again, other = (pp.campaign_scene(experiment, s, k, 0) for k in (4, 4, 5))
    assert all(np.array_equal(x.world_T_model, y.world_T_model) for x, y in zip(one.obstacles, again.obstacles))
    assert not np.allclose(one.obstacles[0].world_T_model, other.obstacles[0].world_T_model)
    # the pick pose is the scenario's: the layout does not touch it
    assert np.array_equal(one.world_T_obj, pp.campaign_scene(pp.configure(
        runner.load_experiment_config(pp.EXPERIMENT, None),
        runner.build_parser(pp.EXPERIMENT).parse_args(["--out", "unused"])), s, 4, 0).world_T_obj)


def test_obstacles_without_a_zone_stay_where_the_scenario_puts_them_and_the_layout_keeps_clear_of_them():
    config = shipped_config()
    config.extra_probability = 1.0
    fixed = next(o for o in scenario("pick_location_1_extra_mug").obstacles if o.name == "mug2")
    for seed in range(30):
        layout = random_layout(np.random.default_rng(seed), scenario("pick_location_1_extra_mug"), config, WORLD)
        mug2 = next(o for o in layout if o.name == "mug2")
        assert np.allclose(mug2.world_T_model[:3, 3], fixed.xyz)
        # mug2 is the scenario's: the extra drawn is the can, never a second mug2
        assert [o.name for o in layout] == ["crate1", "coffecan1", "mug1", "coffecan2", "mug2"]
        assert all(gap_m(placed(o), placed(mug2)) >= CLEARANCE_M for o in layout if o is not mug2)


def test_zones_with_no_room_raise_a_layout_error():
    config = shipped_config()
    crate = config.zones[0]
    config.zones = [crate, type(crate)("crate2", "crate", crate.x_m, crate.y_m),
                    type(crate)("crate3", "crate", crate.x_m, crate.y_m)]
    config.max_layouts, config.max_tries_per_obstacle = 5, 20
    with pytest.raises(LayoutError, match=r"no layout of \['crate1', 'crate2', 'crate3'\] fits in 5 tries"):
        random_layout(np.random.default_rng(0), scenario(), config, WORLD)


@pytest.mark.parametrize("data, words", [
    ({"zones": [{"name": "mug1", "model": "mug", "x_m": [0.5, 0.1], "y_m": [0.1, 0.2]}]}, "must be \\[min, max\\]"),
    ({"zones": [{"name": "mug1", "model": "mug", "x_m": [0.1, 0.9], "y_m": [0.1, 0.2]}]}, "is not on the table"),
    ({"zones": [{"name": "m", "model": "mug", "x_m": [0.1, 0.2], "y_m": [0.1, 0.2]}] * 2}, "names must differ"),
    ({"extra_probability": 0.5}, "needs a list of extras"),
    ({"extra_probability": 1.5}, "must be in \\[0, 1\\]"),
])
def test_a_bad_layout_config_is_refused_by_name(data, words):
    with pytest.raises(ConfigError, match=f"random_layout.*{words}"):
        load_config(LayoutConfig, data, "random_layout")


def test_random_layout_needs_zones():
    args = runner.build_parser(pp.EXPERIMENT).parse_args(["--out", "unused", "--random-layout"])
    config = runner.load_experiment_config(pp.EXPERIMENT, None)
    config.random_layout = LayoutConfig()
    with pytest.raises(ConfigError, match="no random_layout.zones"):
        pp.configure(config, args)


def test_a_zone_model_without_a_footprint_is_refused_before_anything_starts():
    args = runner.build_parser(pp.EXPERIMENT).parse_args(["--out", "unused", "--random-layout"])
    config = runner.load_experiment_config(pp.EXPERIMENT, None)
    config.random_layout.extras[0].model = "kinect"             # a sensor, no footprint in its metadata
    with pytest.raises(LayoutError, match=r"random_layout zone mug2: model 'kinect'"):
        pp.configure(config, args)
