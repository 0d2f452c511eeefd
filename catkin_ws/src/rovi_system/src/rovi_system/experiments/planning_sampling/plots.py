"""planning_sampling's figures: fig_<planner>[_reuse].png per planner mode (Figs. 14 / 15: the first query's TCP
paths, planning time and duration per location) and fig_comparison.png (Fig. 16), from trials.csv rows."""
from __future__ import annotations

import csv
from pathlib import Path
from typing import List

import numpy as np

from rovi_system.experiments.planning_sampling.summary import group, typed_row
from rovi_system.experiments.planning_sampling.trial import example_path_file


def _pyplot():
    import matplotlib  # pylint: disable=import-outside-toplevel

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # pylint: disable=import-outside-toplevel

    return plt


def _timed(row, i) -> bool:
    """The query succeeded and has a finite duration at acceleration limit i."""
    value = row.get(f"duration_s_a{i}")
    return bool(row["success"]) and value is not None and bool(np.isfinite(value))


def _query_ms(row) -> float:
    return 1000 * (row.get("query_time_s") or row["planning_time_s"])


def _example_path(out: Path, planner: str, location: int):
    """The TCP path (N, 3) [m, world] of a planner's first query at a location, None when not recorded."""
    path = example_path_file(out, planner, location)
    if not path.is_file():
        return None
    with path.open(newline="") as handle:
        return np.array([[float(row[k]) for k in ("x_m", "y_m", "z_m")] for row in csv.DictReader(handle)])


def _planner_figure(plt, out: Path, config, rows, name: str, reuse: bool) -> None:
    labels = [f"x = {p[0]:.2f}" for p in config.pick_locations_m]
    locations = range(len(labels))
    subset = group(rows, planner=name, reuse=reuse)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    ax3 = fig.add_subplot(1, 3, 1, projection="3d")
    axes[0].remove()
    for k in locations:
        xyz = _example_path(out, name, k)
        if xyz is not None:
            ax3.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], label=labels[k])
    ax3.set_xlabel("x [m]"), ax3.set_ylabel("y [m]"), ax3.set_zlabel("z [m]")
    ax3.set_title("TCP paths (first query)")
    ax3.legend(fontsize=7)
    axes[1].boxplot([[_query_ms(r) for r in group(subset, location=k)] for k in locations], tick_labels=labels)
    axes[1].set_ylabel("planning time (goal + solve) [ms]")
    axes[1].set_title(f"{name}{' (roadmap reuse)' if reuse else ''}: planning time")
    n = len(labels)
    for i, a in enumerate(config.acceleration_limits_rad_s2):
        axes[2].boxplot([[r[f"duration_s_a{i}"] for r in group(subset, location=k) if _timed(r, i)]
                         for k in locations], positions=np.arange(n) * 3 + i + 1, widths=0.8,
                        tick_labels=[f"{lab}\na={a:g}" for lab in labels])
    axes[2].set_ylabel("trajectory duration [s]")
    axes[2].set_title("duration (a in rad/s², v = π rad/s)")
    axes[2].tick_params(axis="x", labelsize=7)
    fig.tight_layout()
    fig.savefig(out / f"fig_{name}{'_reuse' if reuse else ''}.png", dpi=120)
    plt.close(fig)


def _comparison_figure(plt, out: Path, config, rows) -> None:
    """Fig. 16: planning time and durations of every planner, accumulated over the locations."""
    keys = sorted({(r["planner"], r["reuse"]) for r in rows})
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    names = [f"{n}{' reuse' if r else ''}" for n, r in keys]
    axes[0].boxplot([[_query_ms(x) for x in group(rows, planner=n, reuse=r)] for n, r in keys], tick_labels=names)
    axes[0].set_yscale("log")
    axes[0].set_ylabel("planning time (goal + solve) [ms]")
    for i, a in enumerate(config.acceleration_limits_rad_s2):
        axes[1 + i].boxplot([[x[f"duration_s_a{i}"] for x in group(rows, planner=n, reuse=r) if _timed(x, i)]
                             for n, r in keys], tick_labels=names)
        axes[1 + i].set_ylabel(f"duration [s] at a = {a:g} rad/s²")
    for ax in axes:
        ax.tick_params(axis="x", labelsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig_comparison.png", dpi=120)
    plt.close(fig)


def write_plots(config, rows: List[dict], out_dir) -> None:
    """Every figure in out_dir (rows: trials.csv, strings by field name)."""
    out, plt = Path(out_dir), _pyplot()
    rows = [typed_row(r) for r in rows]
    for name, reuse in sorted({(r["planner"], r["reuse"]) for r in rows}):
        _planner_figure(plt, out, config, rows, name, reuse)
    _comparison_figure(plt, out, config, rows)
