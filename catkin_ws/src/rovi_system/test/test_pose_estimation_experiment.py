"""The pose-estimation Monte Carlo on the experiment runner: metrics, seeding, the rows/summary/plots it writes
(a tiny in-process run)."""
import argparse
import csv
import json
import math

import numpy as np
import pytest
import yaml

import rovi_vision
from ros_utils import transforms as tf
from ros_utils.params import ConfigError, load_yaml_file
from rovi_system.experiments import pose_estimation as pe

TIMING = {"wall_s", "cpu_s"}


def test_yaw_error_is_modulo_the_symmetry():
    """The experiment uses rovi_vision's one yaw error."""
    assert rovi_vision.yaw_error(math.pi + 0.1, 0.0, 2) == pytest.approx(0.1)
    assert rovi_vision.yaw_error(-0.1, math.pi - 0.05, 2) == pytest.approx(-0.05)
    assert rovi_vision.yaw_error(math.pi + 0.1, 0.0, 1) == pytest.approx(-math.pi + 0.1)
    assert not hasattr(pe, "yaw_error_rad")


def test_add_s_and_diameter():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    assert pe.model_diameter_m(cube) == pytest.approx(math.sqrt(3))
    T = tf.make_transform((0.3, 0.2, 0.1), rpy=(0, 0, 0.4))
    assert pe.add_s_m(cube, T, T) == 0.0
    assert pe.add_s_m(cube, T @ tf.translation(0.0, 0.0, 0.01), T) == pytest.approx(0.01)
    box = cube - 0.5  # a 180-degree turn about z maps the centred cube onto itself: ADD-S 0
    assert pe.add_s_m(box, T @ tf.rot_z(math.pi), T) == pytest.approx(0.0, abs=1e-12)


def test_poses_are_in_the_pick_area_and_seeded():
    config = pe.load_experiment_config()
    a, b = pe.random_poses(config, 50, 7), pe.random_poses(config, 50, 7)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, pe.random_poses(config, 50, 8))
    assert np.all((a[:, 0] >= 0.2) & (a[:, 0] <= 0.6) & (a[:, 1] >= 1.0) & (a[:, 1] <= 1.1))
    assert np.all(np.abs(a[:, 2]) <= math.pi)


def test_config_rejects_unknown_keys_and_methods(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(pe.default_config_path().read_text() + "\nbogus: 1\n")
    with pytest.raises(ConfigError, match="bogus"):
        pe.load_experiment_config(bad)
    with pytest.raises(ConfigError, match="methods are"):
        pe.load_experiment_config().method_config("sift")


def test_quick_and_protocol_flags_configure_the_method():
    config = pe.load_experiment_config()
    args = argparse.Namespace(method="linemod", quick=True, seed=0, poses=None, iterations=None, sigmas=None,
                              empty_scenes=None)
    quick = pe.configure(config, args)
    assert quick.method == "linemod" and quick.linemod.poses == 3 and quick.linemod.iterations == 2
    assert len(quick.linemod.sigmas) == 2 and quick.empty_scenes == 2 and quick.ransac == config.ransac
    args = argparse.Namespace(method="ransac", quick=False, seed=0, poses=4, iterations=None, sigmas=[0.0],
                              empty_scenes=0)
    chosen = pe.configure(config, args)
    assert (chosen.ransac.poses, chosen.ransac.iterations, chosen.ransac.sigmas) == (4, config.ransac.iterations, [0.0])
    assert [k["pose"] for k in pe.plan(chosen, args)] == [0, 1, 2, 3]  # no empty scenes


def test_params_overrides_merge_over_the_config_and_bad_ones_are_usage_errors(capsys):
    """--params: a YAML mapping merged key by key over the method's params (the old ICP's run-time check uses it)."""
    config = pe.load_experiment_config()
    config = pe.dataclasses.replace(config, ransac=pe.dataclasses.replace(config.ransac, params={
        "icp": {"max_iterations": 6, "leaf_voxels": 0.4}, "num_threads": 2}))
    parser = argparse.ArgumentParser()
    pe.add_arguments(parser)
    args = parser.parse_args(["--method", "ransac", "--params", "{icp: {method: point_to_plane, max_iterations: 10}}"])
    args.quick, args.seed = False, 0
    chosen = pe.configure(config, args)
    assert chosen.ransac.params == {"icp": {"max_iterations": 10, "leaf_voxels": 0.4, "method": "point_to_plane"},
                                    "num_threads": 2}
    for bad in ("[1]", "{icp: [", "7"):
        with pytest.raises(SystemExit) as stop:
            parser.parse_args(["--method", "ransac", "--params", bad])
        assert stop.value.code == 2
        assert "--params" in capsys.readouterr().err


def test_baseline_params_are_ransac_only():
    config = pe.load_experiment_config()
    parser = argparse.ArgumentParser()
    pe.add_arguments(parser)
    for method, ok in (("ransac", True), ("linemod", False)):
        args = parser.parse_args(["--method", method, "--baseline-params", "{icp: {visible_only: false}}"])
        args.quick, args.seed = False, 0
        if ok:
            assert pe.configure(config, args).ransac.baseline_params == {"icp": {"visible_only": False}}
        else:
            with pytest.raises(ValueError, match="--baseline-params is for --method ransac"):
                pe.configure(config, args)


def _tiny_argv(folder, config_path, *extra):
    return ["--method", "ransac", "--out", str(folder), "--seed", "5", "--poses", "2", "--iterations", "1",
            "--sigmas", "0", "8", "--empty-scenes", "1", "--config", str(config_path), "--quiet", *extra]


@pytest.fixture(scope="module")
def tiny_runs(tmp_path_factory):
    data = load_yaml_file(pe.default_config_path())
    data["with_robot"] = False
    config_path = tmp_path_factory.mktemp("config") / "no_robot.yaml"
    config_path.write_text(yaml.safe_dump(data))
    out = []
    for name in ("a", "b"):
        folder = tmp_path_factory.mktemp(name)
        assert pe.main(_tiny_argv(folder, config_path, *([] if name == "a" else ["--no-plots"]))) == 0
        summary = json.loads((folder / "summary.json").read_text())
        with (folder / "trials.csv").open() as handle:
            out.append((folder, summary, list(csv.DictReader(handle)), config_path))
    return out


def test_rows_summary_and_plots(tiny_runs):
    folder, summary, rows, _ = tiny_runs[0]
    assert len(rows) == 2 * 2 * 1 + 2 * 1  # poses x sigmas x iterations + empty x sigmas
    assert {r["empty"] for r in rows} == {"0", "1"}
    trials = [r for r in rows if r["empty"] == "0"]
    assert all(r["found"] == "1" and float(r["e_xy_mm"]) < 30.0 for r in trials), trials
    assert all(r["found"] == "0" and r["reason"] for r in rows if r["empty"] == "1")
    saved = json.loads((folder / "summary.json").read_text())
    assert saved["method"] == "ransac" and saved["seed"] == 5 and saved["software_version"]
    assert saved["config"]["method"] == "ransac" and saved["estimator_params"]["ransac"]["seed"] == 5
    assert [e["sigma"] for e in saved["table"]] == [0.0, 8.0]
    assert saved["table"][0]["binary_pct"] == 100.0 and saved["empty_scenes"]["false_poses"] == 0
    assert saved["reference_original"][0]["binary_pct"] == 100.0
    assert any("sigma_theta" in c["target"] for c in saved["targets"])
    assert (folder / "scatter_xy.png").stat().st_size > 0 and (folder / "yaw_binary_time.png").exists()


def test_a_baseline_of_the_same_params_gives_the_same_estimates_on_the_same_observations(tiny_runs, tmp_path):
    """--baseline-params {}: the baseline is the evaluated estimator itself, on each same noisy observation, so its
    errors equal the evaluated ones and the summary has the A/B per sigma."""
    _, _, _, config_path = tiny_runs[0]
    assert pe.main(_tiny_argv(tmp_path, config_path, "--no-plots", "--baseline-params", "{}")) == 0
    with (tmp_path / "trials.csv").open() as handle:
        rows = [r for r in csv.DictReader(handle) if r["empty"] == "0"]
    assert rows and all(r["baseline_found"] == "1" and float(r["baseline_cpu_s"]) > 0 for r in rows)
    for r in rows:
        assert (float(r["baseline_e_x_mm"]), float(r["baseline_e_y_mm"])) == (float(r["e_x_mm"]), float(r["e_y_mm"]))
    table = json.loads((tmp_path / "summary.json").read_text())["table"]
    assert all(e["baseline"]["median_cpu_ratio"] > 0 and e["baseline"]["found_pct"] == 100.0 for e in table)


def test_the_same_seed_gives_the_same_rows(tiny_runs):
    (_, _, a, _), (_, _, b, _) = tiny_runs
    strip = [{k: v for k, v in r.items() if k not in TIMING} for r in a]
    assert strip == [{k: v for k, v in r.items() if k not in TIMING} for r in b]


def test_an_existing_rows_file_is_not_overwritten(tiny_runs, capsys):
    folder, _, rows, config_path = tiny_runs[0]
    assert pe.main(_tiny_argv(folder, config_path)) == 2
    assert "exists" in capsys.readouterr().err
    with (folder / "trials.csv").open() as handle:
        assert len(list(csv.DictReader(handle))) == len(rows)


def test_help_exits_cleanly(capsys):
    with pytest.raises(SystemExit) as exit_info:
        pe.main(["--help"])
    assert exit_info.value.code == 0 and "--method" in capsys.readouterr().out
