"""The ur5_dynamics benchmark (``rosrun ur5_dynamics benchmark --help``): per-call times from Python, batch
throughput, the C++ core's IK time, and a comparison of the IK with the PyPI package ur_analytic_ik on the same
random poses (time ratio, agreement of the solution sets through FK).

``run(seed, poses, number) -> Timings``; ``summary(timings) -> dict`` (summary.json); ``write_results(out, timings)``
writes summary.json, timings.csv and timings.png.
"""
from __future__ import annotations

import csv
import json
import platform
import sys
import timeit
from dataclasses import dataclass
from pathlib import Path
from typing import Dict

import numpy as np

import ur5_dynamics as u

# the calls that must each take at most 10 us from Python (the interface contract)
CONTRACT_CALLS = ("fwd_kin", "fwd_kin_tcp", "inv_kin", "inv_kin_nearest", "jacobian", "mass", "coriolis",
                  "gravity", "inverse_dynamics")


@dataclass
class Timings:
    seed: int
    poses: int
    per_call_s: Dict[str, float]     # one call, s
    fk_batch_s: float                # fwd_kin_batch, s per pose
    ik_batch_s: float                # inv_kin_batch, s per pose
    core_s: float                    # the C++ inv_kin alone, s per pose
    mean_solutions: float            # IK solutions per pose
    comparison: Dict                 # compare_ur_analytic_ik's result


def per_call_s(function, args, number, repeat=7):
    """Best-of-`repeat` mean time of one call (s)."""
    return min(timeit.repeat(lambda: function(*args), number=number, repeat=repeat)) / number


def wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


def compare_ur_analytic_ik(Ts, ours, counts, number):
    """Time ur_analytic_ik.ur5 on the same poses and check its solutions against ours through our FK."""
    try:
        from ur_analytic_ik import ur5 as theirs  # pylint: disable=import-outside-toplevel
    except ImportError as error:
        return {"available": False, "error": str(error)}
    # frames: their base is the DH base (link0 turned by pi about z); their tool frame differs from ee by a constant
    link0_T_dh0 = np.diag([-1.0, -1.0, 1.0, 1.0])
    q_ref = np.array([0.3, -1.1, 0.9, -0.4, 1.2, 0.5])
    their_T_ee = np.linalg.inv(theirs.forward_kinematics(*q_ref)) @ np.linalg.inv(link0_T_dh0) @ u.fwd_kin(q_ref)
    ee_T_their = np.linalg.inv(their_T_ee)
    their_poses = [np.ascontiguousarray(np.linalg.inv(link0_T_dh0) @ T @ ee_T_their) for T in Ts]
    sample = their_poses[: min(len(their_poses), 2000)]
    start = timeit.default_timer()
    for _ in range(number):
        for T in sample:
            theirs.inverse_kinematics(T)
    their_s = (timeit.default_timer() - start) / (number * len(sample))
    agree = 0
    their_counts = []
    max_pose_error_m = 0.0
    for k, T in enumerate(their_poses):
        sols = np.array(theirs.inverse_kinematics(T)).reshape(-1, 6)
        sols = sols[np.all(np.isfinite(sols), axis=1)]
        their_counts.append(len(sols))
        for s in sols:
            max_pose_error_m = max(max_pose_error_m, float(np.abs(u.fwd_kin(s) - Ts[k]).max()))
        mine = ours[k, :counts[k]]
        # same solution set: every one of theirs is one of ours (mod 2 pi), and as many
        matched = all(np.any(np.max(np.abs(wrap(mine - s)), axis=1) < 1e-6) for s in sols)
        agree += int(matched and len(sols) == counts[k])
    return {"available": True, "per_pose_s": their_s, "mean_solutions": float(np.mean(their_counts)),
            "solution_sets_agree_fraction": agree / len(Ts),
            "their_solutions_max_pose_error_through_our_fk": max_pose_error_m}


def run(seed: int = 0, poses: int = 10000, number: int = 2000, repeats: int = 5) -> Timings:
    """Time every call on random joint states within the URDF's limits (seeded)."""
    if poses < 2 or number < 1 or repeats < 1:
        raise ValueError(f"benchmark: need poses >= 2, number >= 1 and repeats >= 1, got {poses}, {number}, "
                         f"{repeats}")
    rng = np.random.default_rng(seed)
    Q = rng.uniform(u.Q_MIN, u.Q_MAX, size=(poses, 6))
    QD = rng.uniform(-u.QD_MAX, u.QD_MAX, size=(poses, 6))
    Ts = u.fwd_kin_batch(Q)
    q, qd, qdd, T = Q[0], QD[0], QD[1], Ts[0]
    calls = {
        "fwd_kin": (u.fwd_kin, (q,)),
        "fwd_kin_tcp": (u.fwd_kin_tcp, (q,)),
        "inv_kin": (u.inv_kin, (T,)),
        "inv_kin_nearest": (u.inv_kin, (T, q)),
        "jacobian": (u.jacobian, (q,)),
        "mass": (u.mass, (q,)),
        "coriolis": (u.coriolis, (q, qd)),
        "gravity": (u.gravity, (q,)),
        "inverse_dynamics": (u.inverse_dynamics, (q, qd, qdd)),
        "mass_coriolis_gravity": (u.mass_coriolis_gravity, (q, qd)),
    }
    per_call = {name: per_call_s(f, a, number) for name, (f, a) in calls.items()}
    per_call["mass+coriolis+gravity"] = per_call["mass"] + per_call["coriolis"] + per_call["gravity"]
    fk_batch_s = per_call_s(u.fwd_kin_batch, (Q,), 1, repeats) / len(Q)
    ik_batch_s = per_call_s(u.inv_kin_batch, (Ts,), 1, repeats) / len(Ts)
    core_s, _ = min((u._core.inv_kin_core_time(Ts, 3) for _ in range(repeats)),  # pylint: disable=protected-access
                    key=lambda r: r[0])
    solutions, counts = u.inv_kin_batch(Ts)
    comparison = compare_ur_analytic_ik(Ts, solutions, counts, number=3)
    if comparison.get("available"):
        comparison["time_ratio_theirs_over_our_batch"] = comparison["per_pose_s"] / ik_batch_s
        comparison["time_ratio_theirs_over_our_single_call"] = comparison["per_pose_s"] / per_call["inv_kin"]
    return Timings(seed, poses, per_call, fk_batch_s, ik_batch_s, core_s, float(counts.mean()), comparison)


def summary(timings: Timings) -> Dict:
    """summary.json: the timings in us, the targets met and the machine."""
    per_call = timings.per_call_s
    targets = {"one_python_call_le_10us": max(per_call[k] for k in CONTRACT_CALLS) <= 10e-6,
               "mass_coriolis_gravity_le_20us": per_call["mass+coriolis+gravity"] <= 20e-6,
               "inv_kin_batch_le_5us_per_pose": timings.ik_batch_s <= 5e-6,
               "inv_kin_core_le_2us_per_pose": timings.core_s <= 2e-6}
    result = {
        "seed": timings.seed, "poses": timings.poses, "python": sys.version.split()[0],
        "machine": platform.machine(), "processor": platform.processor() or platform.node(),
        "per_call_us": {k: v * 1e6 for k, v in per_call.items()},
        "batch": {"fwd_kin_batch_us_per_pose": timings.fk_batch_s * 1e6,
                  "inv_kin_batch_us_per_pose": timings.ik_batch_s * 1e6,
                  "fwd_kin_batch_poses_per_s": 1.0 / timings.fk_batch_s,
                  "inv_kin_batch_poses_per_s": 1.0 / timings.ik_batch_s},
        "inv_kin_core_us_per_pose": timings.core_s * 1e6,
        "inv_kin_mean_solutions": timings.mean_solutions,
        "ur_analytic_ik": {k: (v * 1e6 if k == "per_pose_s" else v) for k, v in timings.comparison.items()},
        "targets_met": targets,
    }
    if "per_pose_s" in result["ur_analytic_ik"]:
        result["ur_analytic_ik"]["per_pose_us"] = result["ur_analytic_ik"].pop("per_pose_s")
    return result


def write_results(out: Path, timings: Timings) -> Dict:
    """Write out/summary.json, out/timings.csv and (with matplotlib) out/timings.png; return the summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result = summary(timings)
    (out / "summary.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    rows = [(name, seconds) for name, seconds in timings.per_call_s.items()]
    rows += [("inv_kin_batch_per_pose", timings.ik_batch_s), ("inv_kin_core_per_pose", timings.core_s)]
    with open(out / "timings.csv", "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["call", "us"])
        for name, seconds in rows:
            writer.writerow([name, f"{seconds * 1e6:.3f}"])
    _plot(out / "timings.png", timings)
    return result


def _plot(path: Path, timings: Timings) -> None:
    try:
        import matplotlib  # pylint: disable=import-outside-toplevel
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # pylint: disable=import-outside-toplevel
    except ImportError:
        return
    names = list(timings.per_call_s) + ["inv_kin_batch/pose", "inv_kin_core/pose"]
    values = [v * 1e6 for v in timings.per_call_s.values()] + [timings.ik_batch_s * 1e6, timings.core_s * 1e6]
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.barh(names, values)
    ax.set_xlabel("time per call [us]")
    ax.set_title("ur5_dynamics from Python")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
