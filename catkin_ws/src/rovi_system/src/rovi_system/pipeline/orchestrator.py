"""The orchestrator node's work (imports rospy; ``scripts/pick_and_place_node`` is its thin shell): N trials of the
pick and place on the running graph, each published as phase events and logged to trials.csv.

Parameters (``OrchestratorConfig``, private ~ names): scenario, trials, seed, out, estimator, gt_pose, in_process,
profile (the cell's names: config/sim_cell.yaml or config/real_cell.yaml), pipeline_config, estimator_ns,
planner_ns.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import rospy

from ros_utils.params import check_seed

from .config import load_pipeline_config, package_dir
from .ros_pipeline import GraphNames, build_ros_pipeline
from .ros_io import RosWorkcellError, wait_sim
from .ros_workcell import load_profile


@dataclasses.dataclass
class OrchestratorConfig:
    scenario: str = "scenarios/pick_location_1.yaml"
    trials: int = 1
    seed: int = 0
    out: str = ""                        # results folder (trials.csv); "" = none
    estimator: str = "ransac"            # ransac | linemod
    gt_pose: bool = False                # DIAGNOSIS ONLY: the true pose instead of vision (labelled)
    in_process: bool = False             # call the estimator and the planner as libraries, not their nodes
    profile: str = "config/sim_cell.yaml"
    pipeline_config: str = ""            # "" = config/pick_and_place.yaml
    estimator_ns: str = "/pose_estimation"
    planner_ns: str = "/planner"

    def validate(self):
        if self.trials < 1:
            raise ValueError(f"trials must be >= 1, got {self.trials}")
        check_seed(self.seed, "seed", "pick_and_place_node")


def package_path(path: str) -> Path:
    """A path as given if it exists or is absolute, else relative to the rovi_system package."""
    p = Path(path)
    return p if p.is_absolute() or p.exists() else package_dir() / p


def run(cfg: OrchestratorConfig) -> int:
    """Run the trials; 0 when they ran (whatever their outcome), 2 for bad input (nothing started)."""
    from rovi_system.experiments.pick_and_place import trial_scene
    from rovi_system.scenario import ScenarioError, load_scenario, object_instance_name
    from ros_utils.params import ConfigError

    try:
        scenario = load_scenario(package_path(cfg.scenario))
        estimator = "ground_truth" if cfg.gt_pose else cfg.estimator
        config = load_pipeline_config(package_path(cfg.pipeline_config) if cfg.pipeline_config else None,
                                      {"estimator": estimator})
        config.grasp(scenario.object)
        config.several_objects = config.several_objects or len(scenario.objects) > 1     # issue 16
        profile = load_profile(package_path(cfg.profile))
    except (ScenarioError, ConfigError, ValueError, OSError) as error:
        rospy.logfatal("pick_and_place: %s", error)
        return 2
    from rovi_system.trial_log import TrialLog
    from .ros_adapter import PipelinePublisher
    from .trial_row import COLUMNS, trial_row

    names = GraphNames(cfg.estimator_ns, cfg.planner_ns)
    workcell, pipeline = build_ros_pipeline(config, profile, cfg.in_process, names, cfg.seed)
    publisher = PipelinePublisher(workcell)
    pipeline.event_sink = publisher.on_event
    object_name = scenario.target or object_instance_name(scenario.object)
    pipeline.estimate_sink = lambda trial, est: publisher.on_estimate(
        trial, est, getattr(pipeline.estimator, "last_cloud", None), workcell.ground_truth(object_name))
    log = None
    if cfg.out:
        csv_path = Path(cfg.out) / "trials.csv"
        log = TrialLog(csv_path, list(COLUMNS), resume=csv_path.exists())
    rospy.loginfo("pick_and_place: %d trial(s) of %s, estimator %s%s, %s", cfg.trials, scenario.name, estimator,
                  " (in process)" if cfg.in_process else " (node)", "planner in process" if cfg.in_process
                  else f"planner {cfg.planner_ns}")
    ok = 0
    try:
        for k in range(cfg.trials):
            if rospy.is_shutdown():
                break
            scene = trial_scene(scenario, k, cfg.seed, False, None, 0.0)
            result = pipeline.run_trial(k, scene)
            ok += result.success
            publisher.on_trial(result)
            if log is not None:
                log.append(trial_row(scenario.name, result, scene, config.success.max_disturbance_m))
    finally:
        workcell.close()
    rospy.loginfo("pick_and_place: %d of %d trial(s) succeeded", ok, cfg.trials)
    try:
        wait_sim(0.5, 5.0)   # let the last events reach their subscribers
    except RosWorkcellError:
        pass                 # the simulator is gone: nothing more to deliver
    return 0
