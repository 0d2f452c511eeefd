"""The one experiment runner: CLI skeleton, seeding, the append-only trial log, --resume, summary.json and plots.

An experiment is an ``Experiment``: a config dataclass (loaded from its YAML, validated once), a plan (the trial
keys in order), a trial function (one key -> one or more rows of trials.csv), a summary function (rows read back
by field name -> summary fields) and optional plots. ``main(EXPERIMENT, argv)`` does the rest:

- ``--out DIR`` (required), ``--seed N`` (0), ``--config YAML`` (default: the experiment's), ``--resume``,
  ``--trial K``, ``--quick``, ``--no-plots``, ``--no-progress``, ``--quiet``, plus the experiment's own flags
  (``add_arguments``); ``configure`` applies them to the config, which is then validated again;
- DIR/trials.csv is a ``TrialLog``: each row is appended and fsynced as its trial ends, so a killed run loses
  only the trial in flight, and ``--resume`` skips the trials already recorded. A key is recorded when a row
  matches it on every key field that is also a column (usually just "trial");
- ``--trial K`` re-runs the keys whose "trial" is K into DIR/trial_K.csv and DIR/summary_trial_K.json (no plots);
- DIR/summary.json = {experiment, config, seed, software_version, load_average {start, end}, wall_s, argv, quick,
  **summarize(config, rows, meta), **finish(context, config, rows, DIR)}, NaN written as null; ``meta`` holds
  experiment, seed, args (the argparse namespace), out_dir, csv, only_trial, quick and trials_this_run;
- a trial's row values are written with ``str`` (None as ""): format them in the trial if the digits matter;
- exit code 2 with "<name>: error: ..." on bad input (nothing is started, DIR is not created), 130 on Ctrl-C,
  0 otherwise.
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np

from ros_utils.params import ConfigError, load_config, load_yaml_config, to_dict
from rovi_system.experiments.common import finite_or_none, software_version
from rovi_system.trial_log import TrialLog


@dataclasses.dataclass
class Experiment:
    name: str                   # "planning_sampling": prog name and summary["experiment"]
    description: str            # --help text
    config_type: type           # config dataclass with validate() raising ValueError naming the field
    config_path: Optional[Path]  # its default YAML (config/experiments/<name>.yaml); None: the dataclass defaults
    fieldnames: Sequence[str]   # the trials.csv header
    plan: Callable[[Any, argparse.Namespace], List[dict]]
    setup: Callable[[Any, argparse.Namespace, Path], Any]
    trial: Callable[[Any, Any, dict], Union[dict, List[dict]]]
    summarize: Callable[[Any, List[dict], dict], dict]
    plots: Optional[Callable[[Any, List[dict], Path], None]] = None
    add_arguments: Optional[Callable[[argparse.ArgumentParser], None]] = None
    configure: Optional[Callable[[Any, argparse.Namespace], Any]] = None
    report: Optional[Callable[[dict], str]] = None
    finish: Optional[Callable[[Any, Any, List[dict], Path], dict]] = None


class InputError(ValueError):
    """Bad command-line input found by the runner (an unknown --trial, a plan without keys)."""


def trial_rng(seed: int, *key: int) -> np.random.Generator:
    """The generator of one trial: ``default_rng(SeedSequence([seed, *key]))``."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), *(int(k) for k in key)]))


def read_rows(path) -> List[dict]:
    """The rows of a trials.csv as dicts of strings, by field name."""
    with Path(path).open(newline="") as handle:
        return list(csv.DictReader(handle))


def number(row: dict, field: str) -> float:
    """``float(row[field])``; an empty cell is NaN. A missing column raises KeyError naming it."""
    if field not in row:
        raise KeyError(f"row has no column '{field}' (columns: {sorted(row)})")
    value = row[field]
    return math.nan if value in ("", None) else float(value)


def build_parser(experiment: Experiment) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=experiment.name, description=experiment.description,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="output folder (trials.csv, summary.json, plots)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    parser.add_argument("--config", type=Path, default=None,
                        help=f"experiment YAML (default {experiment.config_path or 'the built-in defaults'})")
    parser.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    parser.add_argument("--trial", type=int, default=None,
                        help="re-run exactly trial K (written to trial_K.csv and summary_trial_K.json)")
    parser.add_argument("--quick", action="store_true", help="a reduced protocol (minutes, for smoke tests)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--quiet", action="store_true", help="no progress bar and no table at the end")
    if experiment.add_arguments is not None:
        experiment.add_arguments(parser)
    return parser


def load_experiment_config(experiment: Experiment, path: Optional[Path]):
    """The experiment's config from ``path`` (default its own YAML), validated; ConfigError names file and field."""
    path = path or experiment.config_path
    if path is None:
        return load_config(experiment.config_type, {}, f"{experiment.name} defaults")
    return load_yaml_config(experiment.config_type, path)


def _identity(key: dict, fieldnames: Sequence[str]) -> tuple:
    return tuple((f, str(key[f])) for f in key if f in fieldnames)


def _is_recorded(key: dict, recorded_rows: List[dict], fieldnames: Sequence[str]) -> bool:
    identity = _identity(key, fieldnames)
    return any(all(row.get(f, "") == v for f, v in identity) for row in recorded_rows)


class Progress:
    """A one-line progress bar on stderr (no dependency): done/total, successes, rate, ETA."""

    def __init__(self, total: int, enabled: bool, stream=sys.stderr):
        self.total, self.enabled, self.stream = total, enabled, stream
        self.done = self.ok = 0
        self.t0 = time.perf_counter()

    def update(self, success: bool, label: str) -> None:
        self.done += 1
        self.ok += bool(success)
        if not self.enabled:
            return
        width = 30
        filled = int(width * self.done / max(self.total, 1))
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / self.done * (self.total - self.done)
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} "
                          f"ok {self.ok} ({100.0 * self.ok / self.done:.0f} %) {label:<28} ETA {eta:5.0f} s")
        self.stream.flush()
        if self.done == self.total:
            self.stream.write("\n")


def _row_ok(row: dict) -> bool:
    return str(row.get("success", "1")) in ("1", "True", "true")


def _label(key: dict) -> str:
    return " ".join(f"{k}={v}" for k, v in key.items())


def _prepare(experiment: Experiment, args: argparse.Namespace):
    """Config, the keys to run and the file names; raises ValueError / ConfigError on bad input."""
    config = load_experiment_config(experiment, args.config)
    if experiment.configure is not None:
        config = experiment.configure(config, args) or config
        validate = getattr(config, "validate", None)
        if callable(validate):
            validate()
    keys = list(experiment.plan(config, args))
    if any("trial" not in key for key in keys):
        raise InputError("every planned trial key needs a 'trial' field")
    if args.trial is not None:
        keys = [key for key in keys if int(key["trial"]) == args.trial]
        if not keys:
            raise InputError(f"--trial {args.trial} is not in the plan")
    return config, keys


def _close(context) -> None:
    close = getattr(context, "close", None)
    if callable(close):
        close()


def main(experiment: Experiment, argv=None) -> int:
    """Run (or resume) ``experiment`` with the command line ``argv``; returns the exit code."""
    parser = build_parser(experiment)
    args = parser.parse_args(argv)
    start_load = list(os.getloadavg())
    t_start = time.perf_counter()
    single = args.trial is not None
    csv_name = f"trial_{args.trial}.csv" if single else "trials.csv"
    summary_name = f"summary_trial_{args.trial}.json" if single else "summary.json"
    try:
        config, keys = _prepare(experiment, args)
        out = Path(args.out)
        if single:
            (out / csv_name).unlink(missing_ok=True)     # a re-run of one trial replaces its previous re-run
        elif not args.resume and (out / csv_name).exists() and (out / csv_name).stat().st_size > 0:
            raise FileExistsError(f"{out / csv_name} exists: pass --resume to continue it, or choose another --out")
        context = experiment.setup(config, args, out)
    except (ConfigError, ValueError, FileExistsError) as error:
        print(f"{experiment.name}: error: {error}", file=sys.stderr)
        return 2
    try:
        log = TrialLog(out / csv_name, experiment.fieldnames, resume=args.resume and not single)
    except (ValueError, FileExistsError) as error:
        _close(context)
        print(f"{experiment.name}: error: {error}", file=sys.stderr)
        return 2
    recorded = log.rows()
    todo = [key for key in keys if not _is_recorded(key, recorded, experiment.fieldnames)]
    bar = Progress(len(todo), enabled=not (args.quiet or args.no_progress) and sys.stderr.isatty())
    extra: Dict[str, Any] = {}
    try:
        for key in todo:
            produced = experiment.trial(context, config, key)
            rows = [produced] if isinstance(produced, dict) else list(produced)
            for row in rows:
                log.append(row)
            bar.update(all(_row_ok(r) for r in rows), _label(key))
        rows = log.rows()
        if experiment.finish is not None and not single:
            extra = experiment.finish(context, config, rows, out) or {}
    except KeyboardInterrupt:
        print(f"\n{experiment.name}: interrupted; {len(log.rows())} rows are in {log.path} (--resume continues)",
              file=sys.stderr)
        return 130
    finally:
        _close(context)
    meta = {"experiment": experiment.name, "seed": args.seed, "args": args, "out_dir": out, "csv": csv_name,
            "only_trial": args.trial, "quick": args.quick, "trials_this_run": len(todo)}
    summary = {"experiment": experiment.name, "config": to_dict(config), "seed": args.seed,
               "software_version": software_version(),
               "load_average": {"start": start_load, "end": list(os.getloadavg())},
               "wall_s": time.perf_counter() - t_start, "argv": list(sys.argv[1:] if argv is None else argv),
               "quick": args.quick}
    summary.update(experiment.summarize(config, rows, meta))
    summary.update(extra)
    (out / summary_name).write_text(json.dumps(finite_or_none(summary), indent=2, default=str))
    if experiment.plots is not None and not args.no_plots and not single:
        experiment.plots(config, rows, out)
    if experiment.report is not None and not args.quiet:
        print(experiment.report(summary))
    print(f"results in {out}")
    return 0
