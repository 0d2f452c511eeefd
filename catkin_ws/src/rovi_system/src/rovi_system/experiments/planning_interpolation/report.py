"""The table printed at the end of a planning_interpolation run (from summary.json's fields)."""
from __future__ import annotations

import json
from typing import List

import numpy as np

from rovi_system.experiments.planning_interpolation.config import VARIANT_LABEL


def _results_lines(summary) -> List[str]:
    lines = [f"{'pick':>4} {'x':>5} {'start':>8} {'meth':>4} {'duration':>9} {'Table 3':>8} {'error':>7} "
             f"{'length':>7} {'spec':>6} {'plan ms (median)':>16} {'joints':>21} {'max|qd|':>8}"]
    for r in summary.get("results", []):
        joint = r["joint"]
        qd_values = [v for v in joint.get("max_abs_qd_rad_s") or [] if v is not None and np.isfinite(v)]
        qd = f"{max(qd_values):.3f}" if qd_values else "-"
        lines.append(f"{r['pick_index']:>4} {r['pick_x_m']:>5.2f} {r['start']:>8} {r['method']:>4} "
                     f"{r['duration_s']:>9.3f} {r['table3_duration_s']:>8.2f} {100 * r['duration_rel_error']:>6.2f}% "
                     f"{r['path_length_kdl_m']:>7.3f} {r['spec_path_length_m']:>6.3f} "
                     f"{r['planning_time_ms']['median']:>16.4f} {joint['status']:>21} {qd:>8}")
    return lines


def _run_text(e) -> str:
    """The controller's verdict and measurements of one sim run."""
    return (f"ok={e['ok']} ran {e['executed_s']:.2f} s, tracking {e['max_tracking_error_rad']:.4g} rad, effort ratio "
            f"{e['max_effort_ratio']:.3f}")


def _execution_lines(summary) -> List[str]:
    lines = []
    for r in summary.get("results", []):
        for scene, e in r.get("sim_execution", {}).items():
            if isinstance(e, dict) and e.get("status") == "rejected":
                lines.append(f"sim {scene:>12} pick {r['pick_index']} {r['method']}: not executed, {e['reason']}")
            if isinstance(e, dict) and e.get("status") == "run":
                lines.append(f"sim {scene:>12} pick {r['pick_index']} {r['method']}: {_run_text(e)}, saturated cycles "
                             f"{e['saturated_cycles']}, contact steps obstacles {e['obstacle_contacts']} table "
                             f"{e['table_contacts']} object {e['object_contacts']} {e['message']}")
    return lines


def _feasibility_lines(summary) -> List[str]:
    lines = []
    feas = summary.get("feasibility") or {}
    for t in feas.get("trajectories", []):
        home = next((b for b in t["branches"] if b["is_home_joints"]), None)
        table = None if home is None else home["contacts"]["table"]
        lines.append(
            f"feasibility pick {t['pick_index']} {t['method']}: {len(t['branches'])} start branches, feasible in the "
            f"original scene {sum(b['feasible_original_scene'] for b in t['branches'])}, with obstacles "
            f"{sum(b['feasible_with_obstacles'] for b in t['branches'])}; min wrist-centre radius "
            f"{t['min_wrist_centre_radius_m']:.4f} m (d4 {t['d4_m']:.4f}); home branch: "
            + ("-" if home is None else f"{home['status']}, table contact from {table['first_contact_s']} s "
               f"({' '.join(table['contact_links'])})"))
    for t in feas.get("trajectories", []):
        v = t.get("variant")
        if v is not None:
            lines.append(f"variant {VARIANT_LABEL} pick {t['pick_index']} {t['method']}: "
                         + (v.get("reason", "") if v["chosen"] is None else
                            f"start {v['q_start_rad']}, joint move {v['joint_move_s']:.2f} s + Cartesian "
                            f"{v['cartesian_duration_s']:.2f} s, kinematically table-free, obstacle-free "
                            f"{v['obstacles_free']}, max qd ratio {v['max_qd_ratio']:.3f}"))
    return lines


def _variant_and_waypoint_lines(summary) -> List[str]:
    lines = []
    for e in summary.get("variant_execution", {}).get("runs", []):
        if e.get("status") != "run":
            lines.append(f"sim {e['scene']:>21} pick {e['pick_index']} {e['method']} [{VARIANT_LABEL}]: not executed, "
                         f"{e['reason']}")
            continue
        lines.append(f"sim {e['scene']:>21} pick {e['pick_index']} {e['method']} [{VARIANT_LABEL}]: {_run_text(e)}, "
                     f"contact steps {e['contact_steps']} {e['message']}")
    for pick, rows in (summary.get("feasibility") or {}).get("waypoints_inside_obstacles", {}).items():
        for w in rows:
            lines.append(f"waypoint pick {pick} row {w['row']}: {w['frame']} at {w['world_xyz_m']} inside "
                         f"{w['inside']} ({w['below_top_m']:.3f} m below its top)")
    return lines


def report(summary: dict) -> str:
    """Table 3 against ours, then the sim, feasibility, variant and waypoint lines and the verdict."""
    lines = (_results_lines(summary) + _execution_lines(summary) + _feasibility_lines(summary)
             + _variant_and_waypoint_lines(summary))
    lines.append(f"collision-free target: {json.dumps(summary.get('collision_free_target'))}")
    tolerance = summary["config"]["reference"]["duration_rel_tolerance"]
    lines.append(f"Table 3 reproduced (original starts, ±{100 * tolerance}%): {summary.get('table3_reproduced')}")
    return "\n".join(lines)
