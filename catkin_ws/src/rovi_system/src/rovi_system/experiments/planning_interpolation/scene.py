"""The sim's collision scene for kinematic sweeps (no dynamics): the arm joints are set, physics is never stepped.

Distances are bullet_sim's ``Simulator.closest_points`` between the robot and each model. Points on the robot's base
link are not counted: it stands on the table top, a static pair that the physics never reports either.
"""
from __future__ import annotations

import dataclasses
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

import ur5_description
from rovi_system.experiments.planning_interpolation.waypoints import world_T_base
from ros_utils.transforms import make_transform

MAX_DISTANCE_M = 0.10     # points farther than this are not reported (min_distance_m None)


@dataclasses.dataclass(frozen=True)
class SweepScene:
    """A Simulator with the world's obstacles and the models a sweep measures against ("table" first)."""
    sim: object
    models: Tuple[str, ...]

    def with_models(self, obstacles: Sequence[str]) -> "SweepScene":
        """The same simulator, measured against the table and these obstacles."""
        _require_models(self.sim, obstacles)
        return SweepScene(self.sim, ("table", *obstacles))


def load_scene(obstacles: Sequence[str]) -> SweepScene:
    """The workcell with every obstacle of the world file and no objects; sweeps measure the table and `obstacles`."""
    from bullet_sim import load_workcell  # pylint: disable=import-outside-toplevel

    sim = load_workcell(physics={"obstacles": True, "objects": False})
    try:
        _require_models(sim, obstacles)
    except ValueError:
        sim.close()
        raise
    return SweepScene(sim, ("table", *obstacles))


def _require_models(sim, obstacles) -> None:
    missing = [o for o in obstacles if o not in sim.model_names()]
    if missing:
        raise ValueError(f"planning_interpolation scene: obstacles {missing} are not in the sim's world "
                         f"(has {sorted(sim.model_names())})")


def _empty_entry() -> dict:
    return {"min_distance_m": None, "min_at_s": None, "min_link": None, "contact_samples": 0,
            "first_contact_s": None, "contact_links": set()}


def _record(entry: dict, points, t_s: float) -> None:
    """Fold one sample's robot-model points into a model's sweep entry."""
    nearest = min(points, key=lambda p: p.distance_m)
    if entry["min_distance_m"] is None or nearest.distance_m < entry["min_distance_m"]:
        entry.update(min_distance_m=float(nearest.distance_m), min_at_s=t_s, min_link=nearest.link_a)
    touching = [p for p in points if p.distance_m <= 0.0]
    if touching:
        entry["contact_samples"] += 1
        if entry["first_contact_s"] is None:
            entry["first_contact_s"] = t_s
        entry["contact_links"].update(p.link_a for p in touching)


def sweep(scene: SweepScene, times_s, q_rad, stride: int = 1,
          max_distance_m: float = MAX_DISTANCE_M) -> Dict[str, dict]:
    """Per model: the smallest robot-model distance over the samples (None when all are farther than
    max_distance_m), its time and robot link, the samples in contact (distance <= 0), the first contact time and
    the robot links in contact. Samples with NaN joints (unreachable) are skipped."""
    sim = scene.sim
    robot = sim.config.robot_name
    base_link = sim.root_link(robot)
    out = {m: _empty_entry() for m in scene.models}
    checked = 0
    for k in range(0, len(times_s), stride):
        q = np.asarray(q_rad[k], dtype=float)
        if not np.all(np.isfinite(q)):
            continue
        checked += 1
        sim.set_joint_positions(dict(zip(ur5_description.ARM_JOINT_NAMES, (float(v) for v in q))))
        for m in scene.models:
            points = [p for p in sim.closest_points(robot, m, max_distance_m) if p.link_a != base_link]
            if points:
                _record(out[m], points, float(times_s[k]))
    for entry in out.values():
        entry["contact_links"] = sorted(entry["contact_links"])
        entry["checked_samples"] = checked
    return out


def waypoint_obstacle_report(config, waypoints, scene: SweepScene) -> List[dict]:
    """Which waypoints put the flange or the TCP inside an obstacle's AABB (world frame, from the sim)."""
    ee_T_tcp = make_transform(config.ee_T_tcp_xyz_m)
    boxes = {m: scene.sim.aabb(m) for m in scene.models if m != "table"}
    rows = []
    for row, base_T_ee in enumerate(waypoints):
        world_T_ee = world_T_base(config) @ base_T_ee
        points = {"flange": world_T_ee[:3, 3], "tcp": (world_T_ee @ ee_T_tcp)[:3, 3]}
        for model, (lo, hi) in boxes.items():
            for name, p in points.items():
                if np.all(p >= lo) and np.all(p <= hi):
                    rows.append({"row": row, "frame": name, "world_xyz_m": [round(float(v), 4) for v in p],
                                 "inside": model, "below_top_m": round(float(hi[2] - p[2]), 4),
                                 "aabb_lo_m": [round(float(v), 4) for v in lo],
                                 "aabb_hi_m": [round(float(v), 4) for v in hi]})
    return rows


def pre_execution_check(scene: SweepScene, config, times_s, q_rad) -> Optional[dict]:
    """None if the joint trajectory touches nothing in the scene, else why it must not run."""
    hits = sweep(scene, times_s, q_rad, config.feasibility_stride)
    touched = {m: h for m, h in hits.items() if h["contact_samples"] > 0}
    if not touched:
        return None
    first = min(touched, key=lambda m: touched[m]["first_contact_s"])
    also = [m for m in touched if m != first]
    return {"status": "rejected", "reason": (
        f"pre-execution collision check: {'+'.join(touched[first]['contact_links'])} touches {first} from "
        f"t = {touched[first]['first_contact_s']:.2f} s" + (f" (also {', '.join(also)})" if also else ""))}
