"""record_cost: what ``record:=true`` costs. Runs ``pick_and_place.launch real_time_factor:=0 trials:=1`` as
pairs, plain then recorded (each pair one after the other, so both see about the same load), and prints each run's
wall time (the trial's, from the orchestrator's first to its last phase event as it logs them; and the whole
launch's, from start to the orchestrator's exit), the bag's size and the load average.

    rosrun rovi_system record_cost [--pairs 3] [--out DIR] [launch args, e.g. record_image_rate_hz:=1.0]

Figures only (wall clock, on whatever machine): the tests never time anything. Exit code 2 for bad arguments, 1
if a launch failed.
"""
from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


# the orchestrator's phase-event log lines: "[INFO] [<wall s>, <sim s>]: trial <k> <phase>: <event> ..."
EVENT_LINE = re.compile(r"\[INFO\] \[([0-9.]+), [0-9.]+\]: trial [0-9]+ [a-z_]+: ")
# the orchestrator's last line when its trials ran (rovi_system.pipeline.orchestrator.run)
TRIALS_DONE = re.compile(r"pick_and_place: [0-9]+ of [0-9]+ trial\(s\) succeeded")


def trial_wall_s(log_text: str) -> float:
    """Wall seconds from the first to the last phase event in a launch's log (NaN if none)."""
    stamps = [float(t) for t in EVENT_LINE.findall(log_text)]
    return stamps[-1] - stamps[0] if stamps else float("nan")


def run_launch(launch_args, log_path: Path) -> tuple:
    """(trial wall s, launch wall s) of one ``roslaunch rovi_system pick_and_place.launch`` run (a RuntimeError if
    it fails)."""
    command = ["roslaunch", "rovi_system", "pick_and_place.launch", "real_time_factor:=0", "trials:=1", *launch_args]
    t0 = time.perf_counter()
    with log_path.open("w") as log:
        code = subprocess.call(command, stdout=log, stderr=subprocess.STDOUT)
    text = log_path.read_text()
    if code != 0 or not TRIALS_DONE.search(text):      # an interrupted launch exits 0 too
        raise RuntimeError(f"{' '.join(command)} exited {code} without its trial's end (log {log_path})")
    return trial_wall_s(text), time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="record_cost", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pairs", type=int, default=3, help="plain/recorded pairs (default 3)")
    parser.add_argument("--out", type=Path, default=None, help="folder for the bags and logs (default: a temp dir)")
    parser.add_argument("launch_args", nargs="*", help="more pick_and_place.launch arguments (name:=value)")
    args = parser.parse_args(argv)
    if args.pairs < 1 or any(":=" not in a for a in args.launch_args):
        print("record_cost: --pairs must be >= 1 and launch arguments name:=value", file=sys.stderr)
        return 2
    # absolute: rosbag record runs in ROS_HOME, where a relative bag path would land
    out = (args.out or Path(tempfile.mkdtemp(prefix="record_cost_"))).resolve()
    out.mkdir(parents=True, exist_ok=True)
    rows, lines = [], []
    try:
        for k in range(args.pairs):
            load = os.getloadavg()[0]
            plain_s = run_launch(args.launch_args, out / f"plain_{k}.log")
            bag = out / f"trial_{k}.bag"
            recorded_s = run_launch([*args.launch_args, "record:=true", f"bag:={bag}"], out / f"record_{k}.log")
            rows.append((plain_s[0], recorded_s[0], bag.stat().st_size / 1e6, load, os.getloadavg()[0]))
            lines.append(f"pair {k}: trial plain {plain_s[0]:5.1f} s, record:=true {recorded_s[0]:5.1f} s "
                         f"(x{recorded_s[0] / plain_s[0]:.2f}); launch {plain_s[1]:5.1f} s, {recorded_s[1]:5.1f} s "
                         f"(x{recorded_s[1] / plain_s[1]:.2f}); bag {rows[-1][2]:.2f} MB; load {load:.2f} -> "
                         f"{rows[-1][4]:.2f}")
            print(lines[-1], flush=True)
    except RuntimeError as error:
        print(f"record_cost: {error}", file=sys.stderr)
        return 1
    plain, recorded = [r[0] for r in rows], [r[1] for r in rows]
    lines.append(f"median trial: plain {statistics.median(plain):.1f} s, record:=true {statistics.median(recorded):.1f} "
                 f"s (x{statistics.median(recorded) / statistics.median(plain):.2f}); bags "
                 f"{min(r[2] for r in rows):.2f}-{max(r[2] for r in rows):.2f} MB; load {min(r[3] for r in rows):.2f}-"
                 f"{max(r[4] for r in rows):.2f}; bags and logs in {out}")
    print(lines[-1])
    (out / "summary.txt").write_text("\n".join(lines) + "\n")   # the figures beside their bags and logs
    return 0
