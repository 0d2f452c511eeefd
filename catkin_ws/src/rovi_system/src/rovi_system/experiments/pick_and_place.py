"""pick_and_place: the report's binomial experiment (§5.2) on the vision-based pipeline.

For each scenario (pick location), N trials of the whole pipeline run in the in-process workcell (bullet_sim,
real_time_factor 0). Each trial's row is appended to trials.csv as soon as it ends (fsync), so a killed run loses
nothing and --resume continues it. summary.json holds, per location and overall: the success rate with its Wilson
95 % interval, the xy error (mean/std/median) of the successes and of every measured trial, failure counts by phase,
robot-obstacle contacts, wall time per trial and the process RSS over the run; plots follow the report's Fig. 22.

Seeding: trial K of scenario S takes its random pose, its random layout and its sensor noise from
SeedSequence([seed, S.seed, K]) (the pose from its first child, the layout from its second), so --trial K re-runs
exactly that scene (``--trial K --print-scene`` prints it without running anything), with the same RANSAC seed
(the campaign seed; retries vary the parameters).
A trial depends on (seed, scenario, trial index) only, not on the trials run before it (issue 17): each reset
starts from the physics state saved when the workcell was loaded (pipeline/sim_workcell.py), the planning scene is
rebuilt and OMPL, the fallback where a straight motion is blocked, is seeded per plan from the trial's stream
(MotionGenerator.start_trial). So --trial K, a resumed campaign and a parallel one (--workers N, --ray-address:
experiments/ray_campaign.py) give the uninterrupted campaign's rows, apart from the timing and process columns. The
seeded PRM grows its roadmap by milestone counts, not wall time: only a plan that hits its time limit may end
elsewhere on a loaded machine.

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
from rovi_system.layout import LayoutConfig, check_models
from rovi_system.random_objects import RandomObjectsConfig, check_request
from rovi_system.scenario import (NOISE_LIMITS, PICK_AREA_XY, Scenario, ScenarioError, load_scenario,
                                  validate_random_pick_area)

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
    success_rate_random: float = 0.98           # whole pad, of the feasible trials (issue 13)
    success_rate_random_layout: float = 0.95    # --random-layout, of the feasible trials (issue 13)
    success_rate_random_objects: float = 0.95   # several objects, one picked (issue 16), of the feasible trials
    others_max_disturbance_mm: float = 2.0      # the most any other object may move in any trial (issue 16)
    success_rate_clear: float = 0.90            # --task clear: scenes with every object placed (issue 16)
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
    random_layout: bool = False
    kinect_depth_sigma_m: Optional[float] = None     # --kinect-depth-sigma: every scenario's, overridden
    random_objects: int = 0                          # --random-objects N: N objects drawn per trial (issue 16)
    task: str = "pick"                               # --task: pick (the target) or clear (every graspable object)


@dataclasses.dataclass
class ExperimentConfig:
    reference: Reference
    trials: int = 30
    scenarios: List[str] = dataclasses.field(default_factory=list)
    random_pick_area_m: Tuple[float, float, float, float] = PICK_AREA_XY    # the footprint lies fully inside
    random_pick_margin_m: float = 0.0
    random_pick_origin_m: Optional[Tuple[float, float, float, float]] = None  # and, if set, the origin inside this
    random_layout: LayoutConfig = dataclasses.field(default_factory=LayoutConfig)
    random_objects: RandomObjectsConfig = dataclasses.field(default_factory=RandomObjectsConfig)
    targets: Targets = dataclasses.field(default_factory=Targets)
    campaign: Optional[Campaign] = dataclasses.field(default=None, init=False)    # set by configure()

    def validate(self):
        if self.trials < 1:
            raise ValueError(f"trials must be >= 1, got {self.trials}")
        for key in ("random_pick_area_m", "random_pick_origin_m"):
            area = getattr(self, key)
            if area is not None and not (area[0] < area[1] and area[2] < area[3]):
                raise ValueError(f"{key} must be [x_min, x_max, y_min, y_max], got {list(area)}")


def default_experiment_config_path() -> Path:
    return package_dir() / "config" / "experiments" / "pick_and_place.yaml"


def trial_seed(seed: int, scenario: Scenario, trial: int) -> np.random.SeedSequence:
    return np.random.SeedSequence([int(seed), int(scenario.seed), int(trial)])


def trial_scene(scenario: Scenario, trial: int, seed: int, random_poses: bool, area, margin_m: float,
                object_present: bool = True, origin_area=None, layout: Optional[LayoutConfig] = None,
                kinect_depth_sigma_m: Optional[float] = None, random_objects: int = 0,
                objects_config: Optional[RandomObjectsConfig] = None):
    """The scene of trial ``trial``: the scenario's pose, or a random one (the object's footprint fully inside
    ``area`` less ``margin_m``, default the pick pad; the origin inside ``origin_area`` if given; any yaw); the
    scenario's obstacles, or a random layout (``layout``: rovi_system.layout); the scenario's noise, its depth sigma
    replaced by ``kinect_depth_sigma_m`` if given; with ``random_objects`` N > 0, N objects of distinct models on
    the pick pad, the scenario's target model first (rovi_system.random_objects, ``objects_config``). The pose,
    the layout, the objects and the noise each have their own stream of the trial's SeedSequence: one does not move
    when another is switched on."""
    from rovi_system.footprint import footprint_of
    from rovi_system.layout import random_layout
    from rovi_system.pipeline.scene import random_pose_on_area, scene_from_scenario
    sequence = trial_seed(seed, scenario, trial)
    pose_sequence, layout_sequence, objects_sequence = sequence.spawn(3)   # the first two as spawn(2)'s
    pose = None
    if random_poses:
        pose = random_pose_on_area(np.random.default_rng(pose_sequence), footprint_of(scenario.object), area,
                                   margin_m, origin_area)
    obstacles = random_layout(np.random.default_rng(layout_sequence), scenario, layout) if layout else None
    objects = None
    if random_objects:
        from rovi_system.pipeline.scene import scenario_obstacles
        from rovi_system.random_objects import random_objects as draw_objects
        objects = draw_objects(np.random.default_rng(objects_sequence), scenario, random_objects,
                               objects_config or RandomObjectsConfig(),
                               obstacles if obstacles is not None else scenario_obstacles(scenario), home=_home())
        scenario = dataclasses.replace(scenario, target=objects[0].name)
    noise_seed = int(sequence.generate_state(1)[0])
    scene = scene_from_scenario(scenario, pose, object_present, noise_seed, obstacles=obstacles, objects=objects)
    if kinect_depth_sigma_m is not None:
        scene.kinect_depth_sigma_m = float(kinect_depth_sigma_m)
    return scene


_HOME = []


def _home():
    """The arm-at-home clearance of the world (built once: the random objects' validation checks obstacles)."""
    if not _HOME:
        import rovi_models
        from rovi_system.home_clearance import HomeClearance
        _HOME.append(HomeClearance.of_world(rovi_models.load_world()))
    return _HOME[0]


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
                        help="draw each trial's pick pose uniformly over every pose (any yaw) that puts the object "
                             "fully on the pick pad (the config's random_pick_area_m and random_pick_origin_m)")
    parser.add_argument("--random-layout", action="store_true",
                        help="draw each trial's obstacles (seeded per trial) in the config's random_layout zones, "
                             "clear of the pads and the robot's base, maybe with an extra mug or can")
    parser.add_argument("--random-objects", dest="random_objects", type=int, default=0, metavar="N",
                        help="issue 16: draw N objects of distinct models on the pick pad each trial (seeded per "
                             "trial), the target (--object, else the scenario's) and N-1 from the config's "
                             "random_objects.models, replacing the scenario's objects")
    parser.add_argument("--object", dest="target_object", type=str, default="", metavar="NAME",
                        help="issue 16: the object to pick, by instance name or model (default: the scenario's "
                             "target); the others must stay where they are (each <= 2 mm)")
    parser.add_argument("--task", choices=("pick", "clear"), default="pick",
                        help="issue 16: pick the target (default), or clear: every graspable object to the place "
                             "pad, one after another, side by side (pipeline/clear_task.py)")
    parser.add_argument("--kinect-depth-sigma", dest="kinect_depth_sigma", type=float, default=None, metavar="M",
                        help="Kinect depth noise sigma [m] for every trial, overriding every scenario's (noise "
                             "campaigns: 0.004, 0.008, 0.012)")
    parser.add_argument("--print-scene", action="store_true",
                        help="print each planned trial's scene (pose, obstacles, noise; with --trial K: that "
                             "trial's) as YAML and exit; runs nothing, writes nothing")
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
    if args.random_objects < 0:
        raise ConfigError(f"--random-objects must be >= 0, got {args.random_objects}")
    if args.random_objects and args.random_poses:
        raise ConfigError("--random-objects draws every object's pose: drop --random-poses")
    if args.random_poses and any(len(s.objects) > 1 for s in scenarios):
        raise ConfigError("--random-poses moves one object: use --random-objects for scenarios of several objects")
    if args.target_object:
        if args.random_objects:
            from rovi_system.scenario import GRASPABLE_OBJECTS
            if args.target_object not in GRASPABLE_OBJECTS:
                raise ConfigError(f"--object with --random-objects names a graspable model "
                                  f"({list(GRASPABLE_OBJECTS)}), got {args.target_object!r}")
            scenarios = [dataclasses.replace(s, object=args.target_object) for s in scenarios]
        else:
            scenarios = [s.with_target(args.target_object) for s in scenarios]
    if args.random_objects:
        where = str(args.config or default_experiment_config_path())
        for s in scenarios:
            check_request(s.object, args.random_objects, config.random_objects, where)
    for s in scenarios:
        pipeline.grasp(s.object)
    if args.random_objects > 1 or any(len(s.objects) > 1 for s in scenarios):
        pipeline.several_objects = True        # identify the objects, plan around the others (issue 16)
    if args.random_poses:          # every pose it may draw must be a possible scene (not blamed on perception later)
        where = str(args.config or default_experiment_config_path())
        for s in scenarios:
            validate_random_pick_area(s, config.random_pick_area_m, config.random_pick_margin_m, where,
                                      origin_area=config.random_pick_origin_m)
    if args.random_layout:
        where = str(args.config or default_experiment_config_path())
        if not config.random_layout.zones:
            raise ConfigError(f"--random-layout: the experiment config {where} has no random_layout.zones")
        check_models(config.random_layout, where)
    sigma_limit = NOISE_LIMITS["kinect_depth_sigma_m"]
    if args.kinect_depth_sigma is not None and not 0.0 <= args.kinect_depth_sigma <= sigma_limit:
        raise ConfigError(f"--kinect-depth-sigma must be in [0, {sigma_limit}] m, got {args.kinect_depth_sigma}")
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
    if args.backend == "ros" and runner.ray_campaign.requested(args):
        raise ConfigError("--workers / --ray-address (or RAY_ADDRESS) run the in-process workcell: drop "
                          "--backend ros (one graph serves one campaign process)")
    missing = sorted({int(v) for v in args.missing_object.split(",") if v.strip()})
    if args.task == "clear":
        if args.backend == "ros" or pipeline.estimator != "ransac":
            raise ConfigError("--task clear runs in the in-process workcell with the ransac estimator "
                              "(identification)")
        pipeline.several_objects = True
    config.campaign = Campaign(scenarios, pipeline, bool(args.random_poses), missing, bool(args.random_layout),
                               args.kinect_depth_sigma, int(args.random_objects), args.task)
    return config


def campaign_scene(config: ExperimentConfig, scenario: Scenario, trial_index: int, seed: int):
    """Trial ``trial_index``'s scene of ``scenario`` under the campaign's flags."""
    campaign = config.campaign
    return trial_scene(scenario, trial_index, seed, campaign.random_poses, config.random_pick_area_m,
                       config.random_pick_margin_m, object_present=trial_index not in campaign.missing_object_trials,
                       origin_area=config.random_pick_origin_m,
                       layout=config.random_layout if campaign.random_layout else None,
                       kinect_depth_sigma_m=campaign.kinect_depth_sigma_m, random_objects=campaign.random_objects,
                       objects_config=config.random_objects)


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
        for model in sorted({s.object for s in config.campaign.scenarios}):
            self.pipeline.estimator.prepare(model)     # LineMod's templates: set-up, not a trial's time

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
    scene = campaign_scene(config, scenario, k, context.seed)
    limit_m = context.pipeline.config.success.max_disturbance_m
    if config.campaign.task == "clear":
        from rovi_system.pipeline.clear_task import run_clear
        from rovi_system.pipeline.trial_row import clear_row
        return clear_row(scenario.name, run_clear(context.pipeline, k, scene), scene, limit_m)
    return trial_row(scenario.name, context.pipeline.run_trial(k, scene), scene, limit_m)


def summarize_campaign(config: ExperimentConfig, rows: List[dict], meta: dict) -> dict:
    campaign = config.campaign
    estimator = campaign.pipeline.estimator
    fields = {"random_poses": campaign.random_poses, "random_layout": campaign.random_layout,
              **({"random_objects": campaign.random_objects} if campaign.random_objects else {}),
              **({"task": campaign.task} if campaign.task != "pick" else {}),
              "kinect_depth_sigma_m": campaign.kinect_depth_sigma_m, "trials": config.trials,
              "only_trial": meta["only_trial"],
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
    # the scenarios' hashes, the resolved pipeline, a bag; --print-scene runs nothing
    manifest_ignore=("scenario", "pipeline_config", "record", "print_scene"))


def describe_scene(scenario_name: str, trial_index: int, scene) -> dict:
    """A trial's scene as plain data (world frame, m and rad): what --print-scene prints."""
    from rovi_system.footprint import yaw_of
    from rovi_system.layout import describe_layout
    obj = None
    if scene.world_T_obj is not None:
        obj = {"name": scene.object_name, "model": scene.object_model, "x": round(float(scene.world_T_obj[0, 3]), 6),
               "y": round(float(scene.world_T_obj[1, 3]), 6), "yaw": round(yaw_of(scene.world_T_obj), 6)}
    described = {"scenario": scenario_name, "trial": int(trial_index), "object": obj}
    if scene.others:                  # issue 16: several objects (a scene of one prints as before)
        described["others"] = [{"name": o.name, "model": o.model, "x": round(float(o.world_T_model[0, 3]), 6),
                                "y": round(float(o.world_T_model[1, 3]), 6), "yaw": round(yaw_of(o.world_T_model), 6)}
                               for o in scene.others]
    return {**described,
            "place": [float(v) for v in scene.place_xy], "obstacles": describe_layout(scene.obstacles),
            "noise": {"kinect_depth_sigma_m": scene.kinect_depth_sigma_m,
                      "kinect_dropout_ratio": scene.kinect_dropout_ratio,
                      "kinect_edge_sigma_m": scene.kinect_edge_sigma_m,
                      "camera_intensity_sigma": scene.camera_intensity_sigma, "seed": int(scene.noise_seed)}}


def print_scenes(argv: List[str]) -> int:
    """--print-scene: the planned trials' scenes (or trial K's) as YAML on stdout; nothing runs, nothing is
    written. Exit code 2 on bad input, as a campaign's."""
    import yaml
    if not any(a == "--out" or a.startswith("--out=") for a in argv):
        argv = argv + ["--out", "-"]          # the runner's parser needs one; nothing is written
    args = runner.build_parser(EXPERIMENT).parse_args(argv)
    try:
        config, _, keys = runner._prepare(EXPERIMENT, args)
        scenarios = {s.name: s for s in config.campaign.scenarios}
        scenes = [describe_scene(key["scenario"], key["trial"],
                                 campaign_scene(config, scenarios[key["scenario"]], key["trial"], args.seed))
                  for key in keys]
    except (ConfigError, ValueError) as error:
        print(f"{EXPERIMENT.name}: error: {error}", file=sys.stderr)
        return 2
    yaml.safe_dump(scenes, sys.stdout, sort_keys=False, default_flow_style=None, width=120)
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--print-scene" in argv:
        return print_scenes(argv)
    return runner.main(EXPERIMENT, argv)
