"""The demo's ROS backend (``demo_pick_and_place --backend ros``; imports rospy): the trial goes through the graph,
attached to the running master or on one it launches (``pick_and_place.launch orchestrator:=false``)."""
from __future__ import annotations

from pathlib import Path


def ros_pipeline_for_demo(args, config, out_dir: Path, event_sink):
    """``(workcell, pipeline, graph)``; ``graph`` is the launched graph to close, or None when attached."""
    import rospy

    from .ros_graph import LaunchedGraph, master_is_up
    from .ros_pipeline import build_ros_pipeline

    graph = None
    if not master_is_up():
        graph = LaunchedGraph({"real_time_factor": args.real_time_factor, "gui": bool(args.gui),
                               "sim_nice": 10 if args.real_time_factor == 0 else 0},
                              out_dir / "graph.log")
    rospy.init_node("demo_pick_and_place", anonymous=True, disable_signals=True)
    workcell, pipeline = build_ros_pipeline(config, event_sink=event_sink)
    return workcell, pipeline, graph
