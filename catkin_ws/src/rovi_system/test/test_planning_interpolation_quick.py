"""planning_interpolation --quick on the experiment runner: trials.csv holds the timed planning calls in the seed's
order, the Table 3 durations are reproduced from the original starts, summary.json and the extra CSVs are written,
and --resume of a finished run plans nothing again."""
import dataclasses
import json

import pytest

from rovi_system.experiments import planning_interpolation as pi
from rovi_system.experiments.runner import read_rows

pytest.importorskip("ur5_dynamics", reason="ur5_dynamics is not built: no FK/IK for the home start")


def test_quick_run_writes_summary_and_tables(tmp_path, capsys):
    out = tmp_path / "run"
    assert pi.main(["--out", str(out), "--quick", "--no-plots", "--seed", "3"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["experiment"] == "planning_interpolation" and summary["seed"] == 3
    assert summary["config"]["repetitions"] == 3 and summary["table3_reproduced"] is True
    rows = read_rows(out / "trials.csv")
    assert len(rows) == 3 * 2 * 2 * len(summary["config"]["pick_locations_m"])
    assert [int(r["run_position"]) for r in rows] == list(range(len(rows)))
    order = pi.cases.run_order(dataclasses.replace(pi.load_config(), repetitions=3), seed=3)
    assert [(int(r["pick_index"]), r["start"], r["method"], int(r["repetition"])) for r in rows] == [
        (k["pick_index"], k["start"], k["method"], k["repetition"]) for k in order]
    for name in ("plan.csv", "waypoints.csv", "samples.csv", "joints.csv", "execution.csv"):
        assert (out / name).is_file(), name
    assert summary["feasibility"]["status"] == "not_run"          # --quick: no feasibility study
    assert set(summary["sim_execution"]) == set(summary["config"]["sim_scenes"])
    assert "Table 3 reproduced" in capsys.readouterr().out
    before = (out / "trials.csv").read_bytes()
    again = ["--out", str(out), "--quick", "--no-plots", "--seed", "3", "--resume", "--quiet"]
    assert pi.main(again + ["--no-execute"]) == 2                  # another campaign: refused, naming the flag
    assert "field 'flags.no_execute'" in capsys.readouterr().err
    assert pi.main(again) == 0                                     # the same one: nothing planned again
    assert (out / "trials.csv").read_bytes() == before


def test_bad_flag_value_is_an_input_error(tmp_path, capsys):
    assert pi.main(["--out", str(tmp_path / "bad"), "--repetitions", "0"]) == 2
    assert "planning_interpolation: error: --repetitions must be >= 1" in capsys.readouterr().err
