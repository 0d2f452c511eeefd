"""compare_backends: the same pick_and_place campaign on the in-process backend and through the ROS graph, one
after the other on the same machine, and their comparison (issue 11's benchmark; not a test).

    rosrun rovi_system compare_backends --out DIR [--trials N] [--seed S] [--quick] [--resume] [-- EXTRA...]

DIR/sim and DIR/ros are ordinary pick_and_place results folders (trials.csv, summary.json); DIR/comparison.json
holds, per location, both success rates with their Wilson 95 % intervals and whether they overlap, the xy errors,
the contacts, the wall time per trial of each backend and their ratio, and each ROS node's RSS and CPU time.
EXTRA arguments go to both campaigns (e.g. --random-poses). Exit code: that of the first failing campaign, else 0;
130 on Ctrl-C or SIGTERM, which reach the campaign in flight as one SIGINT each (it stops cleanly: --resume
continues both).
"""
from __future__ import annotations

import argparse
import json
import signal
import subprocess
import sys
from pathlib import Path

from rovi_system.experiments.stop_signals import wait_forwarding_interrupts


def _campaign(backend: str, args, extra) -> int:
    """One campaign in a process of its own (so that each backend's RSS, CPU and OMPL seeding are its own)."""
    argv = ["--out", str(args.out / backend), "--seed", str(args.seed), "--backend", backend, "--no-progress",
            *(["--trials", str(args.trials)] if args.trials else []), *(["--quick"] if args.quick else []),
            *(["--resume"] if args.resume else []), *extra]
    print(f"compare_backends: {backend}: pick_and_place {' '.join(argv)}", file=sys.stderr, flush=True)
    process = subprocess.Popen(["rosrun", "rovi_system", "pick_and_place", *argv], start_new_session=True)
    code, interrupted = wait_forwarding_interrupts(process)
    if interrupted:
        raise KeyboardInterrupt(f"the {backend} campaign stopped with code {code}")
    return code


def compare(sim: dict, ros: dict) -> dict:
    """The comparison of two pick_and_place summaries (sim first)."""
    def side(summary, name):
        s = summary["per_scenario"][name] if name else summary["overall"]
        return {"successes": s["successes"], "trials": s["trials"], "success_rate": s["success_rate"],
                "wilson95": s["wilson95"], "xy_error_mean_m": s["xy_error_m_successes"].get("mean"),
                "robot_obstacle_contacts": s["robot_obstacle_contacts"],
                "wall_per_trial_mean_s": s["wall_per_trial_s"].get("mean")}

    rows = {}
    for name in [*sim["per_scenario"], None]:
        a, b = side(sim, name), side(ros, name)
        overlap = a["wilson95"][0] <= b["wilson95"][1] and b["wilson95"][0] <= a["wilson95"][1]
        ratio = (b["wall_per_trial_mean_s"] / a["wall_per_trial_mean_s"]
                 if a["wall_per_trial_mean_s"] and b["wall_per_trial_mean_s"] else None)
        rows[name or "overall"] = {"sim": a, "ros": b, "wilson_intervals_overlap": overlap,
                                   "wall_per_trial_ratio_ros_to_sim": ratio}
    return {"locations": rows, "ros_nodes": ros.get("nodes", {}),
            "load_average": {"sim": sim.get("load_average"), "ros": ros.get("load_average")}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="compare_backends", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="results folder (sim/, ros/, comparison.json)")
    parser.add_argument("--trials", type=int, default=None, help="trials per location (default: the config's 30)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    parser.add_argument("--quick", action="store_true", help="2 trials per location")
    parser.add_argument("--resume", action="store_true", help="continue both campaigns")
    argv = sys.argv[1:] if argv is None else list(argv)
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    args = parser.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)     # SIGTERM stops it as Ctrl-C does
    try:
        for backend in ("sim", "ros"):
            code = _campaign(backend, args, extra)
            if code != 0:
                return code
    except KeyboardInterrupt as stop:
        print(f"\ncompare_backends: interrupted ({stop}); --resume continues in {args.out}", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    summaries = [json.loads((args.out / b / "summary.json").read_text()) for b in ("sim", "ros")]
    result = compare(*summaries)
    (args.out / "comparison.json").write_text(json.dumps(result, indent=2))
    for name, row in result["locations"].items():
        print(f"{name:>16}: sim {row['sim']['successes']}/{row['sim']['trials']}, ros {row['ros']['successes']}/"
              f"{row['ros']['trials']} (Wilson overlap {row['wilson_intervals_overlap']}), wall/trial ratio "
              f"{row['wall_per_trial_ratio_ros_to_sim'] or float('nan'):.2f}")
    print(f"results in {args.out}")
    return 0
