"""ray_benchmark: the issue-17 benchmark, serial against ``--workers N`` in one run, on the same machine and seed.

    rosrun rovi_system ray_benchmark --out results/issue17/benchmark [--trials 30] [--workers 2] [--seed 0]

Runs the pick-and-place campaign (the config's three locations x --trials) twice, one after the other: in one
process, then on N Ray actors of a local instance; each is the command a user types (``pick_and_place --out
DIR/serial`` and ``DIR/workers_N``). Then it checks that the two campaigns' rows are equal apart from the timing,
RSS and worker columns, and writes DIR/benchmark.json and DIR/benchmark.md: each campaign's wall time, the
speed-up (whole campaign, Ray's start included, and the trials alone), the time to start Ray and the actors, RSS
per worker against the serial process's, the load average at each start and end, and an extrapolation of the
measured costs to ``--extrapolate-trials`` trials on ``--extrapolate-cores`` cores (one actor per core, each
trial as long as here with N actors on N cores, the actors started in parallel as here). No figure is typed in:
every number comes from the two runs' summary.json and trials.csv.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import List, Optional

from rovi_system.experiments.common import finite_or_none, software_version, write_text_atomic

#: columns that measure the process or the worker, not the trial's outcome
PROCESS_COLUMNS = ("wall_s", "planning_wall_s", "rss_mb", "open_fds", "threads", "worker_node", "worker_pid",
                   "attempt")


def is_process_column(name: str) -> bool:
    return name in PROCESS_COLUMNS or (name.startswith("t_") and name.endswith("_s"))


def _rows(path: Path) -> List[dict]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def _campaign(out: Path, seed: int, trials: int, workers: Optional[int]) -> dict:
    from rovi_system.pipeline.config import package_dir
    command = [sys.executable, str(package_dir() / "scripts" / "pick_and_place"), "--out", str(out),
               "--seed", str(seed), "--trials", str(trials), "--no-plots", "--quiet"]
    if workers:
        command += ["--workers", str(workers)]
    env = dict(os.environ)
    env.pop("RAY_ADDRESS", None)            # a local instance, whatever the shell has
    load = list(os.getloadavg())
    t0 = time.perf_counter()
    done = subprocess.run(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} exited {done.returncode}: {done.stderr[-2000:]}")
    summary = json.loads((out / "summary.json").read_text())
    return {"command": command, "process_wall_s": wall, "load_before": load, "load_after": list(os.getloadavg()),
            "summary": summary, "rows": _rows(out / "trials.csv")}


def _mean(values) -> float:
    values = [float(v) for v in values if v not in ("", None)]
    return sum(values) / len(values) if values else math.nan


def compare(serial: List[dict], parallel: List[dict]) -> dict:
    """How many trials have equal rows apart from the process columns; the first differences."""
    index = {(r["scenario"], r["trial"]): r for r in serial}
    differing = []
    for row in parallel:
        ref = index.get((row["scenario"], row["trial"]))
        fields = [f for f in row if not is_process_column(f) and (ref is None or ref.get(f) != row[f])]
        if fields:
            differing.append({"scenario": row["scenario"], "trial": row["trial"], "fields": fields[:8]})
    return {"trials": len(parallel), "equal": len(parallel) - len(differing), "differing": differing[:10],
            "same_trials": sorted(index) == sorted((r["scenario"], r["trial"]) for r in parallel)}


def analyse(serial: dict, parallel: dict, workers: int, trials_target: int, cores: int) -> dict:
    s_sum, p_sum = serial["summary"], parallel["summary"]
    report = p_sum["parallel"]
    n = len(serial["rows"])
    s_wall, p_wall = s_sum["wall_s"], p_sum["wall_s"]
    start_s = report["start_s"]
    trial_wall_serial = _mean(r["wall_s"] for r in serial["rows"])
    trial_wall_parallel = _mean(r["wall_s"] for r in parallel["rows"])
    # the serial process's time to its first trial: what the campaign spent besides its trials
    s_overhead = s_wall - sum(float(r["wall_s"]) for r in serial["rows"])
    rounds = math.ceil(trials_target / cores)
    return {
        "trials": n, "workers": workers,
        "serial_wall_s": s_wall, "parallel_wall_s": p_wall,
        "speedup_campaign": s_wall / p_wall,
        "speedup_trials": (s_wall - s_overhead) / (p_wall - start_s),
        "serial_trials_per_min": 60.0 * n / s_wall, "parallel_trials_per_min": 60.0 * n / p_wall,
        "trial_wall_mean_s": {"serial": trial_wall_serial, "parallel": trial_wall_parallel},
        "serial_setup_s": s_overhead,
        "ray_init_s": report["ray_init_s"], "actors_ready_s": report["actors_ready_s"], "ray_start_s": start_s,
        "worker_setup_s": report["worker_setup_s"],
        "rss_mb": {"serial_process_max": max(float(r["rss_mb"]) for r in serial["rows"]),
                   "per_worker_at_end": report["worker_rss_mb"],
                   "per_worker_max_in_rows": max(float(r["rss_mb"]) for r in parallel["rows"])},
        "load_average": {"serial": [serial["load_before"], serial["load_after"]],
                         "parallel": [parallel["load_before"], parallel["load_after"]]},
        "extrapolation": {
            "trials": trials_target, "cores": cores, "actors": cores,
            "assumes": "one actor per core; each trial as long as here with the actors on their own cores "
                       "(the parallel run's mean trial wall); the actors start in parallel as here (this run's "
                       "Ray start); the driver's per-row work (append, fsync) is not the bottleneck",
            "rounds": rounds,
            "wall_s": start_s + rounds * trial_wall_parallel,
            "wall_h": (start_s + rounds * trial_wall_parallel) / 3600.0,
            "serial_wall_h": (s_overhead + trials_target * trial_wall_serial) / 3600.0,
        },
    }


def markdown(result: dict) -> str:
    a = result["analysis"]
    x = a["extrapolation"]
    rss = a["rss_mb"]
    la = a["load_average"]
    eq = result["rows_equal"]
    lines = [
        f"# issue 17 benchmark: {a['trials']} pick-and-place trials, serial vs --workers {a['workers']}",
        "",
        f"software {result['software_version']}, seed {result['seed']}, {os.cpu_count()} CPUs, written "
        f"{result['written_utc']}",
        "",
        "| | serial | --workers %d |" % a["workers"],
        "| --- | --- | --- |",
        f"| campaign wall [s] | {a['serial_wall_s']:.1f} | {a['parallel_wall_s']:.1f} |",
        f"| trials per minute | {a['serial_trials_per_min']:.1f} | {a['parallel_trials_per_min']:.1f} |",
        f"| mean trial wall [s] | {a['trial_wall_mean_s']['serial']:.2f} | {a['trial_wall_mean_s']['parallel']:.2f} |",
        f"| start (setup; Ray + actors) [s] | {a['serial_setup_s']:.1f} | {a['ray_start_s']:.1f} "
        f"(ray.init {a['ray_init_s']:.1f}, actors ready {a['actors_ready_s']:.1f}) |",
        f"| RSS [MB] | {rss['serial_process_max']:.0f} (process max) | "
        f"{', '.join(f'{v:.0f}' for v in rss['per_worker_at_end'])} (each worker at the end) |",
        f"| load average 1/5/15 min, start -> end | {_load(la['serial'])} | {_load(la['parallel'])} |",
        "",
        f"speed-up: {a['speedup_campaign']:.2f}x for the whole campaign (Ray's start included), "
        f"{a['speedup_trials']:.2f}x for the trials alone.",
        f"rows equal apart from timing, RSS and worker columns: {eq['equal']}/{eq['trials']}.",
        "",
        f"extrapolation to {x['trials']} trials on {x['cores']} cores ({x['assumes']}): {x['rounds']} rounds, "
        f"about {x['wall_h']:.2f} h (serial on one core: {x['serial_wall_h']:.1f} h).",
        "",
    ]
    return "\n".join(lines)


def _load(pair) -> str:
    return " -> ".join("/".join(f"{v:.1f}" for v in load) for load in pair)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="ray_benchmark", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="folder for serial/, workers_N/ and benchmark.*")
    parser.add_argument("--trials", type=int, default=30, help="trials per location (default 30: 3 x 30)")
    parser.add_argument("--workers", type=int, default=2, help="actors of the parallel run (default 2)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed of both runs (default 0)")
    parser.add_argument("--extrapolate-trials", type=int, default=10000)
    parser.add_argument("--extrapolate-cores", type=int, default=64)
    args = parser.parse_args(argv)
    for name in ("trials", "workers", "extrapolate_trials", "extrapolate_cores"):
        if getattr(args, name) < 1:
            print(f"ray_benchmark: error: --{name.replace('_', '-')} must be >= 1", file=sys.stderr)
            return 2
    out = Path(args.out)
    for sub in ("serial", f"workers_{args.workers}"):
        if (out / sub / "trials.csv").exists():
            print(f"ray_benchmark: error: {out / sub} holds a campaign: choose another --out", file=sys.stderr)
            return 2
    out.mkdir(parents=True, exist_ok=True)
    print(f"serial campaign -> {out / 'serial'}", file=sys.stderr)
    serial = _campaign(out / "serial", args.seed, args.trials, None)
    print(f"--workers {args.workers} campaign -> {out / f'workers_{args.workers}'}", file=sys.stderr)
    parallel = _campaign(out / f"workers_{args.workers}", args.seed, args.trials, args.workers)
    result = {"software_version": software_version(), "seed": args.seed, "argv": list(sys.argv),
              "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
              "commands": {"serial": serial["command"], "parallel": parallel["command"]},
              "rows_equal": compare(serial["rows"], parallel["rows"]),
              "analysis": analyse(serial, parallel, args.workers, args.extrapolate_trials, args.extrapolate_cores)}
    write_text_atomic(out / "benchmark.json", json.dumps(finite_or_none(result), indent=2) + "\n")
    text = markdown(result)
    write_text_atomic(out / "benchmark.md", text)
    print(text)
    return 0
