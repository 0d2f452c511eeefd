"""The simulator benchmark (``rosrun bullet_sim benchmark``): real-time factor of the library at 1 kHz with the full
workcell and both controllers, the per-step cost split, sensor frame times; the node's part is in
``bullet_sim.ros_benchmark``."""
import json
import os
import time
from pathlib import Path

import numpy as np
import pybullet

from .config import ARM_CONTROLLER, GRIPPER_CONTROLLER
from .sensors import benchmark_sensors
from .simulator import load_workcell

TARGETS = {"real_time_factor": 10.0, "kinect_rgbd_cloud_ms": 150.0, "rss_mb": 1024.0}


def library_rtf(sim_s, seed):
    """Real-time factor of the library at 1 kHz over ``sim_s`` [s] of a joint sweep with the gripper closing:
    ``(summary dict, wall time per 1000-step block (N,), sensor timings)``."""
    import ur5_description
    sim = load_workcell(physics={"objects": True, "obstacles": True, "seed": seed})
    arm = sim.controller(ARM_CONTROLLER)
    t = 0.01 * np.arange(1, int(sim_s * 100) + 1)
    phase = 2 * np.pi * t / t[-1]
    Q = np.asarray(ur5_description.HOME_Q_RAD) + np.outer(0.5 - 0.5 * np.cos(phase), [0.5, 0.3, -0.4, 0.6, 0.5, 0.8])
    V = np.gradient(Q, 0.01, axis=0)
    V[-1] = 0.0
    arm.command_trajectory(arm.make_goal(arm.validate_trajectory(arm.joint_names, t, Q, V)))
    sim.controller(GRIPPER_CONTROLLER).grasp()
    blocks, cpu = [], []
    for _ in range(int(sim_s)):
        t0, c0 = time.perf_counter(), time.process_time()
        sim.step(1000)
        blocks.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    bare = []
    for _ in range(3):                       # physics alone (the arm falls a little: 100 steps only)
        t0 = time.perf_counter()
        for _ in range(100):
            pybullet.stepSimulation(physicsClientId=sim.client_id)
        bare.append((time.perf_counter() - t0) / 100)
    try:
        sensors = benchmark_sensors(sim.client_id, repeats=5)
    except Exception as e:                   # report, do not hide: the sensors are another package's part
        sensors = {"error": f"{type(e).__name__}: {e}"}
    sim.close()
    blocks = np.array(blocks)
    step_us = 1e6 * float(np.median(blocks)) / 1000
    return {"real_time_factor": 1.0 / float(np.median(blocks)), "real_time_factor_min": 1.0 / float(blocks.max()),
            "real_time_factor_cpu": 1.0 / float(np.median(cpu)),     # sim s per CPU s: less sensitive to load
            "step_us_median": step_us, "step_simulation_us": 1e6 * float(np.median(bare)),
            "python_us_per_step": step_us - 1e6 * float(np.median(bare))}, blocks, sensors


def run(out_dir, sim_seconds=5.0, node_seconds=5.0, with_node=True, seed=0):
    """Run the benchmark; writes ``out_dir``/summary.json and steps.csv (wall time of each 1000-step block) and
    returns the summary."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lib, blocks, sensors = library_rtf(sim_seconds, seed)
    summary = {"time_step_s": 0.001, "library": lib, "sensors": sensors, "targets": dict(TARGETS),
               "load_average": os.getloadavg(), "cpus": os.cpu_count()}
    if with_node:
        from .ros_benchmark import node_rtf     # rospy: only when the node is measured
        summary["node"] = node_rtf(node_seconds)
    np.savetxt(out / "steps.csv", blocks, delimiter=",", header="wall_s_per_1000_steps", comments="")
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary
