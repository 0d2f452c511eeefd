"""report: one Markdown page with every experiment found under a results folder, each table beside the original's
numbers (workcell-spec §6), with its figures.

    rosrun rovi_system report RESULTS_DIR [--out FILE]

Every ``summary.json`` below RESULTS_DIR is one experiment run; its ``experiment`` key picks the renderer
(pick_and_place, planning_interpolation, planning_sampling, pose_estimation, reachability, pick_area; others, or a
summary whose fields a renderer does not find, get a generic key/value section). Summaries are read by field name.
The page goes to RESULTS_DIR/report.md.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Callable, Dict, List

# The original's pick-and-place results (spec §6.3: first 30 of 50 iterations, object teleported during the approach).
ORIGINAL_PICK_AND_PLACE = {
    "pick_location_0": {"success": "25/30 (83.3 %)", "xy": "11.6 ± 9.9"},
    "pick_location_1": {"success": "28/30 (93.3 %)", "xy": "15.4 ± 12.7"},
    "pick_location_2": {"success": "24/30 (80.0 %)", "xy": "15.0 ± 11.3"},
    "all": {"success": "77/90 (85.6 %)", "xy": "14.0 ± 11.4 (report: 17.9 ± 26.2 incl. failed plans as 0)"},
}


def _pct(value) -> str:
    return "–" if value is None else f"{100.0 * value:.1f} %"


def _mm(stats: dict) -> str:
    if not stats or stats.get("mean") is None:
        return "–"
    return f"{1e3 * stats['mean']:.2f} ± {1e3 * stats['std']:.2f} (median {1e3 * stats['median']:.2f})"


def _figures(folder: Path, root: Path) -> List[str]:
    return [f"![{p.stem}]({os.path.relpath(p, root)})" for p in sorted(folder.glob("*.png"))]


def render_pick_and_place(summary: dict, folder: Path, root: Path) -> List[str]:
    lines = []
    if summary.get("diagnosis_only"):
        lines.append("**DIAGNOSIS ONLY: ground-truth poses, not vision.**\n")
    kind = "random poses" if summary.get("random_poses") else "fixed pick locations"
    lines.append(f"Estimator `{summary.get('estimator')}`, {kind}, seed {summary.get('seed')}, software "
                 f"`{summary.get('software_version')}`.\n")
    lines.append("| location | success (ours, feasible trials) | Wilson 95 % | infeasible | original success | "
                 "xy error ours [mm] | original xy [mm] | failures by phase | fallbacks | contacts | "
                 "wall/trial mean / max [s] |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|")
    rows = list(summary["per_scenario"].items()) + [("all", summary["overall"])]
    for name, s in rows:
        lo, hi = s["wilson95"]
        ci = "–" if lo is None else f"[{100 * lo:.1f}, {100 * hi:.1f}] %"
        original = ORIGINAL_PICK_AND_PLACE.get(name, {}) if not summary.get("random_poses") else {}
        w = s["wall_per_trial_s"]
        wall = "–" if w["mean"] is None else f"{w['mean']:.2f} / {w['max']:.2f}"
        used = {k: v for k, v in s.get("fallbacks", {}).items() if k != "none"}   # older summaries: none
        lines.append(f"| {name} | {s['successes']}/{s.get('feasible_trials', s['trials'])} "
                     f"({_pct(s['success_rate'])}) | {ci} | {s.get('infeasible', 0)} | "
                     f"{original.get('success', '–')} | {_mm(s['xy_error_m_successes'])} | {original.get('xy', '–')} | "
                     f"{s['failures_by_phase'] or '–'} | {used or '–'} | {s['robot_obstacle_contacts']} | {wall} |")
    targets = summary.get("targets", {})
    if targets:
        lines.append("\n| target | goal | measured | met |")
        lines.append("|---|---|---|---|")
        for key, t in targets.items():
            measured = t.get("measured", t.get("measured_max"))
            lines.append(f"| {key} | {t['target']} | {json.dumps(measured, default=str)} | "
                         f"{'yes' if t['met'] else 'NO'} |")
    infeasible = summary["overall"].get("infeasible_trials") or []
    if infeasible:
        lines.append("\nInfeasible trials (found before any motion, not in the success rate):\n")
        lines.append("| scenario | trial | x [m] | y [m] | yaw [rad] | reason | why |")
        lines.append("|---|---|---|---|---|---|---|")
        for e in infeasible:
            lines.append(f"| {e['scenario']} | {e['trial']} | {e['x_m']:.3f} | {e['y_m']:.3f} | {e['yaw_rad']:.2f} | "
                         f"{e['reason']} | {e['message']} |")
    rss = summary["overall"].get("rss_mb", {})
    if rss.get("first") is not None:
        lines.append(f"\nRSS: first {rss['first']:.0f} MiB, last {rss['last']:.0f} MiB, max {rss['max']:.0f} MiB.")
    return lines


def render_planning_interpolation(summary: dict, folder: Path, root: Path) -> List[str]:
    lines = ["| pick | start | method | duration [s] | Table 3 [s] | error | path length [m] | original [m] |",
             "|---|---|---|---|---|---|---|---|"]
    for r in summary.get("results", []):
        lines.append(f"| {r['pick_index']} | {r['start']} | {r['method']} | {r['duration_s']:.3f} | "
                     f"{r['table3_duration_s']:.2f} | {100 * r['duration_rel_error']:+.2f} % | "
                     f"{r['path_length_kdl_m']:.3f} | {r['spec_path_length_m']:.3f} |")
    lines.append(f"\nTable 3 reproduced: **{summary.get('table3_reproduced')}**.")
    return lines


def _num(value, fmt: str = ".3f", scale: float = 1.0) -> str:
    return "–" if value is None else f"{scale * value:{fmt}}"


def render_planning_sampling(summary: dict, folder: Path, root: Path) -> List[str]:
    lines = ["| planner | success | median planning time [s] | median query time [s] | median duration, original "
             "limits [s] | original planning time [s] | original duration [s] |", "|---|---|---|---|---|---|---|"]
    reference = summary.get("reference_original") or {}
    for key, group in summary.get("groups", {}).items():
        s = group["all"]
        ref = reference.get(key.replace("_reuse", ""), {}) if not key.endswith("_reuse") else {}
        original_plan = (f"{ref['planning_time_mean_s']:.3f} ± {ref['planning_time_sd_s']:.3f}"
                         if "planning_time_mean_s" in ref else "–")
        original_duration = f"{ref['duration_mean_s']:.2f} ± {ref['duration_sd_s']:.2f}" if "duration_mean_s" in ref \
            else "–"
        lines.append(f"| {key} | {s['successes']}/{s['queries']} ({_pct(s['success_rate'])}) | "
                     f"{_num(s['planning_time_s'].get('median'), '.4f')} | "
                     f"{_num(s.get('query_time_s', {}).get('median'), '.4f')} | "
                     f"{_num(s.get('duration_s_a0', {}).get('median'), '.2f')} | {original_plan} | "
                     f"{original_duration} |")
    return lines


def render_pose_estimation(summary: dict, folder: Path, root: Path) -> List[str]:
    reference = {r["sigma"]: r for r in summary.get("reference_original") or []}
    lines = [f"Method `{summary.get('method')}`, {summary.get('poses')} poses x {summary.get('iterations')} "
             f"iterations, seed {summary.get('seed')}.\n",
             "| sigma | binary (ours) | original binary | found | sigma theta [deg] | median wall [s] | original "
             "mean time [s] |", "|---|---|---|---|---|---|---|"]
    for e in summary.get("table", []):
        ref = reference.get(e["sigma"], {})
        lines.append(f"| {e['sigma']:g} | {_num(e.get('binary_pct'), '.1f')} % | "
                     f"{_num(ref.get('binary_pct'), '.1f')} % | {_num(e.get('found_pct'), '.1f')} % | "
                     f"{_num(e.get('sigma_theta_deg'), '.2f')} | {_num(e.get('median_wall_s'), '.3f')} | "
                     f"{_num(ref.get('mean_time_s'), '.3f')} |")
    empty = summary.get("empty_scenes") or {}
    if empty:
        lines.append(f"\nEmpty scenes: {empty.get('false_poses')} false poses in {empty.get('trials')} trials.")
    return lines


def render_reachability(summary: dict, folder: Path, root: Path) -> List[str]:
    lines = ["| grasp | max (ours) | original | centre (ours) | original | at (0.4, 0.5) | original | non-zero cells "
             "| original |", "|---|---|---|---|---|---|---|---|---|"]
    for grasp, r in summary.get("results", {}).items():
        ref = r.get("original") or {}
        lines.append(f"| {grasp} | {r['max']} | {ref.get('max', '–')} | {r['centre']} | {ref.get('centre', '–')} | "
                     f"{r['at_0.4_0.5']} | {ref.get('at_0.4_0.5', '–')} | {r['nonzero_cells']} / {r.get('cells')} | "
                     f"{ref.get('nonzero_cells', '–')} |")
    return lines


def render_pick_area(summary: dict, folder: Path, root: Path) -> List[str]:
    """One line per object: the share of the pad's poses with a plan, the fallbacks, the infeasible ones by code."""
    lines = [f"Layout `{summary.get('scenario')}`, the whole pick pad, yaw step {summary.get('yaw_step_deg')} deg.\n",
             "| object | poses with a plan | fallbacks (poses using each) | infeasible by code | planning mean / max [s] |",
             "|---|---|---|---|---|"]
    for name, s in summary["per_object"].items():
        w = s["planning_wall_s"]
        wall = "–" if w["mean"] is None else f"{w['mean']:.2f} / {w['max']:.2f}"
        lines.append(f"| {name} | {s['feasible']}/{s['points']} ({_pct(s['share_feasible'])}) | "
                     f"{s['feasible_per_fallback'] or '–'} | {s['infeasible_by_code'] or '–'} | {wall} |")
    return lines


def render_generic(summary: dict, folder: Path, root: Path) -> List[str]:
    keys = {k: v for k, v in summary.items() if isinstance(v, (int, float, str, bool))}
    return ["| key | value |", "|---|---|"] + [f"| {k} | {v} |" for k, v in keys.items()]


RENDERERS: Dict[str, Callable] = {"pick_and_place": render_pick_and_place,
                                  "planning_interpolation": render_planning_interpolation,
                                  "planning_sampling": render_planning_sampling,
                                  "pose_estimation": render_pose_estimation,
                                  "reachability": render_reachability, "pick_area": render_pick_area}


def render_section(name: str, summary: dict, folder: Path, root: Path) -> List[str]:
    """The experiment's table; the generic one (with a note) if its summary lacks a field the renderer reads."""
    try:
        return RENDERERS.get(name, render_generic)(summary, folder, root)
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        return [f"(no {name} table: summary.json has no field {error}; its scalar fields follow)\n"] \
            + render_generic(summary, folder, root)


def render_report(results_dir) -> str:
    root = Path(results_dir)
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no such results folder")
    summaries = sorted(root.rglob("summary.json"))
    if not summaries:
        raise FileNotFoundError(f"{root}: no summary.json below it (run an experiment with --out {root}/NAME)")
    lines = ["# ROVI results", "", f"Results folder: `{root}`; each section is one experiment run, beside the "
             "original's numbers (workcell-spec §6).", ""]
    for path in summaries:
        try:
            summary = json.loads(path.read_text())
        except json.JSONDecodeError as error:
            raise ValueError(f"{path}: not valid JSON ({error})") from error
        name = summary.get("experiment", "unknown")
        lines.append(f"## {name}: `{os.path.relpath(path.parent, root)}`\n")
        if summary.get("quick"):
            lines.append("*Quick protocol (--quick): a smoke test, not comparable with the original's numbers.*\n")
        lines += render_section(name, summary, path.parent, root)
        figures = _figures(path.parent, root)
        if figures:
            lines.append("")
            lines += figures
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results_dir", type=Path, help="folder holding experiment outputs (summary.json files)")
    parser.add_argument("--out", type=Path, default=None, help="Markdown file (default RESULTS_DIR/report.md)")
    args = parser.parse_args(argv)
    try:
        text = render_report(args.results_dir)
    except (FileNotFoundError, ValueError) as error:
        print(f"report: {error}", file=sys.stderr)
        return 2
    out = args.out or args.results_dir / "report.md"
    out.write_text(text)
    print(f"report written to {out}")
    return 0
