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
trial, so a trial depends a little on the trials before it: a re-run (--trial K), or the trials of a resumed
campaign, land near the uninterrupted campaign's trial, not on it (measured: up to 1.7 mm apart in the final xy).
Issue 17 (Monte Carlo campaigns on Ray) makes trials independent of their history, and then they match exactly.

Campaigns: DIR/campaign.json records the seed, each scenario's name and file hash, the flags, the estimator and the
resolved configs; --resume continues only that campaign (see experiments/runner.py).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import List, Optional, Tuple

import numpy as np

from ros_utils.params import ConfigError
from rovi_system.experiments import runner
from rovi_system.experiments.pick_and_place_summary import format_summary, summarize, write_plots
from rovi_system.pipeline.config import PipelineConfig, load_pipeline_config, package_dir
from rovi_system.pipeline.trial_row import COLUMNS, trial_row
from rovi_system.scenario import Scenario, ScenarioError, load_scenario, validate_random_pick_area

FIELDS = list(COLUMNS)       # the trials.csv header (pipeline/trial_row.py)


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
class Campaign:
    """What the command line resolved (not YAML): the scenarios, the pipeline config and the trial flags."""
    scenarios: List[Scenario]
    pipeline: PipelineConfig
    random_poses: bool = False
    missing_object_trials: List[int] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class ExperimentConfig:
    reference: Reference
    trials: int = 30
    scenarios: List[str] = dataclasses.field(default_factory=list)
    random_pick_area_m: Tuple[float, float, float, float] = (0.10, 0.525, 0.96, 1.14)   # see pick_area
    random_pick_margin_m: float = 0.0
    targets: Targets = dataclasses.field(default_factory=Targets)
    campaign: Optional[Campaign] = dataclasses.field(default=None, init=False)    # set by configure()

    def validate(self):
        if self.trials < 1:
            raise ValueError(f"trials must be >= 1, got {self.trials}")
        x0, x1, y0, y1 = self.random_pick_area_m
        if not (x0 < x1 and y0 < y1):
            raise ValueError(f"random_pick_area_m must be [x_min, x_max, y_min, y_max], got {self.random_pick_area_m}")


def default_experiment_config_path() -> Path:
    return package_dir() / "config" / "experiments" / "pick_and_place.yaml"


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


def resolve_scenario_path(path: str) -> Path:
    """A scenario path as given, or relative to the package."""
    p = Path(path)
    return p if p.is_absolute() or p.exists() else package_dir() / p


_resolve_scenario_path = resolve_scenario_path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", action="append", type=str, default=None,
                        help="scenario YAML (repeat for several; default: the experiment config's three locations)")
    parser.add_argument("--trials", type=int, default=None,
                        help="trials per scenario (default: the config's, 30; --quick: 2, or 3 random poses)")
    parser.add_argument("--random-poses", action="store_true",
                        help="draw each trial's pick pose uniformly over the reachable pick area, with a random yaw")
    parser.add_argument("--estimator", choices=("ransac", "linemod"), default=None,
                        help="pose estimation method (default: the pipeline config's, ransac)")
    parser.add_argument("--gt-pose", action="store_true",
                        help="DIAGNOSIS ONLY: use the true object pose instead of vision (results are labelled)")
    parser.add_argument("--missing-object", type=str, default="",
                        help="comma-separated trial indices run without the object (tests the 'not found' path)")
    parser.add_argument("--pipeline-config", type=Path, default=None,
                        help="pipeline YAML (default config/pick_and_place.yaml)")
    parser.add_argument("--experiment-config", dest="config", type=Path, default=None,
                        help="the same as --config (the experiment YAML)")
    parser.add_argument("-v", "--verbose", action="store_true", help="print every phase event")
    ros = parser.add_argument_group("ROS backend (--backend ros: the trials go through the ROS graph)")
    ros.add_argument("--backend", choices=("sim", "ros"), default="sim",
                     help="sim: the in-process workcell (default); ros: the simulator node and the graph, over ROS")
    ros.add_argument("--graph", choices=("auto", "attach", "start"), default="auto",
                     help="ros backend: attach to the running graph (ROS_MASTER_URI), start one (a master of its "
                          "own, stopped at the end), or auto: attach if a master is up, else start (default)")
    ros.add_argument("--in-process", action="store_true",
                     help="ros backend: call the estimator and the planner as libraries, not their nodes")
    ros.add_argument("--real-time-factor", type=float, default=0.0,
                     help="ros backend, a started graph: sim s per wall s (default 0: as fast as possible)")
    ros.add_argument("--profile", type=Path, default=None,
                     help="ros backend: the cell's names (default config/sim_cell.yaml)")
    ros.add_argument("--record", type=Path, default=None,
                     help="ros backend, a started graph: rosbag record the graph's topics to this bag")


def configure(config: ExperimentConfig, args: argparse.Namespace) -> ExperimentConfig:
    """Apply the flags: load and check the scenarios and the pipeline config before anything starts."""
    overrides = {}
    if args.estimator:
        overrides["estimator"] = args.estimator
    if args.gt_pose:
        overrides["estimator"] = "ground_truth"
    pipeline = load_pipeline_config(args.pipeline_config, overrides)
    scenarios = [load_scenario(resolve_scenario_path(p)) for p in args.scenario or config.scenarios]
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise ScenarioError(f"scenario names must differ, got {names}")
    for s in scenarios:
        pipeline.grasp(s.object)
    if args.random_poses:          # every pose it may draw must be a possible scene (not blamed on perception later)
        where = str(args.config or default_experiment_config_path())
        for s in scenarios:
            validate_random_pick_area(s, config.random_pick_area_m, config.random_pick_margin_m, where)
    if args.trials is not None:
        if args.trials < 1:
            raise ConfigError(f"--trials must be >= 1, got {args.trials}")
        config.trials = args.trials
    elif args.quick:
        config.trials = 3 if args.random_poses else 2
    if args.real_time_factor < 0:
        raise ConfigError(f"--real-time-factor must be >= 0, got {args.real_time_factor}")
    if args.backend != "ros" and (args.in_process or args.profile or args.record or args.graph != "auto"):
        raise ConfigError("--graph, --in-process, --profile and --record need --backend ros")
    missing = sorted({int(v) for v in args.missing_object.split(",") if v.strip()})
    config.campaign = Campaign(scenarios, pipeline, bool(args.random_poses), missing)
    return config


def plan(config: ExperimentConfig, args: argparse.Namespace) -> List[dict]:
    """Scenario by scenario, trials 0..N-1 (--trial K picks trial K of each scenario: the runner's rule)."""
    return [{"scenario": s.name, "trial": k} for s in config.campaign.scenarios for k in range(config.trials)]


def manifest(config: ExperimentConfig, args: argparse.Namespace) -> dict:
    """campaign.json's scenarios (name and the sha256 of the file's bytes) and estimator."""
    from rovi_system.experiments.manifest import sha256_file
    paths = [resolve_scenario_path(p) for p in args.scenario or config.scenarios]
    return {"scenarios": [{"name": s.name, "sha256": sha256_file(p)}
                          for s, p in zip(config.campaign.scenarios, paths)],
            "estimator": config.campaign.pipeline.estimator, "info": {"scenario_paths": [str(p) for p in paths]}}


class Context:
    """The in-process workcell and the pipeline, built once per campaign."""

    def __init__(self, config: ExperimentConfig, seed: int, verbose: bool):
        from rovi_system.pipeline.pick_and_place import PickAndPlace
        from rovi_system.pipeline.sim_workcell import SimWorkcell
        self.seed = seed
        self.scenarios = {s.name: s for s in config.campaign.scenarios}
        self.workcell = SimWorkcell()
        self.pipeline = PickAndPlace(self.workcell, config.campaign.pipeline, vision_seed=seed,
                                     event_sink=_print_event if verbose else None)

    def close(self) -> None:
        self.workcell.close()


def _print_event(event) -> None:
    if event.event != "start":
        print(f"[trial {event.trial}] {event.phase}: {event.event} ({event.wall_s:.2f} s) {event.message}",
              file=sys.stderr)


def setup(config: ExperimentConfig, args: argparse.Namespace, out_dir: Path):
    if args.backend == "ros":
        from rovi_system.experiments.pick_and_place_ros import RosContext
        return RosContext(config, args, out_dir, event_sink=_print_event if args.verbose else None)
    return Context(config, args.seed, args.verbose)


def finish(context, config: ExperimentConfig, rows: List[dict], out_dir: Path) -> dict:
    """Which backend produced the rows, and (ROS) each node's RSS and CPU time at the end."""
    report = getattr(context, "report", None)
    return report() if callable(report) else {"backend": "in_process_sim"}


def trial(context: Context, config: ExperimentConfig, key: dict) -> dict:
    scenario, k = context.scenarios[key["scenario"]], key["trial"]
    campaign = config.campaign
    scene = trial_scene(scenario, k, context.seed, campaign.random_poses, config.random_pick_area_m,
                        config.random_pick_margin_m, object_present=k not in campaign.missing_object_trials)
    return trial_row(scenario.name, context.pipeline.run_trial(k, scene), scene)


def summarize_campaign(config: ExperimentConfig, rows: List[dict], meta: dict) -> dict:
    campaign = config.campaign
    estimator = campaign.pipeline.estimator
    fields = {"random_poses": campaign.random_poses, "trials": config.trials, "only_trial": meta["only_trial"],
              "estimator": estimator, "diagnosis_only": estimator == "ground_truth", "csv": meta["csv"],
              "scenario_names": [s.name for s in campaign.scenarios]}
    return summarize(rows, fields["scenario_names"], config, campaign.random_poses, fields)


def plots(config: ExperimentConfig, rows: List[dict], out_dir: Path) -> None:
    write_plots(out_dir, rows, [s.name for s in config.campaign.scenarios], config, config.campaign.random_poses)


EXPERIMENT = runner.Experiment(
    name="pick_and_place", description=__doc__, config_type=ExperimentConfig,
    config_path=default_experiment_config_path(), fieldnames=FIELDS, plan=plan, setup=setup, trial=trial,
    summarize=summarize_campaign, plots=plots, add_arguments=add_arguments, configure=configure,
    report=format_summary, finish=finish, manifest=manifest,
    manifest_ignore=("scenario", "pipeline_config", "record"))   # the scenarios' hashes, the resolved pipeline, a bag


def main(argv=None) -> int:
    return runner.main(EXPERIMENT, argv)
