"""planning_interpolation's figures: paths_<start>.png (3D and top view, base frame, like the report's Fig. 11),
velocity_<start>.png (speed and velocity components, like Figs. 9 and 10), joint_velocity_<start>.png and
planning_time.png. They are rebuilt from the config (the trajectories are deterministic) and trials.csv."""
from __future__ import annotations

from pathlib import Path
from typing import List

import numpy as np

from rovi_system.experiments.planning_interpolation import cases as cs
from rovi_system.experiments.planning_interpolation.config import METHODS
from rovi_system.experiments.planning_interpolation.waypoints import plan as plan_trajectory
from rovi_system.experiments.runner import number

COLOURS = {"lin": "tab:blue", "par": "tab:orange"}
LABELS = {"lin": "linear", "par": "parabolic (rounded)"}


def _pyplot():
    import matplotlib  # pylint: disable=import-outside-toplevel

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # pylint: disable=import-outside-toplevel

    return plt


def _save(plt, fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _method_grid(plt, config):
    """One row per pick location, one column per method, shared y: (fig, axes, [(pick, method, ax)])."""
    n = len(config.pick_locations_m)
    fig, axes = plt.subplots(n, 2, figsize=(12, 3.2 * n), squeeze=False, sharey=True)
    return fig, axes, [(pick, method, axes[pick][col]) for pick in range(n) for col, method in enumerate(METHODS)]


def _paths(plt, out, config, cases, trajectories, start) -> None:
    picks = range(len(config.pick_locations_m))
    fig = plt.figure(figsize=(11, 4.2 * len(picks)))
    for pick in picks:
        W = cases.waypoints[(pick, start)]
        ax3 = fig.add_subplot(len(picks), 2, 2 * pick + 1, projection="3d")
        ax2 = fig.add_subplot(len(picks), 2, 2 * pick + 2)
        for method in METHODS:
            _, P = trajectories[(pick, start, method)].sample(config.export_dt_s)
            p = P[:, :3, 3]
            ax3.plot(p[:, 0], p[:, 1], p[:, 2], color=COLOURS[method], label=LABELS[method])
            ax2.plot(p[:, 0], p[:, 1], color=COLOURS[method], label=LABELS[method])
        ax3.scatter(W[:, 0, 3], W[:, 1, 3], W[:, 2, 3], color="k", s=12, label="waypoints")
        ax2.scatter(W[:, 0, 3], W[:, 1, 3], color="k", s=12, label="waypoints")
        for row, T in enumerate(W):
            ax2.annotate(str(row), T[:2, 3], textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax3.set_title(f"pick {pick} (x = {config.pick_locations_m[pick][0]:.2f} m), start: {start}")
        ax3.set_xlabel("x [m]"), ax3.set_ylabel("y [m]"), ax3.set_zlabel("z [m]")
        ax2.set_title("top view (base frame)")
        ax2.set_xlabel("x [m]"), ax2.set_ylabel("y [m]"), ax2.set_aspect("equal"), ax2.grid(alpha=0.3)
        ax2.legend(fontsize=8)
    _save(plt, fig, out / f"paths_{start}.png")


def _velocities(plt, out, config, trajectories, start) -> None:
    fig, axes, panels = _method_grid(plt, config)
    for pick, method, ax in panels:
        traj = trajectories[(pick, start, method)]
        t, _, V, _ = traj.sample_states(config.export_dt_s)
        for k, name in enumerate("xyz"):
            ax.plot(t, V[:, k], lw=1, label=f"v{name}")
        ax.plot(t, np.linalg.norm(V[:, :3], axis=1), color="k", lw=1.5, label="|v|")
        for t_end in traj.segment_end_times_s[:-1]:
            ax.axvline(t_end, color="grey", lw=0.5, ls=":")
        ax.set_title(f"pick {pick}, {LABELS[method]}: {traj.duration_s:.2f} s")
        ax.set_xlabel("t [s]"), ax.set_ylabel("EE velocity [m/s]"), ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8, ncol=4)
    _save(plt, fig, out / f"velocity_{start}.png")


def _joint_velocities(plt, out, config, joint_results, start) -> None:
    fig, axes, panels = _method_grid(plt, config)
    half = 0.5 * config.joint_dt_s
    for pick, method, ax in panels:
        result = joint_results[(pick, start, method)]
        for j in range(result.qd_rad_s.shape[1]):
            ax.plot(result.times_s, result.qd_rad_s[:, j], lw=1, label=f"joint {j + 1}")
        ax.axhline(result.qd_limit_rad_s[0], color="r", ls="--", lw=1, label="limit")
        ax.axhline(-result.qd_limit_rad_s[0], color="r", ls="--", lw=1)
        title = f"pick {pick}, {LABELS[method]}: {result.status.name}"
        if np.any(np.isfinite(result.max_abs_qd_rad_s)):
            title += f", max |qd| {np.nanmax(result.max_abs_qd_rad_s):.2f} rad/s"
        for i in result.unreachable_indices:
            ax.axvspan(result.times_s[i] - half, result.times_s[i] + half, color="r", alpha=0.15, lw=0)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("t [s]"), ax.set_ylabel("qd [rad/s]"), ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, ncol=4)
    _save(plt, fig, out / f"joint_velocity_{start}.png")


def _planning_times(plt, out, config, rows) -> None:
    picks = range(len(config.pick_locations_m))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), squeeze=False)
    keys = [(pick, start, method) for start in config.starts for pick in picks for method in METHODS]
    for ax, field, title in ((axes[0][0], "planning_time_ms", "Python call"), (axes[0][1], "core_time_ms", "C++ core")):
        data = [[number(r, field) for r in cs.case_rows(rows, *key)] for key in keys]
        ax.boxplot(data, tick_labels=[f"{p}/{m}\n{s}" for p, s, m in keys], showfliers=True)
        ax.set_yscale("log")
        ax.set_ylabel("planning time [ms]"), ax.set_title(f"planning time ({title}), {config.repetitions} repetitions")
        ax.tick_params(axis="x", labelsize=7)
        ax.grid(alpha=0.3, axis="y")
    _save(plt, fig, out / "planning_time.png")


def write_plots(config, rows: List[dict], out_dir) -> None:
    """Every figure of the run in out_dir (rows: trials.csv by field name)."""
    out, plt = Path(out_dir), _pyplot()
    cases = cs.load_cases(config)
    trajectories = {key: plan_trajectory(cases.rp, key[2], cases.waypoints[key[:2]], config) for key in cases.keys()}
    for start in config.starts:
        _paths(plt, out, config, cases, trajectories, start)
        _velocities(plt, out, config, trajectories, start)
        joint_results = {key: cs.joint_conversion(cases, config, traj)[1] for key, traj in trajectories.items()
                         if key[1] == start}
        if all(result is not None for result in joint_results.values()):
            _joint_velocities(plt, out, config, joint_results, start)
    _planning_times(plt, out, config, rows)
