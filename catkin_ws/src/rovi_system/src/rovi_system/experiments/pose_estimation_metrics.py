"""pose_estimation's metrics, results table, plots and seeding (report §4.1.2, §4.2.2; spec §6.4).

Rows here are parsed trials.csv rows (``parse_row``: numbers as float/int, by field name). Errors are estimate -
truth; the yaw error is rovi_vision.yaw_error modulo the object's symmetry.
"""
from __future__ import annotations

import math
from typing import List

import numpy as np

from rovi_system.experiments.runner import number
from rovi_system.stats import wilson_interval

INT_FIELDS = ("pose", "iteration", "empty", "found", "add_s_ok", "graspable", "false_pose")
TEXT_FIELDS = ("method", "sigma_unit", "status", "reason", "failed_reason")


def parse_row(row: dict) -> dict:
    """A trials.csv row (strings) with its numbers as float (int for counts and flags); empty cells NaN."""
    out = {}
    for field, value in row.items():
        if field in TEXT_FIELDS:
            out[field] = value
        elif field in INT_FIELDS:
            out[field] = int(value)
        else:
            out[field] = number(row, field)
    return out


def model_diameter_m(model_xyz: np.ndarray) -> float:
    """Largest distance between two model points (over the convex hull's vertices)."""
    from scipy.spatial import ConvexHull

    pts = np.asarray(model_xyz, float)
    hull = pts[ConvexHull(pts).vertices]
    d = np.linalg.norm(hull[:, None, :] - hull[None, :, :], axis=2)
    return float(d.max())


def add_s_m(model_xyz: np.ndarray, world_T_est: np.ndarray, world_T_true: np.ndarray, tree=None) -> float:
    """ADD-S: mean over the model points at the true pose of the distance to the nearest model point at the
    estimated pose (symmetry-aware average distance, Hinterstoisser et al. 2012)."""
    from scipy.spatial import cKDTree

    est = model_xyz @ world_T_est[:3, :3].T + world_T_est[:3, 3]
    true = model_xyz @ world_T_true[:3, :3].T + world_T_true[:3, 3]
    tree = cKDTree(est) if tree is None else tree
    return float(tree.query(true)[0].mean())


def random_poses(config: PoseEstimationConfig, count: int, seed: int) -> np.ndarray:
    """(count, 3) x, y, yaw in the pick area (seeded)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    return np.column_stack([rng.uniform(*config.x_range_m, count), rng.uniform(*config.y_range_m, count),
                            rng.uniform(-math.pi, math.pi, count)])


def noise_rng(seed: int, pose: int, sigma_index: int, iteration: int) -> np.random.Generator:
    """The generator of one trial's noise: independent of the trial order."""
    return np.random.default_rng(np.random.SeedSequence([seed, 1, pose + 1, sigma_index, iteration]))


def summarise(rows: List[dict], sigmas, config, method) -> dict:
    """The results table: one entry per sigma, the empty scenes, the reference and the targets."""
    table = []
    for sigma in sigmas:
        trials = [r for r in rows if r["sigma"] == sigma and not r["empty"]]
        if not trials:
            continue
        found = [r for r in trials if r["found"]]
        n = len(trials)
        grasp = sum(r["graspable"] for r in trials)
        lo, hi = wilson_interval(grasp, n)

        def stat(key, fn):
            values = np.array([r[key] for r in found], float)
            return float(fn(values)) if len(values) > 1 else None

        walls = np.array([r["wall_s"] for r in trials], float)
        cpus = np.array([r["cpu_s"] for r in trials], float)
        table.append({
            "sigma": sigma, "trials": n, "found_pct": 100.0 * len(found) / n, "binary_pct": 100.0 * grasp / n,
            "binary_wilson95_pct": [100.0 * lo, 100.0 * hi],
            "mean_e_x_mm": stat("e_x_mm", np.mean), "sigma_x_mm": stat("e_x_mm", lambda v: v.std(ddof=1)),
            "mean_e_y_mm": stat("e_y_mm", np.mean), "sigma_y_mm": stat("e_y_mm", lambda v: v.std(ddof=1)),
            "median_e_xy_mm": stat("e_xy_mm", np.median), "max_e_xy_mm": stat("e_xy_mm", np.max),
            "sigma_theta_deg": stat("e_yaw_deg", lambda v: v.std(ddof=1)),
            "median_abs_e_theta_deg": stat("e_yaw_deg", lambda v: np.median(np.abs(v))),
            "add_s_pct": 100.0 * sum(r["add_s_ok"] for r in trials) / n,
            "median_wall_s": float(np.median(walls)), "mean_wall_s": float(walls.mean()),
            "median_cpu_s": float(np.median(cpus)), "mean_cpu_s": float(cpus.mean()),
        })
        base_cpus = np.array([r.get("baseline_cpu_s", math.nan) for r in trials], float)
        if np.isfinite(base_cpus).any():         # --baseline-params: the A/B on the same observations
            ok = np.isfinite(base_cpus)
            base_found = [r for r in trials if r.get("baseline_found") == 1]
            table[-1]["baseline"] = {
                "found_pct": 100.0 * len(base_found) / n,
                "mean_e_x_mm": float(np.nanmean([r["baseline_e_x_mm"] for r in base_found])) if base_found else None,
                "mean_e_y_mm": float(np.nanmean([r["baseline_e_y_mm"] for r in base_found])) if base_found else None,
                "median_cpu_s": float(np.median(base_cpus[ok])),
                "median_cpu_ratio": float(np.median(cpus[ok] / base_cpus[ok])),   # evaluated / baseline, per draw
            }
    empty = [r for r in rows if r["empty"]]
    empty_summary = {"trials": len(empty), "false_poses": sum(r["false_pose"] for r in empty),
                     "by_sigma": {str(s): sum(r["false_pose"] for r in empty if r["sigma"] == s) for s in sigmas}}
    ref = method.reference
    reference = [{"sigma": s, "binary_pct": b, "mean_time_s": t} for s, b, t in
                 zip(ref.sigmas, ref.binary_pct, ref.mean_time_s)]
    checks = []
    by_sigma = {e["sigma"]: e for e in table}
    for sigma_max, pct in method.targets.binary:
        for e in table:
            if e["sigma"] <= sigma_max:
                checks.append({"target": f"binary >= {pct} % at sigma {e['sigma']} (<= {sigma_max})",
                               "value": e["binary_pct"], "met": e["binary_pct"] >= pct})
    for sigma_max, *limits in method.targets.bias_mm:  # the estimator's bias: the mean signed error per axis
        for e in table:
            if e["sigma"] <= sigma_max:
                for axis, limit in zip("xy", limits):
                    v = e[f"mean_e_{axis}_mm"]
                    checks.append({"target": f"|mean e_{axis}| <= {limit} mm at sigma {e['sigma']} (<= {sigma_max})",
                                   "value": v, "met": v is not None and abs(v) <= limit})
    if method.targets.sigma_theta_deg_at_0 is not None and 0 in by_sigma:
        v = by_sigma[0]["sigma_theta_deg"]
        checks.append({"target": f"sigma_theta <= {method.targets.sigma_theta_deg_at_0} deg at sigma 0",
                       "value": v, "met": v is not None and v <= method.targets.sigma_theta_deg_at_0})
    if method.targets.median_time_s is not None:
        for e in table:
            checks.append({"target": f"median wall time <= {method.targets.median_time_s} s at sigma {e['sigma']}",
                           "value": e["median_wall_s"], "met": e["median_wall_s"] <= method.targets.median_time_s,
                           "median_cpu_s": e["median_cpu_s"]})
    if empty:
        checks.append({"target": f"<= {method.targets.false_poses_on_empty} false poses on empty scenes",
                       "value": empty_summary["false_poses"],
                       "met": empty_summary["false_poses"] <= method.targets.false_poses_on_empty})
    return {"table": table, "empty_scenes": empty_summary, "reference_original": reference, "targets": checks,
            "all_targets_met": all(c["met"] for c in checks)}


def plot(rows, sigmas, unit, method_name, out: Path, graspable_xy_m: float):
    """Figs. 18/20 style: the x/y error scatter per sigma with the graspable circle, and binary/time against sigma."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(sigmas)
    cols = min(n, 4)
    fig, axes = plt.subplots(int(math.ceil(n / cols)), cols, figsize=(3.2 * cols, 3.2 * math.ceil(n / cols)),
                             squeeze=False)
    r_mm = graspable_xy_m * 1000.0
    for ax, sigma in zip(axes.flat, sigmas):
        pts = [(r["e_x_mm"], r["e_y_mm"]) for r in rows if r["sigma"] == sigma and not r["empty"] and r["found"]]
        if pts:
            e = np.array(pts, float)
            ax.scatter(e[:, 0], e[:, 1], s=6, alpha=0.6)
        ax.add_patch(plt.Circle((0, 0), r_mm, fill=False, ls="--", color="k"))
        ax.set_xlim(-2 * r_mm, 2 * r_mm)
        ax.set_ylim(-2 * r_mm, 2 * r_mm)
        ax.set_aspect("equal")
        ax.set_title(f"sigma = {sigma:g} {unit}")
        ax.set_xlabel("e_x [mm]")
        ax.set_ylabel("e_y [mm]")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(f"{method_name}: position error (estimate - truth); dashed: graspable {r_mm:g} mm")
    fig.tight_layout()
    fig.savefig(out / "scatter_xy.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    for sigma in sigmas:
        e = [r["e_yaw_deg"] for r in rows if r["sigma"] == sigma and not r["empty"] and r["found"]]
        axes[0].scatter([sigma] * len(e), e, s=6, alpha=0.5, color="C0")
    axes[0].set_xlabel(f"sigma [{unit}]")
    axes[0].set_ylabel("yaw error mod symmetry [deg]")
    binary = [100.0 * np.mean([r["graspable"] for r in rows if r["sigma"] == s and not r["empty"]]) for s in sigmas]
    axes[1].plot(sigmas, binary, "o-")
    axes[1].set_ylim(0, 105)
    axes[1].set_xlabel(f"sigma [{unit}]")
    axes[1].set_ylabel("binary graspable [%]")
    walls = [[r["wall_s"] for r in rows if r["sigma"] == s and not r["empty"]] for s in sigmas]
    axes[2].boxplot(walls)
    axes[2].set_xticks(range(1, len(sigmas) + 1), [f"{s:g}" for s in sigmas])
    axes[2].set_xlabel(f"sigma [{unit}]")
    axes[2].set_ylabel("run time [s]")
    fig.tight_layout()
    fig.savefig(out / "yaw_binary_time.png", dpi=110)
    plt.close(fig)


def format_table(summary) -> str:
    """The results table printed at the end of a run (ex, ey: the mean signed errors, the bias)."""
    lines = [f"{summary['method']}: {summary['poses']} poses x {summary['iterations']} iterations, "
             f"seed {summary['seed']}",
             f"{'sigma':>6} {'binary%':>8} {'found%':>7} {'ex mm':>7} {'ey mm':>7} {'sx mm':>7} {'sy mm':>7} "
             f"{'sth deg':>8} {'ADD-S%':>7} {'med s':>7} {'cpu s':>7}"]
    for e in summary["table"]:
        def f(v, w=7, d=2):
            return f"{v:{w}.{d}f}" if v is not None else " " * (w - 1) + "-"
        lines.append(f"{e['sigma']:>6g} {f(e['binary_pct'], 8, 1)} {f(e['found_pct'], 7, 1)} {f(e['mean_e_x_mm'])} "
                     f"{f(e['mean_e_y_mm'])} {f(e['sigma_x_mm'])} "
                     f"{f(e['sigma_y_mm'])} {f(e['sigma_theta_deg'], 8)} {f(e['add_s_pct'], 7, 1)} "
                     f"{f(e['median_wall_s'], 7, 3)} {f(e['median_cpu_s'], 7, 3)}")
    for e in summary["table"]:
        b = e.get("baseline")
        if b:
            lines.append(f"baseline at {e['sigma']:g}: found {b['found_pct']:.1f} %, ex {b['mean_e_x_mm']:.2f} mm, "
                         f"ey {b['mean_e_y_mm']:.2f} mm, median cpu {b['median_cpu_s']:.3f} s; evaluated / baseline "
                         f"cpu, median per draw: {b['median_cpu_ratio']:.3f}")
    es = summary["empty_scenes"]
    lines.append(f"empty scenes: {es['false_poses']} false poses in {es['trials']} trials")
    for c in summary["targets"]:
        lines.append(f"  [{'ok' if c['met'] else 'MISSED'}] {c['target']}: {c['value']}")
    return "\n".join(lines)
