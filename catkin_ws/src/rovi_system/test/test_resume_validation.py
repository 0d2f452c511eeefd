"""--resume checks the rows it continues, and bad command-line input is exit 2 before anything starts (issue 12,
items 2 and 4): a torn last row is dropped and its trial re-run, every other row kept byte for byte; a malformed row
before the last is exit 2 naming its line; --trial outside the plan, a seed that is not a uint32, an --out that
cannot be written and a scenario that is a folder are exit 2 naming what is wrong, and change nothing recorded.
The pick_and_place experiment on the runner, its trials faked (no physics)."""
import dataclasses
import hashlib
import os
from pathlib import Path

import pytest

from rovi_system.experiments import pick_and_place as pp
from rovi_system.experiments import runner

RUNS = []


class FakeContext:
    def __init__(self):
        self.trials = []
        RUNS.append(self)

    def close(self):
        pass


def _fake_trial(context, config, key):
    context.trials.append((key["scenario"], key["trial"]))
    row = {k: "" for k in pp.FIELDS}
    row.update(scenario=key["scenario"], trial=key["trial"], estimator="ransac", success=1, xy_error_m=0.002,
               wall_s=3.0, sim_s=10.0, rss_mb=300.0, contacts=0, message="placed, jaw gap 71.0 mm")
    return row


EXPERIMENT = dataclasses.replace(pp.EXPERIMENT, setup=lambda config, args, out: FakeContext(), trial=_fake_trial)


def _argv(out, *more):
    return ["--out", str(out), "--trials", "3", "--scenario", "scenarios/pick_location_1.yaml", "--no-plots",
            "--quiet", *map(str, more)]


def _hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def campaign(tmp_path):
    """A finished 3-trial campaign: (out, the bytes of its trials.csv, the byte offset where each line starts)."""
    out = tmp_path / "out"
    assert runner.main(EXPERIMENT, _argv(out)) == 0
    data = (out / "trials.csv").read_bytes()
    starts = [0] + [i + 1 for i, b in enumerate(data) if b == ord("\n")][:-1]
    return out, data, starts


def _trials(out):
    return [(r["scenario"], r["trial"]) for r in runner.read_rows(out / "trials.csv")]


@pytest.mark.parametrize("cut", ["mid-line", "after the scenario name", "after the scenario name, line ended",
                                 "last value cut, no line break"])
def test_a_torn_last_row_is_dropped_and_its_trial_runs_again(campaign, capsys, cut):
    out, data, starts = campaign
    last = starts[-1]                                       # line 4: trial 2
    torn = {"mid-line": data[:last + (len(data) - last) // 2],
            "after the scenario name": data[:last] + b"pick_location_1",
            "after the scenario name, line ended": data[:last] + b"pick_location_1\r\n",
            "last value cut, no line break": data[:-3]}[cut]
    (out / "trials.csv").write_bytes(torn)
    capsys.readouterr()
    assert runner.main(EXPERIMENT, _argv(out, "--resume")) == 0
    err = capsys.readouterr().err
    assert "dropped the torn last row" in err and "(line 4:" in err and "Traceback" not in err
    assert RUNS[-1].trials == [("pick_location_1", 2)]                 # only the torn trial runs again
    again = (out / "trials.csv").read_bytes()
    assert again[:last] == data[:last]                                  # rows 0 and 1 byte-identical
    assert _trials(out) == [("pick_location_1", "0"), ("pick_location_1", "1"), ("pick_location_1", "2")]


@pytest.mark.parametrize("bad", [b"garbage\r\n", b"pick_location_1,x" + b"," * (len(pp.FIELDS) - 2) + b"\r\n"])
def test_a_malformed_row_before_the_last_is_exit_2_naming_its_line(campaign, capsys, bad):
    out, data, starts = campaign
    (out / "trials.csv").write_bytes(data[:starts[2]] + bad + data[starts[3]:])     # line 3 (trial 1) broken
    before = _hash(out / "trials.csv")
    capsys.readouterr()
    assert runner.main(EXPERIMENT, _argv(out, "--resume")) == 2
    err = capsys.readouterr().err
    assert err.startswith("pick_and_place: error: ") and f"{out / 'trials.csv'}:3: malformed row" in err
    assert "Traceback" not in err and _hash(out / "trials.csv") == before


def test_trial_outside_the_plan_is_exit_2(tmp_path, campaign, capsys):
    out, _, _ = campaign
    before = (_hash(out / "trials.csv"), _hash(out / "campaign.json"))
    capsys.readouterr()
    argv = ["--out", str(out), "--trials", "1", "--scenario", "scenarios/pick_location_1.yaml", "--trial", "99"]
    assert runner.main(EXPERIMENT, argv) == 2
    assert "--trial 99: the plan has trials 0..0" in capsys.readouterr().err
    assert (_hash(out / "trials.csv"), _hash(out / "campaign.json")) == before
    assert runner.main(EXPERIMENT, _argv(tmp_path / "new", "--trial", "-1")) == 2
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("seed", ["-1", "4294967296"])
def test_seed_outside_uint32_is_exit_2_and_creates_nothing(tmp_path, capsys, seed):
    out = tmp_path / "new" / "out"
    assert runner.main(EXPERIMENT, _argv(out, "--seed", seed)) == 2
    err = capsys.readouterr().err
    assert f"--seed {seed}: must be in 0..4294967295" in err
    assert not (tmp_path / "new").exists()


def test_largest_uint32_seed_is_accepted(tmp_path):
    assert runner.main(EXPERIMENT, _argv(tmp_path / "out", "--seed", "4294967295", "--trials", "1")) == 0


def test_seed_check_changes_nothing_recorded(campaign, capsys):
    out, data, _ = campaign
    assert runner.main(EXPERIMENT, _argv(out, "--seed", "-1", "--resume")) == 2
    assert (out / "trials.csv").read_bytes() == data


@pytest.mark.parametrize("where", ["/proc/x", "a file", "below a file"])
def test_out_that_cannot_be_written_is_exit_2_naming_it(tmp_path, capsys, where):
    afile = tmp_path / "afile"
    afile.write_text("not a folder")
    out = {"/proc/x": Path("/proc/x"), "a file": afile, "below a file": afile / "out"}[where]
    started = len(RUNS)
    assert runner.main(EXPERIMENT, _argv(out)) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"pick_and_place: error: --out {out}: ") and "Traceback" not in err
    assert len(RUNS) == started and afile.read_text() == "not a folder"      # nothing started, nothing written


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_out_without_write_permission_is_exit_2(tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir(mode=0o555)
    assert runner.main(EXPERIMENT, _argv(folder)) == 2
    assert f"--out {folder}: cannot create or write it" in capsys.readouterr().err


def test_scenario_that_is_a_folder_is_exit_2(tmp_path, capsys):
    argv = ["--out", str(tmp_path / "out"), "--scenario", str(tmp_path), "--quiet"]
    assert runner.main(EXPERIMENT, argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("pick_and_place: error: ") and str(tmp_path) in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
