"""report: one Markdown page with every experiment found under a results folder, each table beside the original's
numbers (workcell-spec §6), with its figures.

    rosrun rovi_system report RESULTS_DIR [--out FILE]

Every ``summary.json`` below RESULTS_DIR is one experiment run; its ``experiment`` key picks the renderer
(pick_and_place, planning_interpolation; others get a generic section). The page goes to RESULTS_DIR/report.md.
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
    lines.append("| location | success (ours) | Wilson 95 % | original success | xy error ours [mm] | original xy "
                 "[mm] | failures by phase | contacts | wall/trial mean / max [s] |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    rows = list(summary["per_scenario"].items()) + [("all", summary["overall"])]
    for name, s in rows:
        lo, hi = s["wilson95"]
        ci = "–" if lo is None else f"[{100 * lo:.1f}, {100 * hi:.1f}] %"
        original = ORIGINAL_PICK_AND_PLACE.get(name, {}) if not summary.get("random_poses") else {}
        w = s["wall_per_trial_s"]
        wall = "–" if w["mean"] is None else f"{w['mean']:.2f} / {w['max']:.2f}"
        lines.append(f"| {name} | {s['successes']}/{s['trials']} ({_pct(s['success_rate'])}) | {ci} | "
                     f"{original.get('success', '–')} | {_mm(s['xy_error_m_successes'])} | {original.get('xy', '–')} | "
                     f"{s['failures_by_phase'] or '–'} | {s['robot_obstacle_contacts']} | {wall} |")
    targets = summary.get("targets", {})
    if targets:
        lines.append("\n| target | goal | measured | met |")
        lines.append("|---|---|---|---|")
        for key, t in targets.items():
            measured = t.get("measured", t.get("measured_max"))
            lines.append(f"| {key} | {t['target']} | {json.dumps(measured, default=str)} | "
                         f"{'yes' if t['met'] else 'NO'} |")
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


def render_generic(summary: dict, folder: Path, root: Path) -> List[str]:
    keys = {k: v for k, v in summary.items() if isinstance(v, (int, float, str, bool))}
    return ["| key | value |", "|---|---|"] + [f"| {k} | {v} |" for k, v in keys.items()]


RENDERERS: Dict[str, Callable] = {"pick_and_place": render_pick_and_place,
                                  "planning_interpolation": render_planning_interpolation}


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
        lines += RENDERERS.get(name, render_generic)(summary, path.parent, root)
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
