"""The pick_and_place experiment on the runner, without physics: flags -> config, the plan, and a campaign whose
trials are faked (rows by field name into summary.json, --resume, --trial K)."""
import dataclasses
import json

import pytest

from rovi_system.experiments import pick_and_place as pp
from rovi_system.experiments import runner


def _args(*argv):
    return runner.build_parser(pp.EXPERIMENT).parse_args(["--out", "unused", *argv])


def _configured(*argv):
    args = _args(*argv)
    return pp.configure(runner.load_experiment_config(pp.EXPERIMENT, None), args), args


def test_plan_is_scenario_by_trial_and_quick_reduces_it():
    config, args = _configured("--trials", "2")
    assert pp.plan(config, args) == [{"scenario": f"pick_location_{i}", "trial": k} for i in range(3) for k in (0, 1)]
    config, args = _configured("--trial", "1", "--trials", "2", "--scenario", "scenarios/pick_location_1.yaml")
    assert pp.plan(config, args) == [{"scenario": "pick_location_1", "trial": k} for k in (0, 1)]  # the runner picks K
    assert _configured("--quick")[0].trials == 2 and _configured("--quick", "--random-poses")[0].trials == 3
    config, _ = _configured("--gt-pose", "--missing-object", "3,1")
    assert config.campaign.pipeline.estimator == "ground_truth" and config.campaign.missing_object_trials == [1, 3]
    with pytest.raises(ValueError, match="--trials"):
        _configured("--trials", "0")


class FakeContext:
    def __init__(self):
        self.closed = False

    def close(self):
        self.closed = True


def _fake_trial(context, config, key):
    row = {k: "" for k in pp.FIELDS}
    row.update(scenario=key["scenario"], trial=key["trial"], estimator="ransac", success=int(key["trial"] != 1),
               failed_phase="" if key["trial"] != 1 else "plan_pick",
               failed_reason="" if key["trial"] != 1 else "TIMEOUT", xy_error_m=0.002, wall_s=3.0, sim_s=10.0,
               rss_mb=300.0, contacts=0)
    return row


def test_campaign_on_the_runner_with_faked_trials(tmp_path, capsys):
    experiment = dataclasses.replace(pp.EXPERIMENT, setup=lambda config, args, out: FakeContext(), trial=_fake_trial)
    out = tmp_path / "out"
    argv = ["--out", str(out), "--trials", "3", "--scenario", "scenarios/pick_location_1.yaml", "--no-plots"]
    assert runner.main(experiment, argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    s = summary["per_scenario"]["pick_location_1"]
    assert (s["trials"], s["successes"]) == (3, 2) and s["failures_by_phase"] == {"plan_pick": 1}
    assert s["failures_by_reason"] == {"TIMEOUT": 1}
    assert summary["reference"]["pick_location_1"]["success"] == 28 and summary["label"] == "vision"
    assert summary["config"]["campaign"]["pipeline"]["estimator"] == "ransac" and summary["config"]["trials"] == 3
    assert "pick_location_1" in capsys.readouterr().out                       # the table at the end
    assert runner.main(experiment, argv + ["--trial", "2"]) == 0
    assert json.loads((out / "summary_trial_2.json").read_text())["overall"]["trials"] == 1
    assert runner.main(experiment, argv) == 2                                 # trials.csv exists: --resume


def test_print_scene_prints_a_trials_scene_and_runs_nothing(tmp_path, capsys):
    import yaml
    out = tmp_path / "never"
    argv = ["--scenario", "scenarios/pick_location_1.yaml", "--random-poses", "--random-layout", "--trial", "2",
            "--kinect-depth-sigma", "0.004", "--print-scene", "--out", str(out)]
    assert pp.main(argv) == 0
    scenes = yaml.safe_load(capsys.readouterr().out)
    assert not out.exists()
    assert len(scenes) == 1 and scenes[0]["scenario"] == "pick_location_1" and scenes[0]["trial"] == 2
    assert [o["name"] for o in scenes[0]["obstacles"]][:3] == ["crate1", "coffecan1", "mug1"]
    assert scenes[0]["noise"]["kinect_depth_sigma_m"] == 0.004
    again = pp.main(argv[:-2])                  # no --out needed; the same scene
    assert again == 0 and yaml.safe_load(capsys.readouterr().out) == scenes
    scene = pp.campaign_scene(_configured(*argv[:-3])[0], pp.load_scenario(pp.resolve_scenario_path(argv[1])), 2, 0)
    assert scenes[0]["object"]["x"] == round(float(scene.world_T_obj[0, 3]), 6)
    assert pp.main(["--print-scene", "--kinect-depth-sigma", "1.0"]) == 2
    assert "--kinect-depth-sigma must be in" in capsys.readouterr().err
