"""soak: a long pick-and-place campaign in one process, watched from outside for crashes and resource growth.

    rosrun rovi_system soak --out DIR [--trials-per-location 100] [--seed 0] [-- EXTRA pick_and_place ARGS]

It runs ``pick_and_place --out DIR/campaign --trials N`` (the three report locations, in-process backend, so
3 N trials in one process) as a child in its own session, and samples the child from /proc every poll period:
resident memory, threads and open file descriptors. Of the samples taken while trial K runs (K - 1 rows
recorded), the last is kept: it is the process in mid-trial, never in its set-up or its teardown. It writes

- DIR/samples.csv: one row per trial (``trial``, ``wall_s``, ``rss_mb``, ``threads``, ``open_fds``, sampled
  during that trial);
- DIR/soak.json: the child's exit code, crashes (1 if it ended with a non-zero code or a signal), the planned
  trials that never got a row, the success rate, RSS at chosen trials (10, 100, 300 by default: the campaign's own
  ``rss_mb`` column, measured as each trial ends, and the outside sample during that trial) and its growth,
  threads and file descriptors during the first and the last trial and their maxima, the load average and the
  software version.

The child is sampled from outside, so the measurement costs it nothing. Ctrl-C (or SIGTERM) stops the child's
whole process group and exits 130; soak.json is not written for a stopped run. Exit 0 when the campaign ended
with code 0 and every trial has its row, 1 otherwise, 2 on bad input.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import List, Optional

from rovi_system.experiments.common import software_version
from rovi_system.proc_stats import process_stats

SAMPLE_FIELDS = ("trial", "wall_s", "rss_mb", "threads", "open_fds")
LOCATIONS = 3       # the experiment config's default scenarios: the report's three pick locations


def process_sample(pid: int) -> Optional[dict]:
    """RSS [MiB], threads and open file descriptors of ``pid``; None once it has exited (a zombie included)."""
    stats = process_stats(pid)
    return None if stats is None else {k: stats[k] for k in ("rss_mb", "threads", "open_fds")}


def count_rows(path: Path) -> int:
    """Complete data rows of a trials.csv (a torn last line is not counted)."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return 0
    return max(text.count("\n") - 1, 0)


def _stop_group(child: subprocess.Popen) -> None:
    for sig, wait_s in ((signal.SIGINT, 30.0), (signal.SIGKILL, 10.0)):
        try:
            os.killpg(child.pid, sig)
        except ProcessLookupError:
            return
        try:
            child.wait(timeout=wait_s)
            return
        except subprocess.TimeoutExpired:
            continue


def watch(child: subprocess.Popen, trials_csv: Path, poll_s: float = 0.2) -> List[dict]:
    """Per trial (1-based), the last sample of ``child`` taken while that trial ran; until the child exits."""
    t0 = time.perf_counter()
    during = {}
    while child.poll() is None:
        rows = count_rows(trials_csv)
        sample = process_sample(child.pid)
        if sample is not None:
            during[rows + 1] = {"trial": rows + 1, "wall_s": round(time.perf_counter() - t0, 3), **sample}
        time.sleep(poll_s)
    recorded = count_rows(trials_csv)
    return [during[k] for k in sorted(during) if k <= recorded]      # not the teardown after the last row


def at_trial(samples: List[dict], trial: int) -> Optional[dict]:
    """The sample taken during ``trial`` (None if the run never got there)."""
    return next((s for s in samples if s["trial"] == trial), None)


def _number(value: str) -> Optional[float]:
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def summarize(samples: List[dict], trials_csv: Path, planned: int, exit_code: int, checkpoints) -> dict:
    with trials_csv.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    successes = sum(r.get("success") in ("1", "True", "true") for r in rows)
    first, last = (samples[0], samples[-1]) if samples else ({}, {})
    rss_end = {str(n): _number(rows[n - 1].get("rss_mb")) if n <= len(rows) else None for n in checkpoints}
    rss_during = {str(n): (at_trial(samples, n) or {}).get("rss_mb") for n in checkpoints}
    base, end = rss_end[str(checkpoints[0])], rss_end[str(checkpoints[-1])]
    keys = ("trial", "rss_mb", "threads", "open_fds")
    return {
        "exit_code": exit_code, "planned_trials": planned, "recorded_trials": len(rows),
        "crashes": int(exit_code != 0), "missing_trials": max(planned - len(rows), 0),
        "successes": successes, "success_rate": successes / len(rows) if rows else None,
        "rss_mb_at_trial_end": rss_end, "rss_mb_during_trial": rss_during,
        "rss_growth": (end - base) / base if base and end else None,
        "first_trial": {k: first.get(k) for k in keys}, "last_trial": {k: last.get(k) for k in keys},
        "threads_max": max((s["threads"] for s in samples), default=None),
        "open_fds_max": max((s["open_fds"] for s in samples), default=None),
    }


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="soak", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="output folder (must not hold a soak yet)")
    parser.add_argument("--trials-per-location", type=int, default=100,
                        help="trials per report location (default 100: 300 trials in one process)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    parser.add_argument("--checkpoints", type=str, default="10,100,300",
                        help="trial counts at which RSS is reported (default 10,100,300)")
    parser.add_argument("extra", nargs="*", help="after --: more pick_and_place arguments")
    args = parser.parse_args(argv)
    try:
        args.checkpoints = sorted({int(v) for v in args.checkpoints.split(",") if v.strip()})
    except ValueError:
        parser.error(f"--checkpoints must be comma-separated integers, got {args.checkpoints!r}")
    if args.trials_per_location < 1 or not args.checkpoints or args.checkpoints[0] < 1:
        parser.error("--trials-per-location and every checkpoint must be >= 1")
    if (args.out / "soak.json").exists() or (args.out / "campaign").exists():
        parser.error(f"{args.out} already holds a soak: choose another --out")
    return args


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    campaign = args.out / "campaign"
    from rovi_system.pipeline.config import package_dir
    command = [sys.executable, str(package_dir() / "scripts" / "pick_and_place"), "--out", str(campaign),
               "--trials", str(args.trials_per_location), "--seed", str(args.seed), "--no-plots", "--quiet",
               *args.extra]
    args.out.mkdir(parents=True, exist_ok=True)
    load_start = list(os.getloadavg())
    child = subprocess.Popen(command, start_new_session=True)
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        samples = watch(child, campaign / "trials.csv")
    except KeyboardInterrupt:
        _stop_group(child)
        print(f"\nsoak: interrupted; the campaign's rows are in {campaign / 'trials.csv'}", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    with (args.out / "samples.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, SAMPLE_FIELDS)
        writer.writeheader()
        writer.writerows(samples)
    planned = LOCATIONS * args.trials_per_location
    summary = {"command": command, "seed": args.seed, "software_version": software_version(),
               "load_average": {"start": load_start, "end": list(os.getloadavg())},
               **summarize(samples, campaign / "trials.csv", planned, child.returncode, args.checkpoints)}
    (args.out / "soak.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps({k: summary[k] for k in ("exit_code", "crashes", "success_rate", "rss_mb_at_trial_end",
                                              "rss_growth", "first_trial", "last_trial")}, indent=2))
    return 0 if child.returncode == 0 and summary["recorded_trials"] == planned else 1
