"""DIR/campaign.json (issue 12, item 2): written before the first trial, and --resume refuses a campaign that
differs from it (exit 2, naming the field) without touching trials.csv or campaign.json. The pick_and_place
experiment on the runner, its trials faked (no physics)."""
import dataclasses
import hashlib
import json
import shutil
from pathlib import Path

import pytest

from rovi_system.experiments import pick_and_place as pp
from rovi_system.experiments import runner

PACKAGE = Path(__file__).resolve().parents[1]


class FakeContext:
    def close(self):
        pass


def _fake_trial(context, config, key):
    row = {k: "" for k in pp.FIELDS}
    row.update(scenario=key["scenario"], trial=key["trial"], estimator=config.campaign.pipeline.estimator,
               success=1, xy_error_m=0.002, wall_s=3.0, sim_s=10.0, rss_mb=300.0, contacts=0)
    return row


EXPERIMENT = dataclasses.replace(pp.EXPERIMENT, setup=lambda config, args, out: FakeContext(), trial=_fake_trial)


def _hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def campaign(tmp_path):
    """A finished 2-trial campaign on a copy of pick_location_1.yaml: (out, scenario copy, its argv)."""
    scenario = tmp_path / "pick_location_1.yaml"
    shutil.copy(PACKAGE / "scenarios" / "pick_location_1.yaml", scenario)
    out = tmp_path / "out"
    argv = ["--out", str(out), "--trials", "2", "--scenario", str(scenario), "--no-plots", "--quiet", "--seed", "1"]
    assert runner.main(EXPERIMENT, argv) == 0
    return out, scenario, argv


def test_manifest_records_what_made_the_rows(campaign):
    out, scenario, _ = campaign
    manifest = json.loads((out / "campaign.json").read_text())
    assert manifest["experiment"] == "pick_and_place" and manifest["seed"] == 1
    assert manifest["scenarios"] == [{"name": "pick_location_1", "sha256": _hash(scenario)}]
    assert manifest["estimator"] == "ransac" and manifest["plan_size"] == 2
    assert manifest["flags"]["trials"] == 2 and manifest["flags"]["gt_pose"] is False
    for ignored in ("out", "resume", "trial", "quiet", "no_plots", "verbose", "scenario"):
        assert ignored not in manifest["flags"]
    assert manifest["config"]["trials"] == 2 and len(manifest["config_sha256"]) == 64
    assert manifest["fieldnames"] == (out / "trials.csv").read_text().splitlines()[0].split(",")
    assert manifest["info"]["software_version"]


def _replace(argv, flag, value):
    argv = list(argv)
    argv[argv.index(flag) + 1] = value
    return argv


def _append_comment(path: Path) -> None:
    """The same scenario, other bytes: the manifest hashes the file as it is."""
    path.write_text(path.read_text() + "# edited\n")


@pytest.mark.parametrize("change, field", [
    (lambda argv, scenario: _replace(argv, "--seed", "0"), "seed"),
    (lambda argv, scenario: _replace(argv, "--trials", "3"), "flags.trials"),
    (lambda argv, scenario: argv + ["--gt-pose"], "flags.gt_pose"),
    (lambda argv, scenario: _append_comment(scenario) or argv, "scenarios[0].sha256"),
])
def test_resume_refuses_another_campaign_naming_the_field(campaign, capsys, change, field):
    out, scenario, argv = campaign
    before = (_hash(out / "trials.csv"), _hash(out / "campaign.json"))
    capsys.readouterr()
    assert runner.main(EXPERIMENT, change(argv, scenario) + ["--resume"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"pick_and_place: error: cannot resume {out}: field '{field}' is ")
    assert "in campaign.json but" in err and "Traceback" not in err
    assert (_hash(out / "trials.csv"), _hash(out / "campaign.json")) == before


def test_resume_message_quotes_both_values(campaign, capsys):
    out, _, argv = campaign
    capsys.readouterr()
    assert runner.main(EXPERIMENT, _replace(argv, "--seed", "0") + ["--resume"]) == 2
    assert "field 'seed' is 1 in campaign.json but 0 now" in capsys.readouterr().err


def test_resume_of_the_same_campaign_is_accepted(campaign):
    out, _, argv = campaign
    before = _hash(out / "trials.csv")
    assert runner.main(EXPERIMENT, argv + ["--resume", "-v"]) == 0               # -v changes no row
    assert _hash(out / "trials.csv") == before


def test_resume_refuses_a_folder_without_manifest(campaign, capsys):
    out, _, argv = campaign
    (out / "campaign.json").unlink()
    before = _hash(out / "trials.csv")
    capsys.readouterr()
    assert runner.main(EXPERIMENT, argv + ["--resume"]) == 2
    err = capsys.readouterr().err
    assert "no campaign.json" in err and "another --out" in err
    assert _hash(out / "trials.csv") == before and not (out / "campaign.json").exists()


def test_single_trial_rerun_changes_neither_manifest_nor_trials(campaign, capsys):
    out, _, argv = campaign
    before = (_hash(out / "trials.csv"), _hash(out / "campaign.json"))
    assert runner.main(EXPERIMENT, argv + ["--trial", "1"]) == 0
    assert (out / "trial_1.csv").exists()
    assert (_hash(out / "trials.csv"), _hash(out / "campaign.json")) == before
    capsys.readouterr()
    assert runner.main(EXPERIMENT, _replace(argv, "--seed", "5") + ["--trial", "1"]) == 0    # a diagnosis re-run
    assert "note: this re-run of trial 1 differs" in capsys.readouterr().err                 # ...is said to differ
    assert (_hash(out / "trials.csv"), _hash(out / "campaign.json")) == before


def test_a_new_campaign_writes_its_manifest_before_the_first_trial(tmp_path):
    seen = []

    def trial(context, config, key):
        seen.append(json.loads((out / "campaign.json").read_text())["seed"])
        return _fake_trial(context, config, key)

    out = tmp_path / "out"
    experiment = dataclasses.replace(EXPERIMENT, trial=trial)
    argv = ["--out", str(out), "--trials", "1", "--scenario", "scenarios/pick_location_1.yaml", "--seed", "7",
            "--no-plots", "--quiet"]
    assert runner.main(experiment, argv) == 0
    assert seen == [7]
