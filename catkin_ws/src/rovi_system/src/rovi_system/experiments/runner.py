"""The one experiment runner: CLI skeleton, seeding, the append-only trial log, --resume, summary.json and plots.

An experiment is an ``Experiment``: a config dataclass (loaded from its YAML, validated once), a plan (the trial
keys in order), a trial function (one key -> one or more rows of trials.csv), a summary function (rows read back
by field name -> summary fields) and optional plots. ``main(EXPERIMENT, argv)`` does the rest:

- ``--out DIR`` (required), ``--seed N`` (0, 0 <= N < 2**32: numpy's SeedSequence and OMPL take a uint32),
  ``--config YAML`` (default: the experiment's), ``--resume``, ``--trial K``, ``--quick``, ``--no-plots``,
  ``--no-progress``, ``--quiet``, plus the experiment's own flags (``add_arguments``); ``configure`` applies them to
  the config, which is then validated again;
- DIR/campaign.json (``manifest``) is written before the first trial: seed, scenarios and their hashes, flags,
  estimator, resolved config, plan and header. ``--resume`` refuses a campaign that differs in any of them (exit 2,
  naming the field) and a folder with rows but no campaign.json;
- DIR/trials.csv is a ``TrialLog``: a trial's rows are appended and fsynced as it ends, so a killed run loses
  only the trial in flight, and ``--resume`` skips the trials already recorded. A key is recorded when a row
  matches it on every key field that is also a column (usually just "trial"). Resume checks every row: a torn
  last row is dropped and its trial re-run, a malformed row before it is exit 2 naming its line;
- ``--trial K`` (K in the plan) re-runs the keys whose "trial" is K into DIR/trial_K.csv and DIR/summary_trial_K.json
  (no plots; campaign.json and trials.csv are left as they are);
- DIR/summary.json = {experiment, config, seed, software_version, load_average {start, end}, wall_s, argv, quick,
  **summarize(config, rows, meta), **finish(context, config, rows, DIR)}, NaN written as null; ``meta`` holds
  experiment, seed, args (the argparse namespace), out_dir, csv, only_trial, quick and trials_this_run;
- a trial's row values are written with ``str`` (None as ""): format them in the trial if the digits matter;
- ``--workers N`` / ``--ray-address ADDR`` (or RAY_ADDRESS): the trials run on Ray actors (``ray_campaign``), the
  driver appending their rows in completion order with the columns ``ray_campaign.WORKER_COLUMNS`` after the
  experiment's; without them, everything runs in this process as described here;
- exit code 2 with "<name>: error: ..." on bad input (nothing is started; DIR is not created for a bad seed,
  config or flag), 0 otherwise. Ctrl-C or SIGTERM (``stop_signals``): the trial in flight is not recorded, no
  summary or plots are written, the message says where the rows are, exit 130; a second one while the workcell
  closes exits at once (after the context's ``abort()``, if it has one).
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

from ros_utils.params import SEED_LIMIT, ConfigError, load_config, load_yaml_config, to_dict
from rovi_system.experiments import manifest, ray_campaign
from rovi_system.experiments.common import finite_or_none, software_version, write_text_atomic
from rovi_system.experiments.stop_signals import EXIT_CODE as INTERRUPTED_EXIT_CODE, StopSignals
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
    # campaign.json's experiment fields: {"scenarios": [{name, sha256}], "estimator": str, "info": {...}}
    manifest: Optional[Callable[[Any, argparse.Namespace], dict]] = None
    manifest_ignore: Sequence[str] = ()     # dests of flags that change no row (beyond manifest.NOT_FLAGS)


class InputError(ValueError):
    """Bad command-line input found by the runner (a seed out of range, an unknown --trial, a plan without keys,
    an --out that cannot be written, a --resume of another campaign)."""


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
    parser.add_argument("--seed", type=int, default=0, help="campaign seed, 0 <= N < 2**32 (default 0)")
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
    ray_campaign.add_arguments(parser)
    return parser


def campaign_fieldnames(experiment: Experiment, args: argparse.Namespace) -> List[str]:
    """The trials.csv header: the experiment's, and the worker columns in a parallel campaign."""
    extra = list(ray_campaign.WORKER_COLUMNS) if ray_campaign.requested(args) else []
    return list(experiment.fieldnames) + extra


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
    """A one-line progress bar on stderr (no dependency): done/total, successes, failures, the last trial, ETA."""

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
                          f"ok {self.ok} fail {self.done - self.ok} {label:<28} ETA {eta:5.0f} s")
        self.stream.flush()
        if self.done == self.total:
            self.stream.write("\n")


def _row_ok(row: dict) -> bool:
    return str(row.get("success", "1")) in ("1", "True", "true")


def _label(key: dict) -> str:
    return " ".join(f"{k}={v}" for k, v in key.items())


def _trial_numbers(keys: List[dict]) -> str:
    trials = sorted({int(key["trial"]) for key in keys})
    if trials == list(range(trials[0], trials[-1] + 1)):
        return f"{trials[0]}..{trials[-1]}"
    return ", ".join(map(str, trials[:10])) + (", ..." if len(trials) > 10 else "")


def _prepare(experiment: Experiment, args: argparse.Namespace):
    """Config, the whole plan and the keys to run; raises ValueError / ConfigError / OSError on bad input."""
    if ray_campaign.requested(args):
        ray_campaign.check_args(args)
    if not 0 <= args.seed < SEED_LIMIT:
        raise InputError(f"--seed {args.seed}: must be in 0..{SEED_LIMIT - 1} (seeds are uint32: numpy's "
                         f"SeedSequence, OMPL)")
    config = load_experiment_config(experiment, args.config)
    if experiment.configure is not None:
        config = experiment.configure(config, args) or config
        validate = getattr(config, "validate", None)
        if callable(validate):
            validate()
    plan = list(experiment.plan(config, args))
    if not plan or any("trial" not in key for key in plan):
        raise InputError("the plan must have trials, and every planned trial key needs a 'trial' field")
    keys = plan
    if args.trial is not None:            # the plan's range is the rule: --trial re-runs a trial of the campaign
        keys = [key for key in plan if int(key["trial"]) == args.trial]
        if not keys:
            raise InputError(f"--trial {args.trial}: the plan has trials {_trial_numbers(plan)}")
    return config, plan, keys


def _key_types(plan: List[dict], fieldnames: Sequence[str]) -> Dict[str, type]:
    """The type each key field that is a column must parse as in a recorded row (int, float or str)."""
    types: Dict[str, type] = {}
    for field, value in plan[0].items():
        if field in fieldnames:
            is_int = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
            types[field] = int if is_int else float if isinstance(value, (float, np.floating)) else str
    return types


def _writable_out(out: Path) -> None:
    """Create --out (with its parents) and prove a file can be written in it; InputError naming the path."""
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".write_probe.{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as error:
        raise InputError(f"--out {out}: cannot create or write it ({error.strerror or error})") from error


def _manifest_now(experiment: Experiment, config, args: argparse.Namespace, plan: List[dict], argv) -> dict:
    hook = experiment.manifest(config, args) if experiment.manifest is not None else {}
    flags = manifest.flag_values(args, tuple(experiment.manifest_ignore) + ray_campaign.FLAGS)
    return manifest.build(experiment.name, args.seed, to_dict(config), flags, plan,
                          campaign_fieldnames(experiment, args), hook,
                          {"software_version": software_version(), "argv": list(argv)})


def _open_campaign(experiment: Experiment, args: argparse.Namespace, out: Path, now: dict) -> None:
    """Write DIR/campaign.json for a new campaign, or check it against ``now`` for --resume (and --trial)."""
    path = out / manifest.FILE_NAME
    if args.trial is not None:            # a re-run of one trial changes neither campaign.json nor trials.csv
        recorded = manifest.read(path) if path.exists() else None
        if recorded is not None and recorded.get("fieldnames") == now["fieldnames"] + list(
                ray_campaign.WORKER_COLUMNS):
            recorded = dict(recorded, fieldnames=now["fieldnames"])   # a parallel campaign: the same trials
        found = manifest.differences(recorded, now) if recorded is not None else []
        if found:
            print(f"{experiment.name}: note: this re-run of trial {args.trial} differs from the campaign in {out}: "
                  f"{manifest.describe(found[0])}", file=sys.stderr)
        return
    csv_path = out / "trials.csv"
    has_rows = csv_path.exists() and TrialLog.has_rows(csv_path)
    if has_rows and not args.resume:
        raise FileExistsError(f"{csv_path} exists: pass --resume to continue it, or choose another --out")
    if has_rows:
        if not path.exists():
            raise InputError(f"cannot resume {out}: it has rows but no {manifest.FILE_NAME} (a run from before "
                             f"campaign manifests), so nothing says which seed, scenarios and flags made them; "
                             f"start anew with another --out")
        try:
            manifest.check(manifest.read(path), now, out)
        except manifest.ManifestMismatch as error:
            if not error.field.startswith("fieldnames"):
                raise
            raise manifest.ManifestMismatch(f"{error} (a parallel campaign's rows end with the worker columns "
                                            f"{list(ray_campaign.WORKER_COLUMNS)}: resume it with --workers or "
                                            f"--ray-address, a serial one without)", error.field) from None
        return
    manifest.write(path, now)             # a new campaign (or one that never recorded a row)


def _close(context) -> None:
    close = getattr(context, "close", None)
    if callable(close):
        close()


def _error(experiment: Experiment, error: BaseException) -> int:
    print(f"{experiment.name}: error: {error}", file=sys.stderr)
    return 2


def main(experiment: Experiment, argv=None) -> int:
    """Run (or resume) ``experiment`` with the command line ``argv``; returns the exit code."""
    parser = build_parser(experiment)
    args = parser.parse_args(argv)
    with StopSignals(experiment.name) as stop:
        try:
            return _run(experiment, args, list(sys.argv[1:] if argv is None else argv), stop)
        except KeyboardInterrupt:         # before the first trial: configuring or starting the workcell
            print(f"\n{experiment.name}: stopped by {stop.signal_name} before the first trial; no row was recorded",
                  file=sys.stderr)
            return INTERRUPTED_EXIT_CODE


def _run(experiment: Experiment, args: argparse.Namespace, argv: List[str], stop: StopSignals) -> int:
    start_load = list(os.getloadavg())
    t_start = time.perf_counter()
    single = args.trial is not None
    parallel = ray_campaign.requested(args)
    if single and ray_campaign.asked(args):
        print(f"{experiment.name}: note: --trial {args.trial} runs in this process (--workers, --ray-address and "
              f"RAY_ADDRESS are not used)", file=sys.stderr)
    csv_name = f"trial_{args.trial}.csv" if single else "trials.csv"
    summary_name = f"summary_trial_{args.trial}.json" if single else "summary.json"
    out = Path(args.out)
    fieldnames = campaign_fieldnames(experiment, args)
    try:
        config, plan, keys = _prepare(experiment, args)
        _writable_out(out)
        _open_campaign(experiment, args, out, _manifest_now(experiment, config, args, plan, argv))
        if single:
            (out / csv_name).unlink(missing_ok=True)     # a re-run of one trial replaces its previous re-run
        log = TrialLog(out / csv_name, fieldnames, resume=args.resume and not single,
                       key_types=_key_types(plan, fieldnames))
    except (ConfigError, ValueError, FileExistsError, OSError) as error:
        return _error(experiment, error)
    if log.dropped is not None:
        print(f"{experiment.name}: dropped the torn last row of {log.path} (line {log.dropped[0]}: "
              f"{log.dropped[1]}); its trial runs again", file=sys.stderr)
    pool = ray_campaign.Pool(experiment, args, out) if parallel else None
    try:
        if pool is not None:
            pool.start()          # a local Ray instance or the cluster, and the actors' contexts
            context = None
        else:
            context = experiment.setup(config, args, out)
    except (ConfigError, ValueError, FileExistsError, ray_campaign.ParallelError) as error:
        if pool is not None:
            pool.close()
        return _error(experiment, error)
    except BaseException:                 # a Ctrl-C while Ray or the actors start: leave nothing running
        if pool is not None:
            pool.close()
        raise
    recorded = log.rows()
    todo = [key for key in keys if not _is_recorded(key, recorded, experiment.fieldnames)]
    bar = Progress(len(todo), enabled=not (args.quiet or args.no_progress) and sys.stderr.isatty())

    def append(rows: List[dict]) -> None:
        with stop.deferred():             # all of a trial's rows, or none of them
            log.append_rows(rows)

    try:
        try:
            if pool is not None:
                pool.run(todo, append, bar, _label)
            for key in todo if pool is None else ():
                produced = experiment.trial(context, config, key)
                rows = [produced] if isinstance(produced, dict) else list(produced)
                append(rows)
                bar.update(all(_row_ok(r) for r in rows), _label(key))
            summary = _summary(experiment, context, config, args, log, out, argv, start_load, t_start, len(todo),
                               pool)
            if experiment.plots is not None and not args.no_plots and not single:
                experiment.plots(config, trial_rows(log), out)
            with stop.deferred():
                write_text_atomic(out / summary_name, json.dumps(finite_or_none(summary), indent=2, default=str))
        except KeyboardInterrupt:
            again = f"--trial {args.trial} re-runs it" if single else "--resume continues the campaign"
            print(f"\n{experiment.name}: stopped by {stop.signal_name}: the trial in flight is not recorded and no "
                  f"summary is written; {len(log.rows())} rows are in {log.path} ({again}); closing (press Ctrl-C "
                  f"again to exit at once)", file=sys.stderr)
            return INTERRUPTED_EXIT_CODE
        except ray_campaign.ParallelError as error:
            print(f"{experiment.name}: error: {error}; {len(log.rows())} rows are in {log.path}", file=sys.stderr)
            return 1
    finally:
        stop.shutting_down(getattr(context, "abort", None))
        _close(context)
        if pool is not None:
            pool.close()
    if experiment.report is not None and not args.quiet:
        print(experiment.report(summary))
    print(f"results in {out}")
    return 0


def trial_rows(log: TrialLog) -> List[dict]:
    """The recorded rows as the experiment's summary and plots see them: its own columns only. The worker columns of
    a parallel campaign describe the process that ran a row (a node id such as '8e644f8a576e' is no number)."""
    return [{k: v for k, v in row.items() if k not in ray_campaign.WORKER_COLUMNS} for row in log.rows()]


def _summary(experiment: Experiment, context, config, args, log: TrialLog, out: Path, argv, start_load, t_start,
             trials_this_run: int, pool: Optional["ray_campaign.Pool"] = None) -> dict:
    rows = trial_rows(log)
    single = args.trial is not None
    extra = {}
    if experiment.finish is not None and not single:     # a parallel campaign's context lives in its actors
        extra = (pool.finish(rows) if pool is not None else experiment.finish(context, config, rows, out)) or {}
    meta = {"experiment": experiment.name, "seed": args.seed, "args": args, "out_dir": out, "csv": log.path.name,
            "only_trial": args.trial, "quick": args.quick, "trials_this_run": trials_this_run}
    summary = {"experiment": experiment.name, "config": to_dict(config), "seed": args.seed,
               "software_version": software_version(),
               "load_average": {"start": start_load, "end": list(os.getloadavg())},
               "wall_s": time.perf_counter() - t_start, "argv": list(argv), "quick": args.quick}
    summary.update(experiment.summarize(config, rows, meta))
    summary.update(extra)
    if pool is not None:
        summary["parallel"] = pool.report()
    return summary
