"""The pick_and_place campaign's ROS backend (``--backend ros``; imports rospy): the same trials, through the graph.

The campaign process is the orchestrator: it attaches to a running graph (ROS_MASTER_URI) or launches
``pick_and_place.launch orchestrator:=false`` on a master of its own, and runs each trial on a ``RosWorkcell``,
calling the pose-estimation and planner nodes (or, with --in-process, those libraries here).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path


class RosContext:
    """What ``trial`` uses (scenarios, seed, pipeline), on the ROS graph; ``report`` gives the summary's fields."""

    def __init__(self, config, args: argparse.Namespace, out_dir: Path, event_sink=None):
        from rovi_system.pipeline.orchestrator import package_path
        from rovi_system.pipeline.ros_graph import master_is_up
        from rovi_system.pipeline.ros_workcell import load_profile

        self.seed = args.seed
        self.scenarios = {s.name: s for s in config.campaign.scenarios}
        self.in_process = bool(args.in_process)
        profile_path = args.profile or package_path("config/sim_cell.yaml")
        profile = load_profile(profile_path)
        self.graph = None
        attach = args.graph == "attach" or (args.graph == "auto" and master_is_up())
        if args.graph == "attach" and not master_is_up():
            raise ValueError("--graph attach: no ROS master answers at ROS_MASTER_URI")
        self.real_time_factor = None
        try:
            self._start(config, args, out_dir, event_sink, attach, profile, profile_path)
        except BaseException:            # an error or Ctrl-C while the graph starts: stop what was started
            if self.graph is not None:
                self.graph.close()
            raise

    def _start(self, config, args, out_dir: Path, event_sink, attach: bool, profile, profile_path) -> None:
        import rospy

        from rovi_system.pipeline.ros_graph import LaunchedGraph
        from rovi_system.pipeline.ros_pipeline import build_ros_pipeline
        if not attach:
            # as fast as possible, the simulator takes every free cycle: niced, the pipeline's nodes get the CPU
            # first while they think (measured: 9.1 -> 7.6 s a trial, 3 per location)
            launch_args = {"real_time_factor": args.real_time_factor, "seed": args.seed,
                           "sim_nice": 10 if args.real_time_factor == 0 else 0,
                           "profile": Path(profile_path).resolve()}
            if args.pipeline_config:
                launch_args["pipeline_config"] = Path(args.pipeline_config).resolve()
            if args.record:
                launch_args.update(record=True, bag=Path(args.record).resolve())
            self.graph = LaunchedGraph(launch_args, out_dir / "graph.log")
            self.real_time_factor = args.real_time_factor
        rospy.init_node("pick_and_place_campaign", anonymous=True, disable_signals=True)  # Ctrl-C: the runner's
        t0 = time.perf_counter()
        self.workcell, self.pipeline = build_ros_pipeline(config.campaign.pipeline, profile, self.in_process,
                                                          vision_seed=args.seed, event_sink=event_sink)
        self.startup_wall_s = time.perf_counter() - t0
        self.profile = str(profile_path)

    def report(self) -> dict:
        from rovi_system.pipeline.ros_graph import node_usage
        return {"backend": "ros", "graph": "started" if self.graph is not None else "attached",
                "in_process_nodes": self.in_process, "profile": self.profile,
                "real_time_factor": self.real_time_factor, "graph_startup_wall_s": self.startup_wall_s,
                "nodes": node_usage(), "workcell_stats": self.workcell.stats()}

    def abort(self) -> None:
        """A second Ctrl-C while closing: ask the graph to stop, do not wait (the runner exits at once)."""
        if self.graph is not None:
            self.graph.abort()

    def close(self) -> None:
        import rospy
        try:
            self.workcell.close()
        finally:
            rospy.signal_shutdown("campaign done")
            if self.graph is not None:
                self.graph.close()
