"""rovi_system.experiments.runner on a toy experiment: rows appended and fsynced, --resume, --trial, summary.json,
bad-config exit codes and --no-plots."""
import dataclasses
import json
import math

import numpy as np
import pytest

from rovi_system.experiments import runner


@dataclasses.dataclass
class ToyConfig:
    trials: int = 4
    scale: float = 1.0

    def validate(self):
        if self.trials < 1:
            raise ValueError(f"trials must be >= 1, got {self.trials}")


class Context:
    def __init__(self):
        self.calls, self.closed = [], False

    def close(self):
        self.closed = True


CONTEXTS = []


def _setup(config, args, out_dir):
    CONTEXTS.append(Context())
    return CONTEXTS[-1]


def _trial(context, config, key):
    context.calls.append(key["trial"])
    if getattr(context, "interrupt_at", None) == key["trial"]:
        raise KeyboardInterrupt
    value = config.scale * runner.trial_rng(context.seed, key["trial"]).uniform()
    return {"trial": key["trial"], "success": int(key["trial"] % 2 == 0), "value": value, "note": ""}


def _summarize(config, rows, meta):
    return {"n": len(rows), "mean_value": float(np.mean([runner.number(r, "value") for r in rows])),
            "note_values": [runner.number(r, "note") for r in rows], "quick_seen": meta["quick"]}


def _plots(config, rows, out_dir):
    (out_dir / "toy.png").write_bytes(b"png")


def _configure(config, args):
    if args.quick:
        config.trials = 2
    return config


def _setup_seeded(config, args, out_dir):
    context = _setup(config, args, out_dir)
    context.seed = args.seed
    context.interrupt_at = args.interrupt_at
    return context


def _add_arguments(parser):
    parser.add_argument("--interrupt-at", type=int, default=None)


def make_experiment(tmp_path, yaml_text="trials: 4\nscale: 2.0\n"):
    path = tmp_path / "toy.yaml"
    path.write_text(yaml_text)
    return runner.Experiment(name="toy", description="a toy experiment", config_type=ToyConfig, config_path=path,
                             fieldnames=["trial", "success", "value", "note"],
                             plan=lambda config, args: [{"trial": k} for k in range(config.trials)],
                             setup=_setup_seeded, trial=_trial, summarize=_summarize, plots=_plots,
                             add_arguments=_add_arguments, configure=_configure,
                             report=lambda summary: f"toy: {summary['n']} rows", manifest_ignore=("interrupt_at",))


def test_rows_summary_and_plots(tmp_path, capsys):
    experiment = make_experiment(tmp_path)
    out = tmp_path / "out"
    assert runner.main(experiment, ["--out", str(out), "--seed", "3"]) == 0
    rows = runner.read_rows(out / "trials.csv")
    assert [r["trial"] for r in rows] == ["0", "1", "2", "3"]
    expected = 2.0 * runner.trial_rng(3, 1).uniform()
    assert runner.number(rows[1], "value") == pytest.approx(expected)
    assert math.isnan(runner.number(rows[0], "note"))
    with pytest.raises(KeyError, match="bogus"):
        runner.number(rows[0], "bogus")
    summary = json.loads((out / "summary.json").read_text())
    for field in ("experiment", "config", "seed", "software_version", "load_average", "wall_s", "argv"):
        assert field in summary
    assert summary["experiment"] == "toy" and summary["seed"] == 3 and summary["config"] == {"trials": 4, "scale": 2.0}
    assert len(summary["load_average"]["start"]) == 3 and summary["wall_s"] >= 0
    assert summary["n"] == 4 and summary["note_values"] == [None] * 4     # NaN -> null
    assert (out / "toy.png").exists() and "toy: 4 rows" in capsys.readouterr().out
    assert CONTEXTS[-1].closed


def test_existing_output_needs_resume_and_resume_skips_recorded_trials(tmp_path, capsys):
    experiment = make_experiment(tmp_path)
    out = tmp_path / "out"
    assert runner.main(experiment, ["--out", str(out), "--interrupt-at", "2", "--no-plots"]) == 130
    assert CONTEXTS[-1].closed and "--resume" in capsys.readouterr().err
    assert [r["trial"] for r in runner.read_rows(out / "trials.csv")] == ["0", "1"]   # the trial in flight: lost
    assert runner.main(experiment, ["--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert runner.main(experiment, ["--out", str(out), "--resume", "--no-plots"]) == 0
    assert CONTEXTS[-1].calls == [2, 3]
    assert [r["trial"] for r in runner.read_rows(out / "trials.csv")] == ["0", "1", "2", "3"]
    assert not (out / "toy.png").exists()                                   # --no-plots


def test_single_trial_rerun_is_identical(tmp_path):
    experiment = make_experiment(tmp_path)
    out = tmp_path / "out"
    assert runner.main(experiment, ["--out", str(out), "--quiet"]) == 0
    assert runner.main(experiment, ["--out", str(out), "--trial", "2", "--quiet"]) == 0
    assert CONTEXTS[-1].calls == [2]
    again = runner.read_rows(out / "trial_2.csv")
    assert again == [runner.read_rows(out / "trials.csv")[2]]
    assert json.loads((out / "summary_trial_2.json").read_text())["n"] == 1
    assert runner.main(experiment, ["--out", str(out), "--trial", "9"]) == 2


def test_quick_reaches_configure(tmp_path):
    out = tmp_path / "out"
    assert runner.main(make_experiment(tmp_path), ["--out", str(out), "--quick", "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n"] == 2 and summary["quick_seen"] and summary["config"]["trials"] == 2


@pytest.mark.parametrize("text, field", [("trials: 0\n", "trials"), ("scale: fast\n", "scale"),
                                         ("bogus: 1\n", "bogus"), ("trials: [1\n", "invalid YAML")])
def test_bad_config_exits_2_naming_file_and_field(tmp_path, capsys, text, field):
    experiment = make_experiment(tmp_path)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    out = tmp_path / "out"
    assert runner.main(experiment, ["--out", str(out), "--config", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("toy: error: ") and str(bad) in err and field in err
    assert not out.exists()                                               # nothing started
