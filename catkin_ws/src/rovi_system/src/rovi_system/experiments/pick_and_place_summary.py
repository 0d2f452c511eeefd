"""pick_and_place results: the summary of trials.csv (per location and overall: success with its Wilson 95 %
interval, xy errors, failures by phase, contacts, wall time, RSS; the original's numbers and the targets beside
them), the table printed at the end and the report's Fig. 22 plots. Rows are read by field name.

Infeasible trials (``infeasible`` "1": the planning found no way before any arm motion) are counted apart: the
success rate and its interval are over the feasible trials, failures by phase and reason count feasible trials
only, and each infeasible trial is listed (scenario, trial, pose, reason). ``fallbacks`` counts the trials that
used each fallback (a trial may use several). trials.csv files from before these columns summarize as all
feasible, first choice."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, Optional

import numpy as np

from rovi_system.experiments.runner import number
from rovi_system.pipeline.phases import PHASES
from rovi_system.pipeline.trial_row import WALL_CATEGORIES, parse_wall_by_phase
from rovi_system.stats import describe, wilson_interval


def _group(rows, scenario=None):
    return [r for r in rows if scenario is None or r["scenario"] == scenario]


def is_infeasible(row) -> bool:
    """True for a trial found infeasible before any motion (older trials.csv files have no such column)."""
    return row.get("infeasible") == "1"


def _infeasible_entry(row) -> dict:
    return {"scenario": row["scenario"], "trial": int(row["trial"]), "x_m": number(row, "pick_x_m"),
            "y_m": number(row, "pick_y_m"), "yaw_rad": number(row, "pick_yaw_rad"),
            "phase": row.get("failed_phase") or "", "reason": row.get("failed_reason") or "",
            "message": row.get("message") or ""}


def _fallback_counts(rows) -> Dict[str, int]:
    """Trials per fallback name (the ";"-joined ``fallback`` cells); "none" counts the first-choice trials."""
    counts: Dict[str, int] = {}
    for r in rows:
        names = [name for name in (r.get("fallback") or "").split(";") if name] or ["none"]
        for name in names:
            counts[name] = counts.get(name, 0) + 1
    return dict(sorted(counts.items()))


def several_objects(rows) -> bool:
    """True if any trial had other objects on the pad (issue 16; older trials.csv files have no such column)."""
    return any(int(r.get("objects") or 1) > 1 for r in rows)


def _objects_block(rows, ok) -> dict:
    """Issue 16: how far the other objects moved (the most per trial, ground truth) and how often one moved more
    than the limit (``others_disturbed``), over every trial of several objects and over the successes."""
    multi = [r for r in rows if int(r.get("objects") or 1) > 1]
    return {"trials": len(multi), "objects_per_trial": describe(number(r, "objects") for r in multi),
            "others_max_disturbance_mm": describe(number(r, "others_max_disturbance_mm") for r in multi),
            "others_max_disturbance_mm_successes": describe(number(r, "others_max_disturbance_mm") for r in ok
                                                            if int(r.get("objects") or 1) > 1),
            "worst_disturbance_mm": max((number(r, "others_max_disturbance_mm") for r in multi
                                         if math.isfinite(number(r, "others_max_disturbance_mm"))), default=None),
            "trials_disturbing_others": sum(1 for r in multi if r.get("others_disturbed")),
            "identification": confusion(multi),
            "targets": dict(sorted(_counts(r.get("target") or "?" for r in multi).items()))}


def confusion(rows) -> dict:
    """The identification confusion matrix of the trials' first estimates (the ``identification`` cells,
    "true>identified" pairs): counts[true][identified], and the accuracy over the true objects (a model outside the
    library is right as "unknown"; "missed": no detection near it; true "none": a detection of nothing)."""
    counts: Dict[str, Dict[str, int]] = {}
    for r in rows:
        for pair in (r.get("identification") or "").split(";"):
            if ">" not in pair:
                continue
            truth, label = pair.split(">", 1)
            counts.setdefault(truth, {})
            counts[truth][label] = counts[truth].get(label, 0) + 1
    objects = sum(n for truth, row in counts.items() if truth != "none" for n in row.values())
    right = sum(row.get(truth, 0) for truth, row in counts.items() if truth != "none")
    return {"counts": {t: dict(sorted(row.items())) for t, row in sorted(counts.items())},
            "objects": objects, "correct": right, "accuracy": right / objects if objects else None,
            "spurious_detections": sum(counts.get("none", {}).values())}


def _counts(values) -> Dict[str, int]:
    counts: Dict[str, int] = {}
    for v in values:
        counts[v] = counts.get(v, 0) + 1
    return counts


def summarize_rows(rows) -> dict:
    infeasible = [r for r in rows if is_infeasible(r)]
    feasible = [r for r in rows if not is_infeasible(r)]
    n = len(feasible)
    ok = [r for r in feasible if r["success"] == "1"]
    failures: Dict[str, int] = {}
    reasons: Dict[str, int] = {}
    for r in feasible:
        if r["success"] != "1":
            failures[r["failed_phase"] or "unknown"] = failures.get(r["failed_phase"] or "unknown", 0) + 1
            reason = r.get("failed_reason") or "unknown"        # older trials.csv files have no such column
            reasons[reason] = reasons.get(reason, 0) + 1
    low, high = wilson_interval(len(ok), n) if n else (None, None)
    wall = [number(r, "wall_s") for r in rows]
    rss = [number(r, "rss_mb") for r in rows]
    fds = [number(r, "open_fds") for r in rows if r.get("open_fds")]        # older trials.csv: no such columns
    threads = [number(r, "threads") for r in rows if r.get("threads")]
    extra = {"objects": _objects_block(rows, ok)} if several_objects(rows) else {}
    clear = [r for r in rows if r.get("task") == "clear"]
    if clear:                            # issue 16: --task clear, every graspable object to the place pad
        extra["clear"] = {"scenes": len(clear), "scenes_all_placed": sum(r["success"] == "1" for r in clear),
                          "objects_placed": sum(int(number(r, "placed_objects") or 0) for r in clear
                                                if math.isfinite(number(r, "placed_objects"))),
                          "objects": sum(int(number(r, "graspable_objects") or 0) for r in clear
                                         if math.isfinite(number(r, "graspable_objects")))}
    return {
        **extra,
        "trials": len(rows), "feasible_trials": n, "successes": len(ok), "success_rate": len(ok) / n if n else None,
        "wilson95": [low, high], "infeasible": len(infeasible),
        "infeasible_trials": [_infeasible_entry(r) for r in infeasible],
        "fallbacks": _fallback_counts(feasible),
        "fallbacks_of_successes": _fallback_counts(ok),
        "xy_error_m_successes": describe(number(r, "xy_error_m") for r in ok),
        "xy_error_m_measured": describe(number(r, "xy_error_m") for r in rows),
        "estimate_xy_error_m": describe(number(r, "est_xy_error_m") for r in rows),
        "estimate_yaw_error_rad": describe(number(r, "est_yaw_error_rad") for r in rows),
        "tilt_rad_successes": describe(number(r, "tilt_rad") for r in ok),
        "max_tracking_error_rad": describe(number(r, "max_tracking_error_rad") for r in rows),
        "failures_by_phase": dict(sorted(failures.items())),
        "failures_by_reason": dict(sorted(reasons.items())),
        "robot_obstacle_contacts": int(sum(int(r["contacts"] or 0) for r in rows)),
        "trials_with_contacts": int(sum(1 for r in rows if int(r["contacts"] or 0) > 0)),
        "wall_per_trial_s": describe(wall),
        "wall_per_trial_s_with_fallback": describe(number(r, "wall_s") for r in feasible if r.get("fallback")),
        "sim_per_trial_s": describe(number(r, "sim_s") for r in rows),
        "phase_wall_s": {p: describe(number(r, f"t_{p}_s") for r in rows) for p in PHASES},
        "wall_profile_s": wall_profile(rows),
        "rss_mb": {"first": rss[0] if rss else None, "last": rss[-1] if rss else None,
                   "max": max(rss) if rss else None,
                   "growth_after_first_10": ((rss[-1] - rss[min(9, len(rss) - 1)]) / rss[min(9, len(rss) - 1)])
                   if len(rss) > 10 else None,
                   "open_fds": {"first": fds[0] if fds else None, "last": fds[-1] if fds else None},
                   "threads": {"first": threads[0] if threads else None, "last": threads[-1] if threads else None}},
    }


def wall_profile(rows) -> dict:
    """Where the trials' wall time went (trial_row's ``wall_*`` columns): each category's mean per trial, and
    per phase; rows without the columns (older trials.csv files) are left out."""
    rows = [r for r in rows if r.get("wall_by_phase")]
    per_phase: Dict[str, Dict[str, float]] = {}
    for r in rows:
        for phase, split in parse_wall_by_phase(r["wall_by_phase"]).items():
            for category, seconds in split.items():
                per_phase.setdefault(phase, dict.fromkeys(WALL_CATEGORIES, 0.0))[category] += seconds / len(rows)
    return {"trials": len(rows),
            "mean_per_trial": {c: (sum(number(r, f"wall_{c}_s") for r in rows) / len(rows)) if rows else None
                               for c in WALL_CATEGORIES},
            "mean_per_trial_by_phase": {p: per_phase[p] for p in PHASES if p in per_phase}}


def format_wall_profile(profile: dict) -> str:
    """The wall-time split as a table: a line per phase, a column per category [ms, mean per trial]."""
    if not profile.get("trials"):
        return "wall profile: no trial has the wall_* columns"
    head = f"{'phase [ms per trial]':<22}" + "".join(f"{c:>10}" for c in WALL_CATEGORIES) + f"{'total':>10}"
    lines = [head]
    rows = list(profile["mean_per_trial_by_phase"].items()) + [("all", profile["mean_per_trial"])]
    for phase, split in rows:
        lines.append(f"{phase:<22}" + "".join(f"{1e3 * split[c]:>10.1f}" for c in WALL_CATEGORIES)
                     + f"{1e3 * sum(split.values()):>10.1f}")
    return "\n".join(lines)


def summarize(rows, scenario_names, experiment, random_poses: bool, meta: dict) -> dict:
    per = {name: summarize_rows(_group(rows, name)) for name in scenario_names}
    overall = summarize_rows(rows)
    ref = experiment.reference
    reference = {}
    for i, name in enumerate(scenario_names):
        index = _location_index(name)
        if index is not None and index < len(ref.success) and not random_poses:
            reference[name] = {"success": ref.success[index], "trials": ref.trials[index],
                               "success_rate": ref.success[index] / ref.trials[index],
                               "wilson95": list(wilson_interval(ref.success[index], ref.trials[index])),
                               "xy_error_successes_mean_m": ref.xy_error_successes_mean_m[index],
                               "xy_error_successes_std_m": ref.xy_error_successes_std_m[index]}
    t = experiment.targets
    if any(r.get("task") == "clear" for r in rows):     # issue 16: every object placed in >= 90 % of the scenes
        rate_target = t.success_rate_clear
    elif several_objects(rows):         # issue 16: one object picked among others, the others left alone
        rate_target = t.success_rate_random_objects
    elif meta.get("random_layout"):     # of the feasible trials, on layouts the experiments never use
        rate_target = t.success_rate_random_layout
    else:
        rate_target = t.success_rate_random if random_poses else t.success_rate_per_location
    checks = {
        "success_rate": {"target": rate_target, "measured": {n: per[n]["success_rate"] for n in scenario_names},
                         "met": all(per[n]["success_rate"] is not None and per[n]["success_rate"] >= rate_target
                                    for n in scenario_names)},
        "xy_error_mean_m": {"target": t.xy_error_mean_m, "measured": overall["xy_error_m_successes"]["mean"],
                            "met": overall["xy_error_m_successes"]["mean"] is not None
                            and overall["xy_error_m_successes"]["mean"] <= t.xy_error_mean_m},
        "robot_obstacle_contacts": {"target": t.robot_obstacle_contacts,
                                    "measured": overall["robot_obstacle_contacts"],
                                    "met": overall["robot_obstacle_contacts"] <= t.robot_obstacle_contacts},
        "wall_per_trial_s": {"target": t.wall_per_trial_s, "measured_max": overall["wall_per_trial_s"]["max"],
                             "measured_mean": overall["wall_per_trial_s"]["mean"],
                             "met": overall["wall_per_trial_s"]["max"] is not None
                             and overall["wall_per_trial_s"]["max"] <= t.wall_per_trial_s},
        "rss_growth": {"target": t.rss_growth, "measured": overall["rss_mb"]["growth_after_first_10"],
                       "met": overall["rss_mb"]["growth_after_first_10"] is None
                       or overall["rss_mb"]["growth_after_first_10"] <= t.rss_growth},
    }
    if several_objects(rows):
        worst = overall["objects"]["worst_disturbance_mm"]
        checks["others_max_disturbance_mm"] = {"target": t.others_max_disturbance_mm, "measured_max": worst,
                                               "met": worst is not None and worst <= t.others_max_disturbance_mm}
    return dict(meta, per_scenario=per, overall=overall, reference=reference, targets=checks,
                label="DIAGNOSIS (ground-truth poses, not vision)" if meta.get("diagnosis_only") else "vision")


def _location_index(name: str) -> Optional[int]:
    prefix = "pick_location_"
    if name.startswith(prefix) and name[len(prefix):].isdigit():
        return int(name[len(prefix):])
    return None


def write_plots(out: Path, rows, scenario_names, experiment, random_poses: bool) -> None:
    """fig22_success.png (success per location with Wilson 95 % intervals, beside the original) and
    fig22_xy_error.png (xy error of every measured trial per location, the 0.05 m threshold marked)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(scenario_names)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(names), 4))
    rates, lows, highs = [], [], []
    for name in names:
        group = _group(rows, name)
        k = sum(r["success"] == "1" for r in group)
        n = max(len(group), 1)
        lo, hi = wilson_interval(k, n)
        rates.append(k / n), lows.append(max(0.0, k / n - lo)), highs.append(max(0.0, hi - k / n))   # rounding
    ax.bar(x - 0.2, rates, 0.4, yerr=[lows, highs], capsize=4, label="ROVI (this run)", color="tab:blue")
    ref = experiment.reference
    ref_rates = [ref.success[i] / ref.trials[i] if (i := _location_index(n)) is not None and i < len(ref.success)
                 and not random_poses else np.nan for n in names]
    if not all(np.isnan(ref_rates)):
        ax.bar(x + 0.2, ref_rates, 0.4, label="original (report §5.2)", color="tab:gray")
    ax.set_xticks(x, names, rotation=15)
    ax.set_ylim(0, 1.05), ax.set_ylabel("success rate"), ax.grid(alpha=0.3, axis="y")
    ax.set_title("pick and place: success (Wilson 95 % intervals)")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig22_success.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(names), 4))
    data = [[1e3 * number(r, "xy_error_m") for r in _group(rows, n) if math.isfinite(number(r, "xy_error_m"))]
            for n in names]
    ax.boxplot([d if d else [np.nan] for d in data], positions=x, widths=0.5, showfliers=False)
    rng = np.random.default_rng(0)
    for i, (name, d) in enumerate(zip(names, data)):
        ok = [r["success"] == "1" for r in _group(rows, name) if math.isfinite(number(r, "xy_error_m"))]
        jitter = rng.uniform(-0.12, 0.12, len(d))
        ax.scatter(i + jitter, d, s=10, c=["tab:green" if o else "tab:red" for o in ok], zorder=3)
    ax.axhline(1e3 * 0.05, color="r", ls="--", lw=1, label="success threshold 50 mm")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xticks(x, names, rotation=15)
    ax.set_ylabel("xy error to the place target [mm]"), ax.grid(alpha=0.3, axis="y")
    ax.set_title("pick and place: final xy error")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig22_xy_error.png", dpi=110)
    plt.close(fig)


def _format_infeasible(entry: dict) -> str:
    yaw = entry["yaw_rad"]
    pose = (f"x {entry['x_m']:.3f} y {entry['y_m']:.3f} yaw {math.degrees(yaw):.0f} deg"
            if all(isinstance(v, float) and math.isfinite(v) for v in (entry["x_m"], entry["y_m"], yaw)) else "pose ?")
    return f"  {entry['scenario']} trial {entry['trial']}: {pose}: {entry['reason']} ({entry['message']})"


def format_summary(summary: dict) -> str:
    """The table printed at the end of a campaign: one line per location and one for all (ok/n and the rate over
    the feasible trials, the infeasible ones apart), then the fallbacks used and the infeasible trials."""
    lines = ["*** DIAGNOSIS ONLY: ground-truth poses, not vision ***"] if summary.get("diagnosis_only") else []
    lines.append(f"{'scenario':<22} {'ok/n':>7} {'rate':>6} {'Wilson 95 %':>15} {'infeas':>6} {'xy mean±sd [mm]':>16} "
                 f"{'median':>7} {'contacts':>8} {'wall mean/max [s]':>18}  failures")
    for name, s in list(summary["per_scenario"].items()) + [("all", summary["overall"])]:
        xy = s["xy_error_m_successes"]
        lo, hi = s["wilson95"]
        rate = f"{100 * s['success_rate']:.1f}%" if s["success_rate"] is not None else "-"
        ci = f"[{100 * lo:.1f}, {100 * hi:.1f}]" if lo is not None else "-"
        xy_text = f"{1e3 * xy['mean']:.2f}±{1e3 * xy['std']:.2f}" if xy["mean"] is not None else "-"
        med = f"{1e3 * xy['median']:.2f}" if xy["median"] is not None else "-"
        w = s["wall_per_trial_s"]
        wall = f"{w['mean']:.2f}/{w['max']:.2f}" if w["mean"] is not None else "-"
        n_feasible = s.get("feasible_trials", s["trials"])
        lines.append(f"{name:<22} {s['successes']:>3}/{n_feasible:<3} {rate:>6} {ci:>15} {s.get('infeasible', 0):>6} "
                     f"{xy_text:>16} {med:>7} {s['robot_obstacle_contacts']:>8} {wall:>18}  {s['failures_by_phase']}")
    overall = summary["overall"]
    used = {k: v for k, v in overall.get("fallbacks", {}).items() if k != "none"}
    if used:
        w = overall["wall_per_trial_s_with_fallback"]
        wall = f"; their wall mean/max {w['mean']:.2f}/{w['max']:.2f} s" if w["mean"] is not None else ""
        lines.append(f"fallbacks (trials using each): {used}{wall}")
    if "objects" in overall:
        o, d = overall["objects"], overall["objects"]["others_max_disturbance_mm"]
        moved = (f"mean {d['mean']:.3f} mm, median {d['median']:.3f} mm, max {d['max']:.3f} mm"
                 if d["mean"] is not None else "-")
        lines.append(f"other objects ({o['trials']} trials of several objects): the most one moved per trial: {moved}; "
                     f"trials moving one > limit: {o['trials_disturbing_others']}")
        c = o["identification"]
        if c["objects"]:
            lines.append(f"identification (first estimates): {c['correct']}/{c['objects']} objects right "
                         f"({100 * c['accuracy']:.1f}%), {c['spurious_detections']} spurious; true > identified: "
                         f"{c['counts']}")
    if "clear" in overall:
        c = overall["clear"]
        lines.append(f"--task clear: every object placed in {c['scenes_all_placed']}/{c['scenes']} scenes; objects "
                     f"placed {c['objects_placed']}/{c['objects']}")
    if overall.get("infeasible_trials"):
        lines.append(f"infeasible trials ({overall['infeasible']}, not in the rate):")
        lines.extend(_format_infeasible(e) for e in overall["infeasible_trials"])
    if overall.get("wall_profile_s", {}).get("trials"):
        lines.append(format_wall_profile(overall["wall_profile_s"]))
    return "\n".join(lines)
