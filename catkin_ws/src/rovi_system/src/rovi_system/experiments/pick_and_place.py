"""pick_and_place: the report's binomial experiment (§5.2) on the vision-based pipeline.

For each scenario (pick location), N trials of the whole pipeline run in the in-process workcell (bullet_sim,
real_time_factor 0). Each trial's row is appended to trials.csv as soon as it ends (fsync), so a killed run loses
nothing and --resume continues it. summary.json holds, per location and overall: the success rate with its Wilson
95 % interval, the xy error (mean/std/median) of the successes and of every measured trial, failure counts by phase,
robot-obstacle contacts, wall time per trial and the process RSS over the run; plots follow the report's Fig. 22.

Seeding: trial K of scenario S takes its random pose and its sensor noise from SeedSequence([seed, S.seed, K]), so
--trial K re-runs exactly that scene, with the same RANSAC seed (the campaign seed; retries vary the parameters).
Motions are deterministic functions of the arm state (straight joint lines, the carry, straight TCP lines), except
where OMPL is the fallback (a blocked pick approach or way home): OMPL seeds its sampler once per process
(ompl::RNG::setSeed, config planner.seed), so there a re-run may take another, equally valid path. The physics is
not bit-identical either: a campaign re-uses one pybullet world, and its contact caches carry over from trial to
trial, so a re-run lands within a fraction of a millimetre of the campaign's trial, not on it.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from ros_utils.params import ConfigError, load_yaml_config, to_dict
from rovi_system.pipeline.config import PipelineConfig, load_pipeline_config, package_dir
from rovi_system.pipeline.phases import PHASES
from rovi_system.scenario import Scenario, ScenarioError, load_scenario
from rovi_system.stats import describe, wilson_interval
from rovi_system.trial_log import TrialLog
from rovi_system.experiments.common import software_version

FIELDS = (["scenario", "trial", "estimator", "success", "failed_phase", "message", "pick_x_m", "pick_y_m",
           "pick_yaw_rad", "est_found", "est_x_m", "est_y_m", "est_yaw_rad", "est_xy_error_m", "est_yaw_error_rad",
           "est_fitness", "final_x_m", "final_y_m", "xy_error_m", "tilt_rad", "grasp_width_m",
           "max_tracking_error_rad", "contacts", "contact_detail", "wall_s", "sim_s", "planning_wall_s", "rss_mb"]
          + [f"t_{phase}_s" for phase in PHASES])


@dataclasses.dataclass
class Reference:
    success: List[int]
    trials: List[int]
    xy_error_successes_mean_m: List[float]
    xy_error_successes_std_m: List[float]
    xy_error_report_all_mean_m: float
    xy_error_report_all_std_m: float


@dataclasses.dataclass
class Targets:
    success_rate_per_location: float = 0.98
    success_rate_random: float = 0.95
    xy_error_mean_m: float = 0.005
    robot_obstacle_contacts: int = 0
    wall_per_trial_s: float = 10.0
    rss_growth: float = 0.10


@dataclasses.dataclass
class ExperimentConfig:
    reference: Reference
    trials: int = 30
    scenarios: List[str] = dataclasses.field(default_factory=list)
    random_pick_area_m: Tuple[float, float, float, float] = (0.10, 0.525, 0.96, 1.14)   # see pick_area
    random_pick_margin_m: float = 0.0
    targets: Targets = dataclasses.field(default_factory=Targets)

    def validate(self):
        if self.trials < 1:
            raise ValueError(f"trials must be >= 1, got {self.trials}")
        x0, x1, y0, y1 = self.random_pick_area_m
        if not (x0 < x1 and y0 < y1):
            raise ValueError(f"random_pick_area_m must be [x_min, x_max, y_min, y_max], got {self.random_pick_area_m}")


def default_experiment_config_path() -> Path:
    return package_dir() / "config" / "experiments" / "pick_and_place.yaml"


def rss_mb() -> float:
    """Resident set size of this process [MiB] (Linux /proc)."""
    try:
        with open("/proc/self/status") as handle:
            for line in handle:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return math.nan


def trial_seed(seed: int, scenario: Scenario, trial: int) -> np.random.SeedSequence:
    return np.random.SeedSequence([int(seed), int(scenario.seed), int(trial)])


def trial_scene(scenario: Scenario, trial: int, seed: int, random_poses: bool, area, margin_m: float,
                object_present: bool = True):
    """The scene of trial ``trial``: the scenario's pose, or a random one (uniform over ``area``, random yaw)."""
    from rovi_system.pipeline.scene import random_pick_pose, scene_from_scenario
    sequence = trial_seed(seed, scenario, trial)
    pose_rng = np.random.default_rng(sequence.spawn(1)[0])
    pose = random_pick_pose(pose_rng, area, margin_m) if random_poses else None
    noise_seed = int(sequence.generate_state(1)[0])
    return scene_from_scenario(scenario, pose, object_present, noise_seed)


def _fmt(value, digits=6):
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, float):
        return "" if not math.isfinite(value) else f"{value:.{digits}g}"
    return str(value)


def trial_row(scenario_name: str, result, scene) -> Dict[str, str]:
    est = result.estimate
    pick = scene.world_T_obj
    from ros_utils import transforms as tf
    row = {
        "scenario": scenario_name, "trial": result.trial,
        "estimator": result.estimator if result.estimator != "ground_truth" else "ground_truth (diagnosis)",
        "success": result.success, "failed_phase": result.failed_phase, "message": result.message.replace("\n", " "),
        "pick_x_m": float(pick[0, 3]) if pick is not None else None,
        "pick_y_m": float(pick[1, 3]) if pick is not None else None,
        "pick_yaw_rad": tf.yaw_of(pick) if pick is not None else None,
        "est_found": bool(est.found) if est is not None else None,
        "est_x_m": est.x_m if est is not None and est.found else None,
        "est_y_m": est.y_m if est is not None and est.found else None,
        "est_yaw_rad": est.yaw_rad if est is not None and est.found else None,
        "est_xy_error_m": result.estimate_xy_error_m, "est_yaw_error_rad": result.estimate_yaw_error_rad,
        "est_fitness": est.fitness if est is not None else None,
        "final_x_m": float(result.final_world_T_obj[0, 3]) if result.final_world_T_obj is not None else None,
        "final_y_m": float(result.final_world_T_obj[1, 3]) if result.final_world_T_obj is not None else None,
        "xy_error_m": result.xy_error_m, "tilt_rad": result.tilt_rad, "grasp_width_m": result.grasp_width_m,
        "max_tracking_error_rad": result.max_tracking_error_rad, "contacts": result.contact_count,
        "contact_detail": ";".join(sorted({f"{c.robot_link}-{c.model}" for c in result.contacts})),
        "wall_s": result.wall_s, "sim_s": result.sim_s, "rss_mb": rss_mb(),
    }
    for record in result.phases:
        key = f"t_{record.phase}_s"
        row[key] = float(row.get(key) or 0.0) + record.wall_s
    return {k: _fmt(v) for k, v in row.items()}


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



def run_campaign(scenarios: List[Scenario], trials: int, seed: int, out_dir, *, pipeline: PipelineConfig,
                 experiment: ExperimentConfig, random_poses: bool = False, only_trial: Optional[int] = None,
                 resume: bool = False, missing_object_trials=(), progress: bool = False, with_plots: bool = True,
                 workcell=None, log=None) -> dict:
    """Run (or resume) the campaign and write trials.csv, summary.json and the plots to ``out_dir``."""
    from rovi_system.pipeline.pick_and_place import PickAndPlace
    from rovi_system.pipeline.sim_workcell import SimWorkcell

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_name = "trials.csv" if only_trial is None else f"trial_{only_trial}.csv"
    if only_trial is not None:
        (out / csv_name).unlink(missing_ok=True)         # a re-run of one trial replaces its previous re-run
    trial_log = TrialLog(out / csv_name, FIELDS, resume=resume and only_trial is None)
    done = {(row["scenario"], int(row["trial"])) for row in trial_log.rows()}
    indices = [only_trial] if only_trial is not None else list(range(trials))
    todo = [(s, k) for s in scenarios for k in indices if (s.name, k) not in done]
    bar = Progress(len(todo), progress)
    owns_workcell = workcell is None
    workcell = workcell or SimWorkcell()
    t_start = time.perf_counter()
    try:
        pipeline_runner = PickAndPlace(workcell, pipeline, vision_seed=seed,
                                       event_sink=log if log is not None else None)
        for scenario, k in todo:
            scene = trial_scene(scenario, k, seed, random_poses, experiment.random_pick_area_m,
                                experiment.random_pick_margin_m, object_present=k not in missing_object_trials)
            result = pipeline_runner.run_trial(k, scene)
            trial_log.append(trial_row(scenario.name, result, scene))
            bar.update(result.success, f"{scenario.name} #{k}: {'ok' if result.success else result.failed_phase}")
    finally:
        if owns_workcell:
            workcell.close()
    wall_run_s = time.perf_counter() - t_start
    rows = trial_log.rows()
    meta = {"experiment": "pick_and_place", "seed": seed, "random_poses": random_poses, "trials": trials,
            "only_trial": only_trial, "estimator": pipeline.estimator,
            "diagnosis_only": pipeline.estimator == "ground_truth",
            "scenarios": [dataclasses.asdict(s) for s in scenarios], "software_version": software_version(),
            "pipeline_config": to_dict(pipeline), "experiment_config": to_dict(experiment),
            "wall_time_this_run_s": wall_run_s, "csv": csv_name}
    summary = summarize(rows, [s.name for s in scenarios], experiment, random_poses, meta)
    (out / ("summary.json" if only_trial is None else f"summary_trial_{only_trial}.json")).write_text(
        json.dumps(summary, indent=2))
    if with_plots and only_trial is None:
        write_plots(out, rows, [s.name for s in scenarios], experiment, random_poses)
    return summary


def _float(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _group(rows, scenario=None):
    return [r for r in rows if scenario is None or r["scenario"] == scenario]


def summarize_rows(rows) -> dict:
    n = len(rows)
    ok = [r for r in rows if r["success"] == "1"]
    failures: Dict[str, int] = {}
    for r in rows:
        if r["success"] != "1":
            failures[r["failed_phase"] or "unknown"] = failures.get(r["failed_phase"] or "unknown", 0) + 1
    low, high = wilson_interval(len(ok), n) if n else (None, None)
    wall = [_float(r["wall_s"]) for r in rows]
    rss = [_float(r["rss_mb"]) for r in rows]
    return {
        "trials": n, "successes": len(ok), "success_rate": len(ok) / n if n else None,
        "wilson95": [low, high],
        "xy_error_m_successes": describe(_float(r["xy_error_m"]) for r in ok),
        "xy_error_m_measured": describe(_float(r["xy_error_m"]) for r in rows),
        "estimate_xy_error_m": describe(_float(r["est_xy_error_m"]) for r in rows),
        "estimate_yaw_error_rad": describe(_float(r["est_yaw_error_rad"]) for r in rows),
        "tilt_rad_successes": describe(_float(r["tilt_rad"]) for r in ok),
        "max_tracking_error_rad": describe(_float(r["max_tracking_error_rad"]) for r in rows),
        "failures_by_phase": dict(sorted(failures.items())),
        "robot_obstacle_contacts": int(sum(int(r["contacts"] or 0) for r in rows)),
        "trials_with_contacts": int(sum(1 for r in rows if int(r["contacts"] or 0) > 0)),
        "wall_per_trial_s": describe(wall),
        "sim_per_trial_s": describe(_float(r["sim_s"]) for r in rows),
        "phase_wall_s": {p: describe(_float(r.get(f"t_{p}_s")) for r in rows) for p in PHASES},
        "rss_mb": {"first": rss[0] if rss else None, "last": rss[-1] if rss else None,
                   "max": max(rss) if rss else None,
                   "growth_after_first_10": ((rss[-1] - rss[min(9, len(rss) - 1)]) / rss[min(9, len(rss) - 1)])
                   if len(rss) > 10 else None},
    }


def summarize(rows, scenario_names, experiment: ExperimentConfig, random_poses: bool, meta: dict) -> dict:
    per = {name: summarize_rows(_group(rows, name)) for name in scenario_names}
    overall = summarize_rows(rows)
    ref = experiment.reference
    reference = {}
    for i, name in enumerate(scenario_names):
        index = _location_index(name)
        if index is not None and index < len(ref.success) and not random_poses:
            reference[name] = {"success": ref.success[index], "trials": ref.trials[index],
                               "success_rate": ref.success[index] / ref.trials[index],
                               "wilson95": list(wilson_interval(ref.success[index], ref.trials[index])),
                               "xy_error_successes_mean_m": ref.xy_error_successes_mean_m[index],
                               "xy_error_successes_std_m": ref.xy_error_successes_std_m[index]}
    t = experiment.targets
    rate_target = t.success_rate_random if random_poses else t.success_rate_per_location
    checks = {
        "success_rate": {"target": rate_target, "measured": {n: per[n]["success_rate"] for n in scenario_names},
                         "met": all(per[n]["success_rate"] is not None and per[n]["success_rate"] >= rate_target
                                    for n in scenario_names)},
        "xy_error_mean_m": {"target": t.xy_error_mean_m, "measured": overall["xy_error_m_successes"]["mean"],
                            "met": overall["xy_error_m_successes"]["mean"] is not None
                            and overall["xy_error_m_successes"]["mean"] <= t.xy_error_mean_m},
        "robot_obstacle_contacts": {"target": t.robot_obstacle_contacts,
                                    "measured": overall["robot_obstacle_contacts"],
                                    "met": overall["robot_obstacle_contacts"] <= t.robot_obstacle_contacts},
        "wall_per_trial_s": {"target": t.wall_per_trial_s, "measured_max": overall["wall_per_trial_s"]["max"],
                             "measured_mean": overall["wall_per_trial_s"]["mean"],
                             "met": overall["wall_per_trial_s"]["max"] is not None
                             and overall["wall_per_trial_s"]["max"] <= t.wall_per_trial_s},
        "rss_growth": {"target": t.rss_growth, "measured": overall["rss_mb"]["growth_after_first_10"],
                       "met": overall["rss_mb"]["growth_after_first_10"] is None
                       or overall["rss_mb"]["growth_after_first_10"] <= t.rss_growth},
    }
    return dict(meta, per_scenario=per, overall=overall, reference=reference, targets=checks,
                label="DIAGNOSIS (ground-truth poses, not vision)" if meta.get("diagnosis_only") else "vision")


def _location_index(name: str) -> Optional[int]:
    prefix = "pick_location_"
    if name.startswith(prefix) and name[len(prefix):].isdigit():
        return int(name[len(prefix):])
    return None


def write_plots(out: Path, rows, scenario_names, experiment: ExperimentConfig, random_poses: bool) -> None:
    """fig22_success.png (success per location with Wilson 95 % intervals, beside the original) and
    fig22_xy_error.png (xy error of every measured trial per location, the 0.05 m threshold marked)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(scenario_names)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(names), 4))
    rates, lows, highs = [], [], []
    for name in names:
        group = _group(rows, name)
        k = sum(r["success"] == "1" for r in group)
        n = max(len(group), 1)
        lo, hi = wilson_interval(k, n)
        rates.append(k / n), lows.append(max(0.0, k / n - lo)), highs.append(max(0.0, hi - k / n))   # rounding
    ax.bar(x - 0.2, rates, 0.4, yerr=[lows, highs], capsize=4, label="ROVI (this run)", color="tab:blue")
    ref = experiment.reference
    ref_rates = [ref.success[i] / ref.trials[i] if (i := _location_index(n)) is not None and i < len(ref.success)
                 and not random_poses else np.nan for n in names]
    if not all(np.isnan(ref_rates)):
        ax.bar(x + 0.2, ref_rates, 0.4, label="original (report §5.2)", color="tab:gray")
    ax.set_xticks(x, names, rotation=15)
    ax.set_ylim(0, 1.05), ax.set_ylabel("success rate"), ax.grid(alpha=0.3, axis="y")
    ax.set_title("pick and place: success (Wilson 95 % intervals)")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig22_success.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(names), 4))
    data = [[1e3 * _float(r["xy_error_m"]) for r in _group(rows, n) if math.isfinite(_float(r["xy_error_m"]))]
            for n in names]
    ax.boxplot([d if d else [np.nan] for d in data], positions=x, widths=0.5, showfliers=False)
    rng = np.random.default_rng(0)
    for i, (name, d) in enumerate(zip(names, data)):
        ok = [r["success"] == "1" for r in _group(rows, name) if math.isfinite(_float(r["xy_error_m"]))]
        jitter = rng.uniform(-0.12, 0.12, len(d))
        ax.scatter(i + jitter, d, s=10, c=["tab:green" if o else "tab:red" for o in ok], zorder=3)
    ax.axhline(1e3 * 0.05, color="r", ls="--", lw=1, label="success threshold 50 mm")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xticks(x, names, rotation=15)
    ax.set_ylabel("xy error to the place target [mm]"), ax.grid(alpha=0.3, axis="y")
    ax.set_title("pick and place: final xy error")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig22_xy_error.png", dpi=110)
    plt.close(fig)


def _resolve_scenario_path(path: str) -> Path:
    p = Path(path)
    return p if p.is_absolute() or p.exists() else package_dir() / p


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pick_and_place", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", action="append", type=str, default=None,
                        help="scenario YAML (repeat for several; default: the experiment config's three locations)")
    parser.add_argument("--trials", type=int, default=None, help="trials per scenario (default: the config's, 30)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--random-poses", action="store_true",
                        help="draw each trial's pick pose uniformly over the reachable pick area, with a random yaw")
    parser.add_argument("--trial", type=int, default=None, help="re-run exactly trial K (written to trial_K.csv)")
    parser.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    parser.add_argument("--estimator", choices=("ransac", "linemod"), default=None,
                        help="pose estimation method (default: the pipeline config's, ransac)")
    parser.add_argument("--gt-pose", action="store_true",
                        help="DIAGNOSIS ONLY: use the true object pose instead of vision (results are labelled)")
    parser.add_argument("--missing-object", type=str, default="",
                        help="comma-separated trial indices run without the object (tests the 'not found' path)")
    parser.add_argument("--config", type=Path, default=None, help="pipeline YAML (default config/pick_and_place.yaml)")
    parser.add_argument("--experiment-config", type=Path, default=None,
                        help="experiment YAML (default config/experiments/pick_and_place.yaml)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("-v", "--verbose", action="store_true", help="print every phase event")
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        experiment = load_yaml_config(ExperimentConfig, args.experiment_config or default_experiment_config_path())
        overrides = {}
        if args.estimator:
            overrides["estimator"] = args.estimator
        if args.gt_pose:
            overrides["estimator"] = "ground_truth"
        pipeline = load_pipeline_config(args.config, overrides)
        paths = args.scenario or experiment.scenarios
        scenarios = [load_scenario(_resolve_scenario_path(p)) for p in paths]
        names = [s.name for s in scenarios]
        if len(set(names)) != len(names):
            raise ScenarioError(f"scenario names must differ, got {names}")
        for s in scenarios:
            pipeline.grasp(s.object)
        trials = args.trials if args.trials is not None else experiment.trials
        if trials < 1:
            raise ConfigError(f"--trials must be >= 1, got {trials}")
        if args.trial is not None and not 0 <= args.trial:
            raise ConfigError(f"--trial must be >= 0, got {args.trial}")
        missing = {int(v) for v in args.missing_object.split(",") if v.strip()} if args.missing_object else set()
    except (ScenarioError, ConfigError, ValueError) as error:
        print(f"pick_and_place: {error}", file=sys.stderr)
        return 2
    log = None
    if args.verbose:
        def log(event):
            if event.event != "start":
                print(f"[trial {event.trial}] {event.phase}: {event.event} ({event.wall_s:.2f} s) {event.message}",
                      file=sys.stderr)
    try:
        summary = run_campaign(scenarios, trials, args.seed, args.out, pipeline=pipeline, experiment=experiment,
                               random_poses=args.random_poses, only_trial=args.trial, resume=args.resume,
                               missing_object_trials=missing, progress=not args.no_progress and sys.stderr.isatty(),
                               with_plots=not args.no_plots, log=log)
    except FileExistsError as error:
        print(f"pick_and_place: {error}", file=sys.stderr)
        return 2
    print_summary(summary)
    print(f"results in {args.out}")
    return 0


def print_summary(summary: dict, stream=sys.stdout) -> None:
    if summary.get("diagnosis_only"):
        print("*** DIAGNOSIS ONLY: ground-truth poses, not vision ***", file=stream)
    print(f"{'scenario':<22} {'ok/n':>7} {'rate':>6} {'Wilson 95 %':>15} {'xy mean±sd [mm]':>16} {'median':>7} "
          f"{'contacts':>8} {'wall mean/max [s]':>18}  failures", file=stream)
    for name, s in list(summary["per_scenario"].items()) + [("all", summary["overall"])]:
        xy = s["xy_error_m_successes"]
        lo, hi = s["wilson95"]
        rate = f"{100 * s['success_rate']:.1f}%" if s["success_rate"] is not None else "-"
        ci = f"[{100 * lo:.1f}, {100 * hi:.1f}]" if lo is not None else "-"
        xy_text = f"{1e3 * xy['mean']:.2f}±{1e3 * xy['std']:.2f}" if xy["mean"] is not None else "-"
        med = f"{1e3 * xy['median']:.2f}" if xy["median"] is not None else "-"
        w = s["wall_per_trial_s"]
        wall = f"{w['mean']:.2f}/{w['max']:.2f}" if w["mean"] is not None else "-"
        print(f"{name:<22} {s['successes']:>3}/{s['trials']:<3} {rate:>6} {ci:>15} {xy_text:>16} {med:>7} "
              f"{s['robot_obstacle_contacts']:>8} {wall:>18}  {s['failures_by_phase']}", file=stream)
