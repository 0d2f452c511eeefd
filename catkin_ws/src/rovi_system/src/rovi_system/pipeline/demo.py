"""The demo: one pick and place, with progress by phase, the result, a results folder and a GIF of the arm."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Callable, Optional

from ros_utils.params import ConfigError

from .config import load_pipeline_config, package_dir
from .phases import PhaseEvent

DEFAULT_SCENARIO = "scenarios/pick_location_1.yaml"


def build_parser(prog: str = "demo_pick_and_place") -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=prog, description="One vision-based pick and place in the simulated "
                                     "workcell: progress by phase, the result, a results folder and a GIF.")
    parser.add_argument("--scenario", type=str, default=DEFAULT_SCENARIO,
                        help=f"scenario YAML (default {DEFAULT_SCENARIO}, relative to the package)")
    parser.add_argument("--x", type=float, default=None, help="pick x [m] (overrides the scenario's)")
    parser.add_argument("--y", type=float, default=None, help="pick y [m] (overrides the scenario's)")
    parser.add_argument("--yaw", type=float, default=None, help="pick yaw [rad] (overrides the scenario's)")
    parser.add_argument("--out", type=Path, default=Path("demo_results"), help="results folder (default ./demo_results)")
    parser.add_argument("--estimator", choices=("ransac", "linemod"), default=None, help="pose estimation method")
    parser.add_argument("--gt-pose", action="store_true", help="DIAGNOSIS ONLY: true pose instead of vision")
    parser.add_argument("--gui", action="store_true", help="show the pybullet GUI (needs a display)")
    parser.add_argument("--no-video", action="store_true", help="do not render the GIF")
    parser.add_argument("--video-period", type=float, default=0.2, help="sim seconds between GIF frames")
    parser.add_argument("--backend", choices=("sim", "ros"), default="sim",
                        help="sim: the in-process workcell (default); ros: through the ROS graph (the simulator, "
                             "estimator and planner nodes; attaches to a running master or starts one; no GIF)")
    parser.add_argument("--real-time-factor", type=float, default=0.0,
                        help="--backend ros, a started graph: sim s per wall s (default 0: as fast as possible)")
    return parser


def load_demo_scenario(args):
    """The scenario with the --x/--y/--yaw overrides, validated (raises ScenarioError)."""
    import dataclasses

    from rovi_system.scenario import load_scenario, validate_scenario
    path = Path(args.scenario)
    if not path.is_absolute() and not path.exists():
        path = package_dir() / path
    scenario = load_scenario(path)
    pick = dataclasses.replace(scenario.pick, **{k: v for k, v in (("x", args.x), ("y", args.y), ("yaw", args.yaw))
                                                 if v is not None})
    return validate_scenario(dataclasses.replace(scenario, pick=pick), str(path))


def print_event(event: PhaseEvent, stream=sys.stdout) -> None:
    if event.event == "start":
        return
    mark = {"success": "ok", "retry": "retry", "failure": "FAILED"}[event.event]
    print(f"  {event.phase:<14} {mark:<6} {event.wall_s:6.2f} s wall {event.sim_s:6.2f} s sim  {event.message}",
          file=stream, flush=True)


def run_demo(args, extra_sink: Optional[Callable[[PhaseEvent], None]] = None, workcell=None,
             stream=sys.stdout) -> int:
    """Run the demo; returns the exit code (0 success, 1 the trial failed, 2 bad input)."""
    from rovi_system.scenario import ScenarioError
    from rovi_system.trial_log import TrialLog

    try:
        scenario = load_demo_scenario(args)
        overrides = {"estimator": "ground_truth"} if args.gt_pose else (
            {"estimator": args.estimator} if args.estimator else {})
        config = load_pipeline_config(None, overrides)
        config.grasp(scenario.object)
    except (ScenarioError, ConfigError, ValueError) as error:
        print(f"demo_pick_and_place: {error}", file=sys.stderr)
        return 2
    from .pick_and_place import PickAndPlace
    from .scene import scene_from_scenario
    from .sim_workcell import SimWorkcell
    from .video import VideoRecorder

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    label = " (DIAGNOSIS ONLY: ground-truth pose)" if config.estimator == "ground_truth" else ""
    print(f"pick and place: {scenario.object} at ({scenario.pick.x:.3f}, {scenario.pick.y:.3f}) m, yaw "
          f"{math.degrees(scenario.pick.yaw):.1f} deg -> ({scenario.place.x:.3f}, {scenario.place.y:.3f}) m; "
          f"pose by {config.estimator}{label}", file=stream, flush=True)
    def sink(event):
        print_event(event, stream)
        if extra_sink is not None:
            extra_sink(event)

    graph = None
    recorder = None
    if args.backend == "ros":
        from .ros_demo import ros_pipeline_for_demo
        workcell, pipeline, graph = ros_pipeline_for_demo(args, config, out, sink)
        owns = True
    else:
        owns = workcell is None
        workcell = workcell or SimWorkcell(physics={"gui": bool(args.gui)})
        if not args.no_video:
            recorder = VideoRecorder(workcell.sim.client_id)
            workcell.frame_sink = recorder
            workcell.frame_period_s = args.video_period
        pipeline = PickAndPlace(workcell, config, event_sink=sink)
    try:
        scene = scene_from_scenario(scenario, noise_seed=scenario.seed)
        result = pipeline.run_trial(0, scene)
    finally:
        if recorder is not None:
            workcell.frame_sink = None
        if owns:
            workcell.close()
        if graph is not None:
            graph.close()
    from .trial_row import COLUMNS, trial_row
    log_path = out / "trial.csv"
    log_path.unlink(missing_ok=True)
    TrialLog(log_path, COLUMNS).append(trial_row(scenario.name, result, scene))
    summary = {"scenario": scenario.name, "backend": args.backend, "estimator": result.estimator, "diagnosis_only": label != "",
               "success": result.success, "failed_phase": result.failed_phase,
               "failed_reason": result.failed_reason, "message": result.message,
               "xy_error_m": result.xy_error_m, "tilt_rad": result.tilt_rad,
               "estimate_xy_error_m": result.estimate_xy_error_m, "grasp_width_m": result.grasp_width_m,
               "robot_obstacle_contacts": result.contact_count, "wall_s": result.wall_s, "sim_s": result.sim_s,
               "phases": [vars(p) for p in result.phases]}
    if recorder is not None and recorder.frames:
        summary["video"] = str(recorder.save_gif(out / "pick_and_place.gif"))
    (out / "result.json").write_text(json.dumps(summary, indent=2, default=float))
    verdict = "SUCCESS" if result.success else f"FAILURE in {result.failed_phase}: {result.message}"
    print(f"result: {verdict}; object {1e3 * result.xy_error_m:.1f} mm from the target, tilt "
          f"{math.degrees(result.tilt_rad):.1f} deg, {result.contact_count} robot-obstacle contacts, "
          f"{result.wall_s:.1f} s wall / {result.sim_s:.1f} s sim{label}", file=stream)
    print(f"results in {out}", file=stream)
    return 0 if result.success else 1
