"""One pick-and-place trial as a row of strings (the trials.csv of the experiment and the demo's trial.csv).

``COLUMNS`` is the header; ``trial_row(scenario_name, result, scene)`` fills it from a ``TrialResult``. Empty cells
mean "not measured" (None, NaN); booleans are "1"/"0"; floats keep 6 significant digits. ``failed_reason`` is the
failure's code (a status name, "" on success) beside the human ``message``: branch on the code, never the text.
``infeasible`` ("1"/"0") marks a trial the planning found impossible before any arm motion (its code in
``failed_reason``: "INFEASIBLE:<CODE>"); ``fallback`` names the fallbacks its task plan used (``status.Fallback``
values, ";"-joined; "" when the first choice worked). ``planning_wall_s`` is the wall time spent making the
trial's motions (OMPL plans, joint and TCP lines, the carry chosen; the grasp and place selection's checks are in
t_compute_grasp_s / t_compute_place_s). ``grasp_turn_rad`` is the turn that squared the last grasp of a
box (``GraspSpec.square_tolerance_m``; 0 when the first close was square, empty when not measured). Issue 16:
``target`` is the picked object's instance name, ``objects`` the number of free objects in the scene (the target
included), ``others_max_disturbance_mm`` the most any other one moved during the trial (ground truth; empty in a
scene of one object) and ``others_disturbed`` the ";"-joined names of those that moved more than
``SuccessConfig.max_disturbance_m`` (such a trial fails with ``DISTURBED``); ``identification`` the ";"-joined
"true>identified" labels of the first estimate (pipeline.identification.match_detections; empty when the pipeline
assumed one object). ``rss_mb``,
``open_fds`` and ``threads`` are this process's (``proc_stats``), read as the row is made (for soaks).
``wall_<category>_s`` split the trial's phase wall times by what spent them (``ros_utils.wall_profile``: sim
stepping, rendering, planning, vision, and "other" for the rest); ``wall_by_phase`` gives the same split per phase,
as ``phase:category=seconds,...`` joined by ";" (``parse_wall_by_phase`` reads it back).
"""
from __future__ import annotations

import math
from typing import Dict, Tuple

import numpy as np

from ros_utils import wall_profile

from ..proc_stats import process_stats
from .phases import PHASES

#: The wall-time split of a trial: the charged categories, then what no charge covered.
WALL_CATEGORIES: Tuple[str, ...] = wall_profile.CATEGORIES + ("other",)

COLUMNS: Tuple[str, ...] = tuple(
    ["scenario", "trial", "estimator", "success", "failed_phase", "failed_reason", "message", "infeasible",
     "fallback", "pick_x_m", "pick_y_m", "pick_yaw_rad", "est_found", "est_x_m", "est_y_m", "est_yaw_rad",
     "est_xy_error_m", "est_yaw_error_rad", "est_fitness", "final_x_m", "final_y_m", "xy_error_m", "tilt_rad",
     "grasp_width_m", "grasp_turn_rad", "max_tracking_error_rad", "contacts", "contact_detail", "wall_s", "sim_s",
     "planning_wall_s", "rss_mb", "open_fds", "threads", "target", "objects", "others_max_disturbance_mm",
     "others_disturbed", "identification", "task", "placed_objects", "graspable_objects", "pick_order"]
    + [f"t_{phase}_s" for phase in PHASES]
    + [f"wall_{category}_s" for category in WALL_CATEGORIES] + ["wall_by_phase"])


def _fmt(value, digits: int = 6) -> str:
    """A CSV cell: "" for None and non-finite floats, "1"/"0" for booleans, ``digits`` significant digits."""
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, float):
        return "" if not math.isfinite(value) else f"{value:.{digits}g}"
    return str(value)


format_cell = _fmt


def trial_row(scenario_name: str, result, scene, disturbance_limit_m: float = 0.002) -> Dict[str, str]:
    """The row of one ``TrialResult`` (keys: ``COLUMNS``, values formatted by ``_fmt``); ``disturbance_limit_m``:
    the pipeline's ``SuccessConfig.max_disturbance_m``."""
    from ros_utils import transforms as tf
    est = result.estimate
    found = est is not None and est.found
    pick = scene.world_T_obj
    final = result.final_world_T_obj
    stats = process_stats() or {}
    row = {
        "scenario": scenario_name, "trial": result.trial,
        "estimator": result.estimator if result.estimator != "ground_truth" else "ground_truth (diagnosis)",
        "success": result.success, "failed_phase": result.failed_phase,
        "failed_reason": result.failed_reason, "message": result.message.replace("\n", " "),
        "infeasible": bool(getattr(result, "infeasible", False)), "fallback": getattr(result, "fallback", "") or "",
        "pick_x_m": float(pick[0, 3]) if pick is not None else None,
        "pick_y_m": float(pick[1, 3]) if pick is not None else None,
        "pick_yaw_rad": tf.yaw_of(pick) if pick is not None else None,
        "est_found": bool(est.found) if est is not None else None,
        "est_x_m": est.x_m if found else None, "est_y_m": est.y_m if found else None,
        "est_yaw_rad": est.yaw_rad if found else None,
        "est_xy_error_m": result.estimate_xy_error_m, "est_yaw_error_rad": result.estimate_yaw_error_rad,
        "est_fitness": est.fitness if est is not None else None,
        "final_x_m": float(final[0, 3]) if final is not None else None,
        "final_y_m": float(final[1, 3]) if final is not None else None,
        "xy_error_m": result.xy_error_m, "tilt_rad": result.tilt_rad, "grasp_width_m": result.grasp_width_m,
        "grasp_turn_rad": getattr(result, "grasp_turn_rad", None),
        "max_tracking_error_rad": result.max_tracking_error_rad, "contacts": result.contact_count,
        "contact_detail": ";".join(sorted({f"{c.robot_link}-{c.model}" for c in result.contacts})),
        "wall_s": result.wall_s, "sim_s": result.sim_s, "planning_wall_s": getattr(result, "planning_wall_s", None),
        "rss_mb": stats.get("rss_mb", math.nan), "open_fds": stats.get("open_fds"), "threads": stats.get("threads"),
        "target": getattr(scene, "object_name", None),
        "objects": len(getattr(scene, "others", ())) + (pick is not None),
        "others_max_disturbance_mm": 1e3 * getattr(result, "others_max_disturbance_m", math.nan),
        "others_disturbed": ";".join(sorted(n for n, d in getattr(result, "others_disturbance_m", {}).items()
                                            if not d <= disturbance_limit_m)),
        "identification": ";".join(f"{truth}>{label}" for truth, label in getattr(result, "identification", [])),
        "task": "pick",
    }
    split_total = dict.fromkeys(WALL_CATEGORIES, 0.0)
    by_phase = []
    for record in result.phases:
        key = f"t_{record.phase}_s"
        row[key] = float(row.get(key) or 0.0) + record.wall_s
        split = phase_split_s(record)
        by_phase.append(f"{record.phase}:" + ",".join(f"{c}={v:.4g}" for c, v in split.items() if v > 0.0))
        for category, seconds in split.items():
            split_total[category] += seconds
    if result.phases:
        row.update({f"wall_{category}_s": seconds for category, seconds in split_total.items()})
        row["wall_by_phase"] = ";".join(by_phase)
    return {k: _fmt(v) for k, v in row.items()}


def phase_split_s(record) -> Dict[str, float]:
    """A phase record's wall time [s] by ``WALL_CATEGORIES``: what the charges gave, the rest as "other"."""
    charged = {c: float(record.wall_by_category_s.get(c, 0.0)) for c in wall_profile.CATEGORIES}
    charged["other"] = max(0.0, record.wall_s - sum(charged.values()))   # >= 0: a sensor thread's charges
    return charged


def parse_wall_by_phase(text: str) -> Dict[str, Dict[str, float]]:
    """``wall_by_phase`` back as {phase: {category: seconds}}, a repeated phase (a retried one) summed."""
    out: Dict[str, Dict[str, float]] = {}
    for item in filter(None, (text or "").split(";")):
        phase, _, pairs = item.partition(":")
        split = out.setdefault(phase, {})
        for pair in filter(None, pairs.split(",")):
            category, _, seconds = pair.partition("=")
            split[category] = split.get(category, 0.0) + float(seconds)
    return out


def clear_row(scenario_name: str, clear, scene, disturbance_limit_m: float = 0.002) -> Dict[str, str]:
    """The row of one ``--task clear`` trial (a ``clear_task.ClearResult``): the first pick's estimate and
    identification, the last pick's phases and measures, and the task's outcome (``success``: every graspable
    object on its slot; ``placed_objects`` of ``graspable_objects``; ``pick_order``: the labels as placed);
    ``wall_s`` and the phase times summed over the picks."""
    picks = clear.picks
    if picks:
        row = trial_row(scenario_name, picks[-1], scene, disturbance_limit_m)
        first = trial_row(scenario_name, picks[0], scene, disturbance_limit_m)
        for key in ("est_found", "est_x_m", "est_y_m", "est_yaw_rad", "est_xy_error_m", "est_yaw_error_rad",
                    "est_fitness", "identification"):
            row[key] = first[key]
        for phase in PHASES:
            row[f"t_{phase}_s"] = _fmt(sum(r.wall_s for p in picks for r in p.phases if r.phase == phase) or None)
        row["planning_wall_s"] = _fmt(sum(getattr(p, "planning_wall_s", 0.0) or 0.0 for p in picks))
        row["contacts"] = _fmt(sum(p.contact_count for p in picks))
        row["contact_detail"] = ";".join(sorted({f"{c.robot_link}-{c.model}" for p in picks for c in p.contacts}))
        row["infeasible"] = _fmt(all(p.infeasible for p in picks))
    else:
        row = {k: "" for k in COLUMNS}
        row.update(scenario=scenario_name, trial=_fmt(clear.trial), failed_phase="estimate_pose")
    failed = "" if clear.success else (row.get("failed_phase") or "outcome")
    reason = "" if clear.success else (row.get("failed_reason") or "OUTCOME")
    row.update(task="clear", success=_fmt(bool(clear.success)), failed_phase=failed, failed_reason=reason,
               message=clear.message.replace("\n", " "), wall_s=_fmt(clear.wall_s),
               placed_objects=_fmt(clear.placed), graspable_objects=_fmt(clear.graspable),
               pick_order=";".join(clear.order),
               others_max_disturbance_mm=_fmt(1e3 * clear.others_max_disturbance_m))
    return row
