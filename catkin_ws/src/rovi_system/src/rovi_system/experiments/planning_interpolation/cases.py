"""The deterministic part of planning_interpolation: per (pick, start, method) the trajectory, its samples, its
joint conversion from the home joints and its entry in summary["results"] (duration against Table 3, path length,
planning-time statistics read from trials.csv by field name)."""
from __future__ import annotations

import csv
import dataclasses
import importlib
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from rovi_system.experiments.planning_interpolation.config import METHODS
from rovi_system.experiments.planning_interpolation.waypoints import (home_base_T_ee, start_pose,
                                                                      waypoints_base_T_ee)
from rovi_system.experiments.runner import number
from rovi_system.stats import describe

PLAN_FIELDS = ["pick_index", "pick_x_m", "start", "method", "repetition", "run_position", "planning_time_ms",
               "core_time_ms", "duration_s"]
WAYPOINT_FIELDS = ["pick_index", "start", "row"] + [f"T{r}{c}" for r in range(4) for c in range(4)]
SAMPLE_FIELDS = ["pick_index", "start", "method", "t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s",
                 "wx_rad_s", "wy_rad_s", "wz_rad_s", "speed_m_s"]
JOINT_FIELDS = (["pick_index", "start", "method", "t_s"] + [f"q{j}_rad" for j in range(1, 7)]
                + [f"qd{j}_rad_s" for j in range(1, 7)])


@dataclasses.dataclass
class Cases:
    """What every (pick, start) case needs: the planner module, the kinematics and the waypoints."""
    rp: object                                # rovi_planner
    kinematics: Optional[object]              # ur5_dynamics, or None when it cannot be imported
    kin_error: Optional[str]                  # why not
    home_T: Optional[np.ndarray]              # base_T_ee at the home joints (None without kinematics)
    home_source: str
    waypoints: Dict[Tuple[int, str], np.ndarray]
    order: List[dict] = dataclasses.field(default_factory=list)     # the timed calls, run_order(config, seed)

    def keys(self) -> List[Tuple[int, str, str]]:
        """(pick, start, method) in the order of the tables."""
        return [(pick, start, method) for pick, start in self.waypoints for method in METHODS]


def load_cases(config, kinematics=None, seed: int = 0) -> Cases:
    """The waypoints of every (pick, start). Without ur5_dynamics only the "original" start can run (the "home"
    start needs the FK); a ValueError says so."""
    import rovi_planner as rp  # pylint: disable=import-outside-toplevel

    kin_error = None
    if kinematics is None:
        try:
            kinematics = importlib.import_module("ur5_dynamics")
        except ImportError as error:
            kinematics, kin_error = None, f"ur5_dynamics cannot be imported ({error})"
    if kinematics is not None:
        home_T, home_source = home_base_T_ee(config, kinematics), "ur5_dynamics.fwd_kin(home_q_rad)"
    elif "home" in config.starts:
        raise ValueError(f"the 'home' start needs the home flange pose by FK, but {kin_error}; "
                         "run with starts [original] only")
    else:
        home_T, home_source = None, "not used"
    cases = [(pick, start) for pick in range(len(config.pick_locations_m)) for start in config.starts]
    waypoints = {case: waypoints_base_T_ee(config, case[0], start_pose(config, case[1], case[0], home_T))
                 for case in cases}
    return Cases(rp, kinematics, kin_error, home_T, home_source, waypoints, run_order(config, seed))


def run_order(config, seed: int) -> List[dict]:
    """Every (case, method) repetition once, in an order shuffled with the seed."""
    cases = [(pick, start) for pick in range(len(config.pick_locations_m)) for start in config.starts]
    trials = [(case, method, rep) for case in cases for method in METHODS for rep in range(config.repetitions)]
    order = np.random.default_rng(seed).permutation(len(trials))
    return [{"run_position": position, "pick_index": trials[index][0][0], "start": trials[index][0][1],
             "method": trials[index][1], "repetition": trials[index][2]} for position, index in enumerate(order)]


def case_rows(rows: Sequence[dict], pick: int, start: str, method: str) -> List[dict]:
    return [r for r in rows if (int(r["pick_index"]), r["start"], r["method"]) == (pick, start, method)]


def joint_conversion(cases: Cases, config, traj) -> Tuple[dict, object]:
    """The joint trajectory from the home joints: (its summary entry, the rovi_planner result or None)."""
    if cases.kinematics is None:
        return {"status": "skipped", "reason": cases.kin_error}, None
    result = cases.rp.to_joint_trajectory(traj, config.joint_dt_s, config.home_q_rad, kinematics=cases.kinematics)
    return {
        "status": result.status.name, "message": result.message, "samples": int(len(result.times_s)),
        "max_abs_qd_rad_s": result.max_abs_qd_rad_s.tolist(), "qd_limit_rad_s": result.qd_limit_rad_s.tolist(),
        "max_qd_ratio": result.max_qd_ratio, "start_jump_rad": result.start_jump_rad,
        "unreachable_samples": int(len(result.unreachable_indices)),
        "violation_index": result.violation_index, "violation_time_s": result.violation_time_s,
    }, result


def result_entry(config, rp, traj, P, speed, mine: Sequence[dict], pick, start, method) -> dict:
    """summary["results"] entry of one case (its trials.csv rows in `mine`)."""
    ref_duration, ref_length = config.reference_of(method, pick)
    rel_error = traj.duration_s / ref_duration - 1.0
    first = min(mine, key=lambda r: int(r["run_position"]))       # the earliest of this case in the run order
    return {
        "pick_index": pick, "pick_x_m": config.pick_locations_m[pick][0], "start": start, "method": method,
        "duration_s": traj.duration_s,
        "deterministic": len({r["duration_s"] for r in mine}) == 1,
        "table3_duration_s": ref_duration, "duration_rel_error": rel_error,
        "within_tolerance": abs(rel_error) <= config.reference.duration_rel_tolerance,
        "path_length_kdl_m": traj.path_length_m, "path_length_sampled_m": rp.sampled_path_length_m(P),
        "spec_path_length_m": ref_length,
        "max_speed_m_s": float(speed.max()),
        "planning_time_ms": dict(describe([number(r, "planning_time_ms") for r in mine]),
                                 first_call=number(first, "planning_time_ms")),
        "core_time_ms": describe([number(r, "core_time_ms") for r in mine]),
    }


def sample_rows(pick, start, method, t_s, P, V, speed) -> List[dict]:
    """samples.csv rows of one trajectory (Cartesian position, twist and speed every export_dt_s)."""
    names = SAMPLE_FIELDS[3:]
    return [dict(zip(SAMPLE_FIELDS[:3], (pick, start, method)),
                 **dict(zip(names, [f"{t:.6f}", *(f"{x:.7f}" for x in T[:3, 3]), *(f"{x:.7f}" for x in v),
                                    f"{s:.7f}"])))
            for t, T, v, s in zip(t_s, P, V, speed)]


def joint_rows(pick, start, method, result) -> List[dict]:
    """joints.csv rows of one joint conversion."""
    names = JOINT_FIELDS[3:]
    return [dict(zip(JOINT_FIELDS[:3], (pick, start, method)),
                 **dict(zip(names, [f"{t:.6f}", *(f"{v:.7f}" for v in q), *(f"{v:.7f}" for v in qd)])))
            for t, q, qd in zip(result.times_s, result.q_rad, result.qd_rad_s)]


def waypoint_rows(cases: Cases) -> List[dict]:
    return [dict(zip(WAYPOINT_FIELDS, [pick, start, row] + [f"{v:.9g}" for v in T.reshape(-1)]))
            for (pick, start), W in cases.waypoints.items() for row, T in enumerate(W)]


def plan_rows(rows: Sequence[dict]) -> List[dict]:
    """plan.csv: the trials.csv timing rows sorted by (pick, start, method, repetition)."""
    ordered = sorted(rows, key=lambda r: (int(r["pick_index"]), r["start"], r["method"], int(r["repetition"])))
    return [{f: r[f] for f in PLAN_FIELDS} for r in ordered]


def write_csv(path: Path, fieldnames: Sequence[str], rows: Sequence[dict]) -> None:
    with Path(path).open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames)
        writer.writeheader()
        writer.writerows(rows)
