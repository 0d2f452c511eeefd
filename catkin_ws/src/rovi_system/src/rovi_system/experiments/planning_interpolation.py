"""planning_interpolation: the original's interpolation test (report §3.2, Table 3) on rovi_planner.

For each pick location, the 7 flange waypoints of workcell-spec §4.3 (start, orient, move down, pre-fork, fork,
pre-pick, pick) are joined by a linear trajectory (stops at every waypoint) and a rounded ("parabolic") one. The run
records, per pick location, start pose and method:
  * the duration (deterministic) against the report's Table 3, and the EE path length against the original's data;
  * planning times over the repetitions (mean, sd, median, min, max and the first call), measured around the Python
    call and inside the C++ core; the trials run in an order shuffled with the seed;
  * the joint trajectory through the analytic IK (nearest-solution rule from the home joints) and its maximum joint
    velocity against the UR5's limit (needs ur5_dynamics);
and writes CSV files, summary.json and plots to the output folder.

With ``execute`` (default on; --no-execute turns it off) every joint trajectory from the home start runs in
bullet_sim (in-process, planning_sampling.SimExecutor) on the joint position controller, in two scenes, each with
the table and a static bottle at the pick location: "original_no_obstacles", the original's own scene for this test
(its launch file spawns no obstacles), and "with_obstacles" (coffee can, mug, crate), which the original's test never
had: the spec's pre-fork and fork via points put the flange and the TCP inside the crate. It records the controller's
tracking error, the effort ratio (saturation) and the robot contacts with each model (pybullet.getContactPoints after
every physics step) in execution.csv and summary.json. The "original" starts are not executed: their first joint
state is not the home joints the sim starts from.

With ``feasibility_check`` (default on) a kinematic study (no dynamics) tells whether any joint trajectory through
the spec's waypoints could be executed: every IK solution of the start pose as q0 of the nearest-solution rule, each
conversion's status and its contacts with the table and each obstacle (feasibility.csv), the wrist centre's distance
from the base axis against d4 (the shoulder singularity, where the IK has no solution) and the waypoints inside an
obstacle (summary.json "feasibility").
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import importlib
import json
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from ros_utils.params import ConfigError, load_yaml_config, to_dict
from ros_utils.transforms import check_rigid, invert, make_transform, rot_z
from rovi_system.stats import describe
from rovi_system.experiments.common import finite_or_none, software_version

METHODS = ("lin", "par")
VARIANT_LABEL = "joint_move_to_orient"
STARTS = ("home", "original")
NUM_WAYPOINTS = 7


@dataclasses.dataclass
class StartPose:
    xyz: Tuple[float, float, float]
    R: List[List[float]]


@dataclasses.dataclass
class Reference:
    duration_lin_s: List[float]
    duration_par_s: List[float]
    path_length_lin_m: List[float]
    path_length_par_m: List[float]
    duration_rel_tolerance: float = 0.005


@dataclasses.dataclass
class PlanningInterpolationConfig:
    repetitions: int
    v_max_m_s: float
    a_max_m_s2: float
    corner_radius_m: float
    eq_radius_m: float
    export_dt_s: float
    joint_dt_s: float
    robot_base_xyz_m: Tuple[float, float, float]
    robot_base_yaw_rad: float
    home_q_rad: List[float]
    ee_T_tcp_xyz_m: Tuple[float, float, float]
    pick_locations_m: List[Tuple[float, float, float]]
    pick_offset_m: Tuple[float, float, float]
    pre_pick_offset_m: Tuple[float, float, float]
    via_points_tcp_m: List[Tuple[float, float, float]]
    starts: List[str]
    original_start_base_T_ee: List[StartPose]
    reference: Reference
    execute: bool = True                  # run the home-start joint trajectories in bullet_sim
    # Before a trajectory is sent to the controller it is swept through the scene's collision model (table and
    # obstacles, KinematicScene); one that touches anything is not executed, as on a real cell. execute_colliding
    # runs them anyway, to show that the simulator agrees (diagnosis; such runs are labelled).
    execute_colliding: bool = False
    # Sim scenes, each with the table and a static object at the pick location. "original_no_obstacles" is the
    # original's own scene for this test (test_planning_interpolation.launch: workcell.launch with obstacles false,
    # spec §7; spawn_obstacles() is used only by planning_moveit and pick_and_place, spec §1.4); "with_obstacles" adds
    # the world's obstacles, which the original's interpolation test never had (its via points lie in the crate).
    sim_scenes: Dict[str, List[str]] = dataclasses.field(default_factory=lambda: {
        "original_no_obstacles": [], "with_obstacles": ["coffecan1", "mug1", "crate1"]})
    sim_object_model: str = "bottle"
    # Kinematic feasibility (no dynamics): every IK branch of the start pose as q0 of the nearest-solution rule,
    # each joint trajectory swept through the sim's collision scene (pybullet.getClosestPoints) every
    # feasibility_stride-th sample; the robot base link (fixed on the table top) is not counted.
    feasibility_check: bool = True
    feasibility_stride: int = 5
    feasibility_obstacles: List[str] = dataclasses.field(default_factory=lambda: ["coffecan1", "mug1", "crate1"])
    # Variant "joint_move_to_orient" (labelled as such everywhere, never mixed with the spec's trajectories): a
    # joint-space rest-to-rest move from the home joints to an IK solution of waypoint `variant_from_row` (the orient
    # via point), then the spec's Cartesian trajectory from that waypoint on. Among the solutions (joints at +-pi in
    # both representations) it takes the one whose whole motion has no kinematic table contact, nearest the home
    # joints. The spec's home -> orient line cannot be followed on the wrist-up branch within the +-pi joint limits.
    variant: bool = True
    variant_from_row: int = 1
    variant_qd_max_rad_s: float = 1.0
    variant_qdd_max_rad_s2: float = 1.0

    def validate(self):
        if self.feasibility_stride < 1:
            raise ValueError(f"'feasibility_stride' must be >= 1, got {self.feasibility_stride}")
        if self.repetitions < 1:
            raise ValueError(f"'repetitions' must be >= 1, got {self.repetitions}")
        for name in ("v_max_m_s", "a_max_m_s2", "corner_radius_m", "eq_radius_m", "export_dt_s", "joint_dt_s"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"'{name}' must be positive, got {getattr(self, name)}")
        if len(self.home_q_rad) != 6:
            raise ValueError(f"'home_q_rad' needs 6 joint angles, got {len(self.home_q_rad)}")
        if len(self.via_points_tcp_m) != NUM_WAYPOINTS - 3:
            raise ValueError(f"'via_points_tcp_m' needs {NUM_WAYPOINTS - 3} points, got {len(self.via_points_tcp_m)}")
        unknown = sorted(set(self.starts) - set(STARTS))
        if unknown or not self.starts:
            raise ValueError(f"'starts' must be a non-empty subset of {list(STARTS)}, got {self.starts}")
        n = len(self.pick_locations_m)
        if len(self.original_start_base_T_ee) != n:
            raise ValueError(f"'original_start_base_T_ee' needs one pose per pick location ({n})")
        for i, start in enumerate(self.original_start_base_T_ee):
            check_rigid(make_transform(start.xyz, R=start.R), f"'original_start_base_T_ee[{i}]'", tol=1e-5)
        ref = self.reference
        for name in ("duration_lin_s", "duration_par_s", "path_length_lin_m", "path_length_par_m"):
            if len(getattr(ref, name)) != n:
                raise ValueError(f"'reference/{name}' needs {n} values, one per pick location")


def default_config_path() -> Path:
    """config/experiments/planning_interpolation.yaml of the rovi_system package (source or install space)."""
    try:
        import rospkg

        return Path(rospkg.RosPack().get_path("rovi_system")) / "config" / "experiments" / "planning_interpolation.yaml"
    except Exception:  # rospkg missing or package not on ROS_PACKAGE_PATH: use the source tree
        return Path(__file__).resolve().parents[3] / "config" / "experiments" / "planning_interpolation.yaml"


def load_config(path=None) -> PlanningInterpolationConfig:
    return load_yaml_config(PlanningInterpolationConfig, path or default_config_path())


# --- waypoints -------------------------------------------------------------------------------------------------------

def home_base_T_ee(config, kinematics) -> np.ndarray:
    """The flange at the home joints, by the project's FK."""
    return np.asarray(kinematics.fwd_kin(np.asarray(config.home_q_rad, dtype=float)), dtype=float)


def waypoints_base_T_ee(config, pick_index: int, start_base_T_ee) -> np.ndarray:
    """The 7 flange waypoints (7, 4, 4) in the robot base: the start, the 4 TCP via points, pre-pick and pick.

    Every TCP target has the identity orientation in the world (the side grasp); the flange pose follows as
    base_T_ee = base_T_world @ world_T_tcp @ tcp_T_ee (the original's get_ee_given_pose_at_tcp).
    """
    if not 0 <= pick_index < len(config.pick_locations_m):
        raise ValueError(f"pick_index must be in [0, {len(config.pick_locations_m)}), got {pick_index}")
    base_T_world = invert(make_transform(config.robot_base_xyz_m) @ rot_z(config.robot_base_yaw_rad))
    tcp_T_ee = invert(make_transform(config.ee_T_tcp_xyz_m))
    world_T_obj = make_transform(config.pick_locations_m[pick_index])
    world_T_tcps = [make_transform(p) for p in config.via_points_tcp_m]
    world_T_tcps += [world_T_obj @ make_transform(config.pre_pick_offset_m),
                     world_T_obj @ make_transform(config.pick_offset_m)]
    rows = [check_rigid(np.asarray(start_base_T_ee, dtype=float), "start_base_T_ee", tol=1e-5)]
    rows += [base_T_world @ world_T_tcp @ tcp_T_ee for world_T_tcp in world_T_tcps]
    return np.array(rows)


def start_pose(config, start: str, pick_index: int, home_T) -> np.ndarray:
    if start == "home":
        return home_T
    pose = config.original_start_base_T_ee[pick_index]
    return make_transform(pose.xyz, R=pose.R)


# --- kinematic feasibility (no dynamics) -----------------------------------------------------------------------------

class KinematicScene:
    """The sim's collision scene (table and the given world obstacles) for kinematic sweeps: the arm joints are set,
    physics is never stepped. Distances are pybullet.getClosestPoints between the robot and each model; the robot
    base link is skipped (it stands on the table top, a static pair that the physics never reports either)."""

    ARM_CONTROLLER = "ur5_joint_position_controller"

    def __init__(self, obstacles, max_distance_m: float = 0.10):
        import pybullet
        from bullet_sim import load_workcell

        self._pb = pybullet
        self.sim = load_workcell(physics={"obstacles": True, "objects": False})
        missing = [o for o in obstacles if o not in self.sim.model_names()]
        if missing:
            self.sim.close()
            raise ValueError(f"KinematicScene: obstacles {missing} are not in the sim's world "
                             f"(has {sorted(self.sim.model_names())})")
        self.models = ["table", *obstacles]
        self.max_distance_m = float(max_distance_m)
        self._robot = self.sim.body_id(self.sim.config.robot_name)
        self._arm = list(self.sim.controller(self.ARM_CONTROLLER).joint_names)
        self._links = {index: name for name, index in self.sim.robot.links.items()}

    def aabb(self, model: str):
        """World AABB (lo, hi) of a model as pybullet sees it (includes its small collision margin)."""
        lo, hi = self._pb.getAABB(self.sim.body_id(model), -1, physicsClientId=self.sim.client_id)
        return np.asarray(lo), np.asarray(hi)

    def sweep(self, times_s, q_rad, stride: int = 1) -> Dict[str, dict]:
        """Per model: the smallest robot-model distance over the samples (None when all are farther than
        max_distance_m), its time and robot link, the samples in contact (distance <= 0), the first contact time and
        the robot links in contact. Samples with NaN joints (unreachable) are skipped."""
        pb, c = self._pb, self.sim.client_id
        out = {m: {"min_distance_m": None, "min_at_s": None, "min_link": None, "contact_samples": 0,
                   "first_contact_s": None, "contact_links": set()} for m in self.models}
        bodies = {m: self.sim.body_id(m) for m in self.models}
        checked = 0
        for k in range(0, len(times_s), stride):
            q = q_rad[k]
            if not np.all(np.isfinite(q)):
                continue
            checked += 1
            self.sim.hardware.reset(dict(zip(self._arm, (float(v) for v in q))))
            for m, body in bodies.items():
                points = [p for p in pb.getClosestPoints(self._robot, body, self.max_distance_m, physicsClientId=c)
                          if p[3] >= 0]
                if not points:
                    continue
                entry = out[m]
                nearest = min(points, key=lambda p: p[8])
                if entry["min_distance_m"] is None or nearest[8] < entry["min_distance_m"]:
                    entry.update(min_distance_m=float(nearest[8]), min_at_s=float(times_s[k]),
                                 min_link=self._links.get(nearest[3], str(nearest[3])))
                touching = [p for p in points if p[8] <= 0.0]
                if touching:
                    entry["contact_samples"] += 1
                    if entry["first_contact_s"] is None:
                        entry["first_contact_s"] = float(times_s[k])
                    entry["contact_links"].update(self._links.get(p[3], str(p[3])) for p in touching)
        for entry in out.values():
            entry["contact_links"] = sorted(entry["contact_links"])
            entry["checked_samples"] = checked
        return out

    def close(self) -> None:
        self.sim.close()


def wrist_centre_radius_m(poses_base_T_ee, d6_m: float) -> np.ndarray:
    """Distance of the wrist centre (flange minus d6 along the flange +y approach axis, the joint-6 axis) from the
    base z axis, per pose. The UR5's analytic IK has no solution where it is below d4 (shoulder singularity)."""
    P = np.asarray(poses_base_T_ee, dtype=float)
    wc = P[:, :3, 3] - d6_m * P[:, :3, 1]
    return np.hypot(wc[:, 0], wc[:, 1])


def waypoint_obstacle_report(config, waypoints, scene) -> List[dict]:
    """Which waypoints put the flange or the TCP inside an obstacle's AABB (world frame, from the sim)."""
    world_T_base = make_transform(config.robot_base_xyz_m) @ rot_z(config.robot_base_yaw_rad)
    ee_T_tcp = make_transform(config.ee_T_tcp_xyz_m)
    boxes = {m: scene.aabb(m) for m in scene.models if m != "table"}
    rows = []
    for row, base_T_ee in enumerate(waypoints):
        world_T_ee = world_T_base @ base_T_ee
        points = {"flange": world_T_ee[:3, 3], "tcp": (world_T_ee @ ee_T_tcp)[:3, 3]}
        for model, (lo, hi) in boxes.items():
            for name, p in points.items():
                if np.all(p >= lo) and np.all(p <= hi):
                    rows.append({"row": row, "frame": name, "world_xyz_m": [round(float(v), 4) for v in p],
                                 "inside": model, "below_top_m": round(float(hi[2] - p[2]), 4),
                                 "aabb_lo_m": [round(float(v), 4) for v in lo],
                                 "aabb_hi_m": [round(float(v), 4) for v in hi]})
    return rows


def feasibility_study(rp, config, kinematics, waypoints, pick_indices) -> Tuple[dict, List[list], dict]:
    """For every home-start trajectory: the IK branches of the start pose as q0 of the nearest rule, each one's
    conversion status, joint-velocity ratio and kinematic contacts with the table and each obstacle; the shoulder
    singularity along the Cartesian path; the waypoints inside obstacles; with ``variant`` the joint_move_to_orient
    variant. Returns (summary, CSV rows, {(pick, method): variant joint samples (t, q, qd)})."""
    scene = KinematicScene(config.feasibility_obstacles)
    d4, d6 = float(kinematics.DH["d4"]), float(kinematics.DH["d6"])
    home_q = np.asarray(config.home_q_rad, dtype=float)
    rows, per_trajectory, in_obstacles, variant_samples = [], [], {}, {}
    try:
        for pick in pick_indices:
            W = waypoints[(pick, "home")]
            in_obstacles[pick] = waypoint_obstacle_report(config, W, scene)
            starts = _start_candidates(kinematics, W[0])
            for method in METHODS:
                traj = plan(rp, method, W, config)
                _, poses = traj.sample(config.joint_dt_s)
                radius = wrist_centre_radius_m(poses, d6)
                branches = []
                for b, q0 in enumerate(starts):
                    result = rp.to_joint_trajectory(traj, config.joint_dt_s, q0, kinematics=kinematics)
                    hits = scene.sweep(result.times_s, result.q_rad, config.feasibility_stride)
                    table_free = hits["table"]["contact_samples"] == 0
                    obstacles_free = all(hits[m]["contact_samples"] == 0 for m in config.feasibility_obstacles)
                    entry = {
                        "branch": b, "q0_rad": [round(float(v), 4) for v in q0],
                        "is_home_joints": bool(np.allclose(q0, home_q, atol=1e-3)),
                        "status": result.status.name, "unreachable_samples": int(len(result.unreachable_indices)),
                        "max_qd_ratio": float(np.nanmax(result.max_abs_qd_rad_s / result.qd_limit_rad_s)),
                        "end_q_rad": [round(float(v), 4) for v in result.q_rad[-1]],
                        "contacts": hits,
                        "feasible_original_scene": bool(result.ok and table_free),
                        "feasible_with_obstacles": bool(result.ok and table_free and obstacles_free),
                    }
                    branches.append(entry)
                    for m, h in hits.items():
                        rows.append([pick, method, b, int(entry["is_home_joints"]), entry["status"],
                                     entry["unreachable_samples"], f"{entry['max_qd_ratio']:.4g}", m,
                                     h["contact_samples"], h["checked_samples"],
                                     "" if h["first_contact_s"] is None else f"{h['first_contact_s']:.2f}",
                                     "" if h["min_distance_m"] is None else f"{h['min_distance_m']:.4f}",
                                     h["min_link"] or "", " ".join(h["contact_links"])])
                singular = radius < d4
                per_trajectory.append({
                    "pick_index": pick, "method": method,
                    "min_wrist_centre_radius_m": float(radius.min()),
                    "min_wrist_centre_radius_at_s": float(config.joint_dt_s * int(np.argmin(radius))),
                    "d4_m": d4, "samples_inside_shoulder_singularity": int(singular.sum()),
                    "branches": branches,
                    "any_branch_feasible_original_scene": any(e["feasible_original_scene"] for e in branches),
                    "any_branch_feasible_with_obstacles": any(e["feasible_with_obstacles"] for e in branches),
                })
                if config.variant:
                    per_trajectory[-1]["variant"], samples = joint_move_variant(rp, config, kinematics, scene, W,
                                                                                method)
                    if samples is not None:
                        variant_samples[(pick, method)] = samples
    finally:
        scene.close()
    summary = {
        "method": ("kinematic (no dynamics): each IK solution of the start pose (joints at +-pi in both "
                   "representations) as q0 of the nearest-solution rule, "
                   f"joints set in the sim every {config.feasibility_stride} samples ({config.joint_dt_s} s grid), "
                   "pybullet.getClosestPoints robot-model (robot base link skipped); contact = distance <= 0"),
        "waypoints_inside_obstacles": {str(k): v for k, v in in_obstacles.items()},
        "trajectories": per_trajectory,
        "any_trajectory_feasible_original_scene": any(t["any_branch_feasible_original_scene"] for t in per_trajectory),
        "any_trajectory_feasible_with_obstacles": any(t["any_branch_feasible_with_obstacles"] for t in per_trajectory),
    }
    return summary, rows, variant_samples


def _start_candidates(kinematics, base_T_ee) -> np.ndarray:
    """Every IK solution of a pose, each joint at +-pi also in its other representation (within [-pi, pi])."""
    solutions, counts = kinematics.inv_kin_batch(np.asarray(base_T_ee, dtype=float)[None])
    out = []
    for q in np.asarray(solutions)[0][: int(np.asarray(counts)[0])]:
        variants = [np.array(q, dtype=float)]
        for j in np.flatnonzero(np.abs(np.abs(q) - np.pi) <= 1e-6):
            variants += [np.where(np.arange(6) == j, -v[j], v) for v in variants]
        out.extend(variants)
    return np.array(out)


def joint_move_variant(rp, config, kinematics, scene, W, method) -> Tuple[dict, object]:
    """The "joint_move_to_orient" variant for one pick/method: (summary entry, samples (t, q, qd) or None).

    Every start candidate at waypoint variant_from_row is converted with the nearest rule; the joint move from home
    and the converted Cartesian part are swept through the kinematic scene; the chosen candidate is the one with an
    OK conversion, no table contact over the whole motion and the smallest joint distance from home."""
    import ur5_planner as up

    row = config.variant_from_row
    traj = plan(rp, method, W[row:], config)
    home = np.asarray(config.home_q_rad, dtype=float)
    candidates, chosen = [], None
    for q_s in _start_candidates(kinematics, W[row]):
        conv = rp.to_joint_trajectory(traj, config.joint_dt_s, q_s, kinematics=kinematics)
        move = up.linear_trajectory(np.array([home, q_s]), config.variant_qd_max_rad_s,
                                    config.variant_qdd_max_rad_s2, config.joint_dt_s)
        t = np.concatenate([move.t_s, move.duration_s + conv.times_s[1:]])
        q = np.concatenate([move.q_rad, conv.q_rad[1:]])
        qd = np.concatenate([move.qd_rad_s, conv.qd_rad_s[1:]])
        hits = scene.sweep(t, q, config.feasibility_stride) if conv.ok else None
        entry = {"q_start_rad": [round(float(v), 4) for v in q_s], "status": conv.status.name,
                 "max_qd_ratio": float(np.nanmax(conv.max_abs_qd_rad_s / conv.qd_limit_rad_s)),
                 "joint_move_s": float(move.duration_s), "distance_from_home_rad": float(np.linalg.norm(q_s - home)),
                 "contacts": hits,
                 "table_free": bool(hits is not None and hits["table"]["contact_samples"] == 0),
                 "obstacles_free": bool(hits is not None and all(hits[m]["contact_samples"] == 0
                                                                 for m in config.feasibility_obstacles))}
        candidates.append(entry)
        if entry["table_free"] and (chosen is None or entry["distance_from_home_rad"]
                                    < chosen[0]["distance_from_home_rad"]):
            chosen = (entry, (t, q, qd), conv)
    summary = {
        "label": "variant joint_move_to_orient: NOT the spec's trajectory (home -> orient is a joint move)",
        "from_row": row, "cartesian_duration_s": float(traj.duration_s), "candidates": candidates,
        "chosen": None if chosen is None else candidates.index(chosen[0]),
    }
    if chosen is None:
        summary["reason"] = "no start candidate gives an OK conversion without kinematic table contact"
        return summary, None
    entry, samples, conv = chosen
    summary.update(total_duration_s=float(samples[0][-1]), q_start_rad=entry["q_start_rad"],
                   joint_move_s=entry["joint_move_s"], obstacles_free=entry["obstacles_free"],
                   max_qd_ratio=entry["max_qd_ratio"])
    return summary, samples


# --- planning --------------------------------------------------------------------------------------------------------

def plan(rp, method: str, waypoints, config):
    if method == "lin":
        return rp.traj_lin(waypoints, config.v_max_m_s, config.a_max_m_s2, config.eq_radius_m)
    return rp.traj_par(waypoints, config.v_max_m_s, config.a_max_m_s2, config.corner_radius_m, config.eq_radius_m)



def _write_csv(path: Path, header, rows):
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)


def _load_kinematics():
    try:
        return importlib.import_module("ur5_dynamics"), None
    except ImportError as error:
        return None, f"ur5_dynamics cannot be imported ({error})"


def run(config: PlanningInterpolationConfig, out_dir, seed: int, *, with_plots: bool = True,
        kinematics=None) -> dict:
    """Run the experiment, write its files to out_dir and return the summary (also saved as summary.json).

    kinematics: the ur5_dynamics module (default: imported). Without it only the "original" start can run (the
    "home" start needs the FK) and the joint conversion is skipped, which the summary states.
    """
    import rovi_planner as rp

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    kin_error = None
    if kinematics is None:
        kinematics, kin_error = _load_kinematics()
    if kinematics is not None:
        home_T, home_source = home_base_T_ee(config, kinematics), "ur5_dynamics.fwd_kin(home_q_rad)"
    elif "home" in config.starts:
        raise RuntimeError(f"the 'home' start needs the home flange pose by FK, but {kin_error}; "
                           "run with starts [original] only")
    else:
        home_T, home_source = None, "not used"

    cases = [(pick, start) for pick in range(len(config.pick_locations_m)) for start in config.starts]
    waypoints = {case: waypoints_base_T_ee(config, case[0], start_pose(config, case[1], case[0], home_T))
                 for case in cases}

    # Planning times: every (case, method) repetition once, in an order shuffled with the seed.
    rng = np.random.default_rng(seed)
    trials = [(case, method, rep) for case in cases for method in METHODS for rep in range(config.repetitions)]
    order = rng.permutation(len(trials))
    timing_rows, durations = [], {}
    for position, index in enumerate(order):
        (pick, start), method, rep = trials[index]
        t0 = time.perf_counter_ns()
        traj = plan(rp, method, waypoints[(pick, start)], config)
        call_ms = (time.perf_counter_ns() - t0) * 1e-6
        durations.setdefault((pick, start, method), set()).add(traj.duration_s)
        timing_rows.append([pick, config.pick_locations_m[pick][0], start, method, rep, position, f"{call_ms:.6f}",
                            f"{traj.build_time_s * 1e3:.6f}", f"{traj.duration_s:.9f}"])
    timing_rows.sort(key=lambda r: (r[0], r[2], r[3], r[4]))
    _write_csv(out / "plan.csv", ["pick_index", "pick_x_m", "start", "method", "repetition", "run_position",
                                  "planning_time_ms", "core_time_ms", "duration_s"], timing_rows)

    feasibility, variant_samples = {
        "status": "not_run", "reason": "feasibility_check is off, no home start, or no ur5_dynamics"}, {}
    if config.feasibility_check and kinematics is not None and "home" in config.starts:
        feasibility, feasibility_rows, variant_samples = feasibility_study(
            rp, config, kinematics, waypoints, range(len(config.pick_locations_m)))
        _write_csv(out / "feasibility.csv", ["pick_index", "method", "branch", "is_home_joints", "status",
                                             "unreachable_samples", "max_qd_ratio", "model", "contact_samples",
                                             "checked_samples", "first_contact_s", "min_distance_m", "min_link",
                                             "contact_links"], feasibility_rows)
    waypoint_rows, sample_rows, joint_rows, results = [], [], [], []
    trajectories, joint_results = {}, {}
    executors, checkers = {}, {}
    if config.execute and kinematics is not None and "home" in config.starts:
        from rovi_system.experiments.planning_sampling import SimExecutor
        executors = {name: SimExecutor(obstacles, config.sim_object_model, make_transform(config.pick_locations_m[0]),
                                       config.joint_dt_s) for name, obstacles in config.sim_scenes.items()}
        checkers = {name: KinematicScene(obstacles) for name, obstacles in config.sim_scenes.items()}
    ref = config.reference
    for pick, start in cases:
        W = waypoints[(pick, start)]
        for row, T in enumerate(W):
            waypoint_rows.append([pick, start, row] + [f"{v:.9g}" for v in T.reshape(-1)])
        for method in METHODS:
            traj = plan(rp, method, W, config)
            trajectories[(pick, start, method)] = traj
            t_s, P, V, _ = traj.sample_states(config.export_dt_s)
            speed = np.linalg.norm(V[:, :3], axis=1)
            for t, T, v, s in zip(t_s, P, V, speed):
                sample_rows.append([pick, start, method, f"{t:.6f}", *(f"{x:.7f}" for x in T[:3, 3]),
                                    *(f"{x:.7f}" for x in v), f"{s:.7f}"])
            mine = [r for r in timing_rows if (r[0], r[2], r[3]) == (pick, start, method)]
            call_ms = [float(r[6]) for r in mine]
            core_ms = [float(r[7]) for r in mine]
            first_call_ms = float(min(mine, key=lambda r: r[5])[6])  # the earliest of this case in the run order
            ref_duration = (ref.duration_lin_s if method == "lin" else ref.duration_par_s)[pick]
            ref_length = (ref.path_length_lin_m if method == "lin" else ref.path_length_par_m)[pick]
            rel_error = traj.duration_s / ref_duration - 1.0
            entry = {
                "pick_index": pick, "pick_x_m": config.pick_locations_m[pick][0], "start": start, "method": method,
                "duration_s": traj.duration_s,
                "deterministic": len(durations[(pick, start, method)]) == 1,
                "table3_duration_s": ref_duration, "duration_rel_error": rel_error,
                "within_tolerance": abs(rel_error) <= ref.duration_rel_tolerance,
                "path_length_kdl_m": traj.path_length_m, "path_length_sampled_m": rp.sampled_path_length_m(P),
                "spec_path_length_m": ref_length,
                "max_speed_m_s": float(speed.max()),
                "planning_time_ms": dict(describe(call_ms), first_call=first_call_ms),
                "core_time_ms": describe(core_ms),
            }
            entry["joint"], joint_results[(pick, start, method)] = _convert_to_joints(
                rp, traj, config, kinematics, kin_error, joint_rows, pick, start, method)
            entry["sim_execution"] = {name: _execute(executor, checkers[name], config, config.sim_scenes[name],
                                                     joint_results[(pick, start, method)], pick, start)
                                      for name, executor in executors.items()} or {
                "status": "not_run", "reason": "execute is off, no home start, or no joint trajectories"}
            results.append(entry)

    _write_csv(out / "waypoints.csv", ["pick_index", "start", "row"] + [f"T{r}{c}" for r in range(4) for c in range(4)],
               waypoint_rows)
    _write_csv(out / "samples.csv", ["pick_index", "start", "method", "t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s",
                                     "vz_m_s", "wx_rad_s", "wy_rad_s", "wz_rad_s", "speed_m_s"], sample_rows)
    if joint_rows:
        _write_csv(out / "joints.csv", ["pick_index", "start", "method", "t_s"] + [f"q{j}_rad" for j in range(1, 7)]
                   + [f"qd{j}_rad_s" for j in range(1, 7)], joint_rows)

    variant_runs = []
    for (pick, method), (t, q, qd) in sorted(variant_samples.items()):
        for name, executor in executors.items():
            e = _pre_execution_check(checkers[name], config, t, q)
            if e is None or config.execute_colliding:
                executor.move_object(make_transform(config.pick_locations_m[pick]))
                metrics = executor.execute_samples(t, q, qd)
                e = dict(metrics.to_dict(), status="run", executed_despite_check=e is not None)
            e.update(pick_index=pick, method=method, scene=name, start="home", label=VARIANT_LABEL)
            variant_runs.append(e)
    for checker in checkers.values():
        checker.close()
    execution_rows = []
    runs = [(r, scene, e) for r in results for scene, e in
            (r["sim_execution"].items() if "status" not in r["sim_execution"] else ())]
    runs += [(dict(e, start=f"home/{VARIANT_LABEL}"), e["scene"], e) for e in variant_runs]
    for r, scene, e in runs:
        run_ = e.get("status") == "run"
        execution_rows.append([
            r["pick_index"], r["start"], r["method"], scene, " ".join(config.sim_scenes[scene]) or "-",
            "yes" if run_ else "no", e.get("reason", "") if not run_ else e["message"],
            int(bool(e.get("ok"))) if run_ else "", f"{e['executed_s']:.3f}" if run_ else "",
            f"{e['max_tracking_error_rad']:.6g}" if run_ else "",
            *([e["contact_steps"].get(m, 0) for m in ["table", "object", *config.feasibility_obstacles]]
              if run_ else [""] * (2 + len(config.feasibility_obstacles))),
            " ".join(f"{m}:{'/'.join(v)}" for m, v in e.get("contact_links", {}).items()) if run_ else ""])
    _write_csv(out / "execution.csv", ["pick_index", "start", "method", "scene", "scene_obstacles", "executed",
                                       "reason_or_message", "controller_ok", "executed_s", "max_tracking_error_rad",
                                       "contact_steps_table", "contact_steps_object",
                                       *[f"contact_steps_{m}" for m in config.feasibility_obstacles],
                                       "contact_links"], execution_rows)

    all_times = {m: [float(r[6]) for r in timing_rows if r[3] == m] for m in METHODS}
    reproduced = [r for r in results if r["start"] == "original"]
    summary = {
        "experiment": "planning_interpolation",
        "seed": seed,
        "software_version": software_version(),
        "config": to_dict(config),
        "home_start_source": home_source,
        "home_start_base_T_ee": None if home_T is None else home_T.tolist(),
        "results": results,
        "planning_time_ms_all": {m: describe(v) for m, v in all_times.items()},
        # The first trajectory this process built (any case): it pays for the first-use costs.
        "first_trial": dict(zip(("pick_index", "start", "method", "planning_time_ms"),
                                [(r[0], r[2], r[3], float(r[6])) for r in timing_rows if r[5] == 0][0])),
        "table3_reproduced": bool(reproduced) and all(r["within_tolerance"] for r in reproduced),
        "feasibility": feasibility,
        "collision_free_target": _collision_target(results, variant_runs, feasibility),
        "variant_execution": {"label": VARIANT_LABEL, "note": (
            "NOT the spec's trajectory: a joint-space move from the home joints to the wrist-up elbow-up IK solution "
            "of the orient via point, then the spec's Cartesian trajectory from the orient via point on"),
            "runs": variant_runs},
        "sim_execution": {name: _execution_summary(name, config, results) for name in executors} or {
            "status": "not_run", "reason": "execute is off, no home start, or no joint trajectories (ur5_dynamics)"},
    }
    for executor in executors.values():
        executor.close()
    (out / "summary.json").write_text(json.dumps(finite_or_none(summary), indent=2, allow_nan=False))
    if with_plots:
        write_plots(out, config, waypoints, trajectories, joint_results, timing_rows)
    return summary



def _collision_target(results, variant_runs, feasibility) -> dict:
    """The planning target "every executed trajectory collision-free in the sim", per trajectory kind and scene:
    runs, runs without any robot contact (table, object, obstacles) and runs the controller finished."""
    def tally(runs):
        out = {}
        for scene, e in runs:
            t = out.setdefault(scene, {"executed": 0, "contact_free": 0, "controller_ok": 0})
            t["executed"] += 1
            t["contact_free"] += int(sum(e["contact_steps"].values()) == 0)
            t["controller_ok"] += int(bool(e["ok"]))
        return out

    spec = [(scene, e) for r in results if "status" not in r["sim_execution"]
            for scene, e in r["sim_execution"].items() if e.get("status") == "run"]
    not_run = [(r["pick_index"], r["method"], scene, e.get("reason", "")) for r in results if r["start"] == "home"
               for scene, e in r["sim_execution"].items() if isinstance(e, dict) and e.get("status") != "run"]
    return {
        "spec_trajectories": tally(spec), "spec_trajectories_not_executed": not_run,
        VARIANT_LABEL: tally([(e["scene"], e) for e in variant_runs if e.get("status") == "run"]),
        f"{VARIANT_LABEL}_not_executed": [(e["pick_index"], e["method"], e["scene"], e["reason"])
                                          for e in variant_runs if e.get("status") != "run"],
        "executed_despite_the_check": sum(bool(e.get("executed_despite_check")) for _, e in spec)
        + sum(bool(e.get("executed_despite_check")) for e in variant_runs),
        "spec_waypoints_kinematically_feasible_original_scene": feasibility.get(
            "any_trajectory_feasible_original_scene"),
        "spec_waypoints_kinematically_feasible_with_obstacles": feasibility.get(
            "any_trajectory_feasible_with_obstacles"),
    }


def _pre_execution_check(checker, config, times_s, q_rad) -> Optional[dict]:
    """None if the joint trajectory touches nothing in the checker's scene, else why it must not run."""
    hits = checker.sweep(times_s, q_rad, config.feasibility_stride)
    touched = {m: h for m, h in hits.items() if h["contact_samples"] > 0}
    if not touched:
        return None
    first = min(touched, key=lambda m: touched[m]["first_contact_s"])
    return {"status": "rejected", "reason": (
        f"pre-execution collision check: {'+'.join(touched[first]['contact_links'])} touches {first} from "
        f"t = {touched[first]['first_contact_s']:.2f} s" + (f" (also {', '.join(m for m in touched if m != first)})"
                                                            if len(touched) > 1 else ""))}


def _execute(executor, checker, config, obstacles, joint_result, pick, start) -> dict:
    """Run one joint trajectory in the sim (home starts only) after the pre-execution collision check; its metrics,
    or why it did not run."""
    if start != "home":
        return {"status": "not_run", "reason": "only home starts run: the sim starts at the home joints"}
    if joint_result is None or joint_result.status.name != "OK":
        return {"status": "not_run", "reason": "no valid joint trajectory"}
    rejected = _pre_execution_check(checker, config, joint_result.times_s, joint_result.q_rad)
    if rejected is not None and not config.execute_colliding:
        return rejected
    executor.move_object(make_transform(config.pick_locations_m[pick]))
    metrics = executor.execute_samples(joint_result.times_s, joint_result.q_rad, joint_result.qd_rad_s)
    out = metrics.to_dict()
    out.update(status="run", obstacle_contacts=metrics.contacts(obstacles), executed_despite_check=rejected is not None,
               table_contacts=metrics.contacts(["table"]), object_contacts=metrics.contacts(["object"]))
    return out


def _execution_summary(scene, config, results) -> dict:
    run_ = [r["sim_execution"][scene] for r in results if r["sim_execution"].get(scene, {}).get("status") == "run"]
    rejected = [f"pick {r['pick_index']} {r['method']}: {r['sim_execution'][scene]['reason']}" for r in results
                if r["sim_execution"].get(scene, {}).get("status") == "rejected"]
    if not run_:
        return {"status": "not_run", "reason": "no home start with a valid, collision-free joint trajectory",
                "rejected_by_pre_execution_check": rejected}
    return {
        "status": "run", "trajectories": len(run_), "controller_succeeded": sum(bool(e["ok"]) for e in run_),
        "rejected_by_pre_execution_check": rejected,
        "max_tracking_error_rad": max(e["max_tracking_error_rad"] for e in run_),
        "max_effort_ratio": max(e["max_effort_ratio"] for e in run_),
        "saturated_cycles": sum(e["saturated_cycles"] for e in run_),
        "obstacle_contact_steps": sum(e["obstacle_contacts"] for e in run_),
        "table_contact_steps": sum(e["table_contacts"] for e in run_),
        "object_contact_steps": sum(e["object_contacts"] for e in run_),
        "method": ("home-start joint trajectories (IK at every joint_dt_s sample) on ur5_joint_position_controller "
                   "in bullet_sim with the table, obstacles [" + ", ".join(config.sim_scenes[scene]) + "] and a static "
                   f"{config.sim_object_model} at the pick location; contacts = physics steps with a robot contact "
                   "point (distance <= 0)"),
    }


def _convert_to_joints(rp, traj, config, kinematics, kin_error, joint_rows, pick, start, method):
    """The joint trajectory from the home joints, its summary entry, and its CSV rows (appended to joint_rows)."""
    if kinematics is None:
        return {"status": "skipped", "reason": kin_error}, None
    result = rp.to_joint_trajectory(traj, config.joint_dt_s, config.home_q_rad, kinematics=kinematics)
    for t, q, qd in zip(result.times_s, result.q_rad, result.qd_rad_s):
        joint_rows.append([pick, start, method, f"{t:.6f}", *(f"{v:.7f}" for v in q), *(f"{v:.7f}" for v in qd)])
    return {
        "status": result.status.name, "message": result.message, "samples": int(len(result.times_s)),
        "max_abs_qd_rad_s": result.max_abs_qd_rad_s.tolist(), "qd_limit_rad_s": result.qd_limit_rad_s.tolist(),
        "max_qd_ratio": result.max_qd_ratio, "start_jump_rad": result.start_jump_rad,
        "unreachable_samples": int(len(result.unreachable_indices)),
        "violation_index": result.violation_index, "violation_time_s": result.violation_time_s,
    }, result


# --- plots -----------------------------------------------------------------------------------------------------------

def write_plots(out: Path, config, waypoints, trajectories, joint_results, timing_rows):
    """paths_<start>.png (3D and top view, base frame, like the report's Fig. 11), velocity_<start>.png (speed and
    velocity components, like Figs. 9 and 10), joint_velocity_<start>.png and planning_time.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"lin": "tab:blue", "par": "tab:orange"}
    labels = {"lin": "linear", "par": "parabolic (rounded)"}
    picks = range(len(config.pick_locations_m))
    for start in config.starts:
        fig = plt.figure(figsize=(11, 4.2 * len(picks)))
        for pick in picks:
            W = waypoints[(pick, start)]
            ax3 = fig.add_subplot(len(picks), 2, 2 * pick + 1, projection="3d")
            ax2 = fig.add_subplot(len(picks), 2, 2 * pick + 2)
            for method in METHODS:
                _, P = trajectories[(pick, start, method)].sample(config.export_dt_s)
                p = P[:, :3, 3]
                ax3.plot(p[:, 0], p[:, 1], p[:, 2], color=colours[method], label=labels[method])
                ax2.plot(p[:, 0], p[:, 1], color=colours[method], label=labels[method])
            ax3.scatter(W[:, 0, 3], W[:, 1, 3], W[:, 2, 3], color="k", s=12, label="waypoints")
            ax2.scatter(W[:, 0, 3], W[:, 1, 3], color="k", s=12, label="waypoints")
            for row, T in enumerate(W):
                ax2.annotate(str(row), T[:2, 3], textcoords="offset points", xytext=(4, 4), fontsize=8)
            x_world = config.pick_locations_m[pick][0]
            ax3.set_title(f"pick {pick} (x = {x_world:.2f} m), start: {start}")
            ax3.set_xlabel("x [m]"), ax3.set_ylabel("y [m]"), ax3.set_zlabel("z [m]")
            ax2.set_title("top view (base frame)")
            ax2.set_xlabel("x [m]"), ax2.set_ylabel("y [m]"), ax2.set_aspect("equal"), ax2.grid(alpha=0.3)
            ax2.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / f"paths_{start}.png", dpi=110)
        plt.close(fig)

        fig, axes = plt.subplots(len(picks), 2, figsize=(12, 3.2 * len(picks)), squeeze=False, sharey=True)
        for pick in picks:
            for col, method in enumerate(METHODS):
                traj = trajectories[(pick, start, method)]
                t, _, V, _ = traj.sample_states(config.export_dt_s)
                ax = axes[pick][col]
                for k, name in enumerate("xyz"):
                    ax.plot(t, V[:, k], lw=1, label=f"v{name}")
                ax.plot(t, np.linalg.norm(V[:, :3], axis=1), color="k", lw=1.5, label="|v|")
                for t_end in traj.segment_end_times_s[:-1]:
                    ax.axvline(t_end, color="grey", lw=0.5, ls=":")
                ax.set_title(f"pick {pick}, {labels[method]}: {traj.duration_s:.2f} s")
                ax.set_xlabel("t [s]"), ax.set_ylabel("EE velocity [m/s]"), ax.grid(alpha=0.3)
        axes[0][0].legend(fontsize=8, ncol=4)
        fig.tight_layout()
        fig.savefig(out / f"velocity_{start}.png", dpi=110)
        plt.close(fig)

        if all(joint_results.get((pick, start, m)) is not None for pick in picks for m in METHODS):
            fig, axes = plt.subplots(len(picks), 2, figsize=(12, 3.2 * len(picks)), squeeze=False, sharey=True)
            for pick in picks:
                for col, method in enumerate(METHODS):
                    result = joint_results[(pick, start, method)]
                    ax = axes[pick][col]
                    for j in range(result.qd_rad_s.shape[1]):
                        ax.plot(result.times_s, result.qd_rad_s[:, j], lw=1, label=f"joint {j + 1}")
                    ax.axhline(result.qd_limit_rad_s[0], color="r", ls="--", lw=1, label="limit")
                    ax.axhline(-result.qd_limit_rad_s[0], color="r", ls="--", lw=1)
                    title = f"pick {pick}, {labels[method]}: {result.status.name}"
                    if np.any(np.isfinite(result.max_abs_qd_rad_s)):
                        title += f", max |qd| {np.nanmax(result.max_abs_qd_rad_s):.2f} rad/s"
                    for i in result.unreachable_indices:
                        half = 0.5 * config.joint_dt_s
                        ax.axvspan(result.times_s[i] - half, result.times_s[i] + half, color="r", alpha=0.15, lw=0)
                    ax.set_title(title, fontsize=9)
                    ax.set_xlabel("t [s]"), ax.set_ylabel("qd [rad/s]"), ax.grid(alpha=0.3)
            axes[0][0].legend(fontsize=7, ncol=4)
            fig.tight_layout()
            fig.savefig(out / f"joint_velocity_{start}.png", dpi=110)
            plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4), squeeze=False)
    keys = [(pick, start, method) for start in config.starts for pick in picks for method in METHODS]
    for ax, column, title in ((axes[0][0], 6, "Python call"), (axes[0][1], 7, "C++ core")):
        data = [[float(r[column]) for r in timing_rows if (r[0], r[2], r[3]) == key] for key in keys]
        ax.boxplot(data, tick_labels=[f"{p}/{m}\n{s}" for p, s, m in keys], showfliers=True)
        ax.set_yscale("log")
        ax.set_ylabel("planning time [ms]"), ax.set_title(f"planning time ({title}), {config.repetitions} repetitions")
        ax.tick_params(axis="x", labelsize=7)
        ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(out / "planning_time.png", dpi=110)
    plt.close(fig)


def _print_table(summary, stream=sys.stdout):
    print(f"{'pick':>4} {'x':>5} {'start':>8} {'meth':>4} {'duration':>9} {'Table 3':>8} {'error':>7} "
          f"{'length':>7} {'spec':>6} {'plan ms (median)':>16} {'joints':>21} {'max|qd|':>8}", file=stream)
    for r in summary["results"]:
        joint = r["joint"]
        qd_values = [v for v in joint.get("max_abs_qd_rad_s") or [] if v is not None and np.isfinite(v)]
        qd = f"{max(qd_values):.3f}" if qd_values else "-"
        print(f"{r['pick_index']:>4} {r['pick_x_m']:>5.2f} {r['start']:>8} {r['method']:>4} {r['duration_s']:>9.3f} "
              f"{r['table3_duration_s']:>8.2f} {100 * r['duration_rel_error']:>6.2f}% {r['path_length_kdl_m']:>7.3f} "
              f"{r['spec_path_length_m']:>6.3f} {r['planning_time_ms']['median']:>16.4f} {joint['status']:>21} {qd:>8}",
              file=stream)
    for r in summary["results"]:
        for scene, e in r.get("sim_execution", {}).items():
            if isinstance(e, dict) and e.get("status") == "rejected":
                print(f"sim {scene:>12} pick {r['pick_index']} {r['method']}: not executed, {e['reason']}", file=stream)
            if isinstance(e, dict) and e.get("status") == "run":
                print(f"sim {scene:>12} pick {r['pick_index']} {r['method']}: ok={e['ok']} ran {e['executed_s']:.2f} s, "
                      f"tracking {e['max_tracking_error_rad']:.4g} rad, effort ratio {e['max_effort_ratio']:.3f}, "
                      f"saturated cycles {e['saturated_cycles']}, contact steps obstacles {e['obstacle_contacts']} "
                      f"table {e['table_contacts']} object {e['object_contacts']} {e['message']}", file=stream)
    feas = summary.get("feasibility", {})
    for t in feas.get("trajectories", []):
        home = next((b for b in t["branches"] if b["is_home_joints"]), None)
        print(f"feasibility pick {t['pick_index']} {t['method']}: {len(t['branches'])} start branches, feasible in the "
              f"original scene {sum(b['feasible_original_scene'] for b in t['branches'])}, with obstacles "
              f"{sum(b['feasible_with_obstacles'] for b in t['branches'])}; min wrist-centre radius "
              f"{t['min_wrist_centre_radius_m']:.4f} m (d4 {t['d4_m']:.4f}); home branch: "
              + ("-" if home is None else f"{home['status']}, table contact from "
                 f"{home['contacts']['table']['first_contact_s']} s ({' '.join(home['contacts']['table']['contact_links'])})"),
              file=stream)
    for t in feas.get("trajectories", []):
        v = t.get("variant")
        if v is not None:
            print(f"variant {VARIANT_LABEL} pick {t['pick_index']} {t['method']}: "
                  + (v.get("reason", "") if v["chosen"] is None else
                     f"start {v['q_start_rad']}, joint move {v['joint_move_s']:.2f} s + Cartesian "
                     f"{v['cartesian_duration_s']:.2f} s, kinematically table-free, obstacle-free "
                     f"{v['obstacles_free']}, max qd ratio {v['max_qd_ratio']:.3f}"), file=stream)
    for e in summary.get("variant_execution", {}).get("runs", []):
        if e.get("status") != "run":
            print(f"sim {e['scene']:>21} pick {e['pick_index']} {e['method']} [{VARIANT_LABEL}]: not executed, "
                  f"{e['reason']}", file=stream)
            continue
        print(f"sim {e['scene']:>21} pick {e['pick_index']} {e['method']} [{VARIANT_LABEL}]: ok={e['ok']} ran "
              f"{e['executed_s']:.2f} s, tracking {e['max_tracking_error_rad']:.4g} rad, effort ratio "
              f"{e['max_effort_ratio']:.3f}, contact steps {e['contact_steps']} {e['message']}", file=stream)
    for pick, rows in feas.get("waypoints_inside_obstacles", {}).items():
        for w in rows:
            print(f"waypoint pick {pick} row {w['row']}: {w['frame']} at {w['world_xyz_m']} inside {w['inside']} "
                  f"({w['below_top_m']:.3f} m below its top)", file=stream)
    print(f"collision-free target: {json.dumps(summary.get('collision_free_target'))}", file=stream)
    print(f"Table 3 reproduced (original starts, ±{100 * summary['config']['reference']['duration_rel_tolerance']}%): "
          f"{summary['table3_reproduced']}", file=stream)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="planning_interpolation", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, type=Path, help="output folder (created if missing)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the trial order (default 0)")
    parser.add_argument("--repetitions", type=int, default=None,
                        help="planning-time repetitions per case (default: the config's, 50)")
    parser.add_argument("--config", type=Path, default=None,
                        help=f"experiment YAML (default {default_config_path()})")
    parser.add_argument("--starts", nargs="+", choices=STARTS, default=None,
                        help="start poses (waypoint row 0) to run (default: the config's, home and original)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--execute-colliding", action="store_true",
                        help="also run the trajectories that the pre-execution collision check rejects (diagnosis: "
                             "shows that the simulator agrees with the check; such runs are labelled)")
    parser.add_argument("--no-execute", action="store_true",
                        help="do not run the home-start joint trajectories in bullet_sim (default: run them and "
                             "record tracking error, effort ratio and contacts)")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        if args.repetitions is not None:
            if args.repetitions < 1:
                raise ConfigError(f"--repetitions must be >= 1, got {args.repetitions}")
            config = dataclasses.replace(config, repetitions=args.repetitions)
        if args.starts is not None:
            config = dataclasses.replace(config, starts=list(dict.fromkeys(args.starts)))
        if args.no_execute:
            config = dataclasses.replace(config, execute=False)
        if args.execute_colliding:
            config = dataclasses.replace(config, execute_colliding=True)
    except ConfigError as error:
        print(f"planning_interpolation: {error}", file=sys.stderr)
        return 2
    try:
        summary = run(config, args.out, args.seed, with_plots=not args.no_plots)
    except RuntimeError as error:
        print(f"planning_interpolation: {error}", file=sys.stderr)
        return 2
    _print_table(summary)
    print(f"results in {args.out}")
    return 0 if summary["table3_reproduced"] else 1
