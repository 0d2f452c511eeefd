"""planning_sampling on the experiment runner: the flags, --quick, the trial keys in their run order."""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import List

from rovi_system.experiments.runner import read_rows

QUICK_PLANNER = "RRTConnect"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--iterations", type=int, default=None, help="queries per case (default: config, 50)")
    parser.add_argument("--planners", nargs="+", default=None, help="planner names (default: config, PRM SBL)")
    parser.add_argument("--execute", type=int, default=None, metavar="N",
                        help="run the first N queries of every (planner, mode, location) in bullet_sim at both "
                             "acceleration limits and record tracking error, effort ratio and contacts (default: "
                             "config execute_per_case, 10; 0 = off)")
    parser.add_argument("--no-execute", action="store_true", help="same as --execute 0")
    parser.add_argument("--summarize-only", action="store_true",
                        help="recompute summary.json and plots from an existing OUT/trials.csv (e.g. a stopped run); "
                             "runs no query")


def configure(config, args):
    """The flags over the YAML; --quick: one planner (RRTConnect), one query per location, one of them executed."""
    if args.quick:
        config = dataclasses.replace(config, iterations=1, planners=[QUICK_PLANNER],
                                     execute_per_case=min(config.execute_per_case, 1))
    if args.iterations is not None:
        config = dataclasses.replace(config, iterations=args.iterations)
    if args.planners is not None:
        config = dataclasses.replace(config, planners=list(args.planners))
    if args.execute is not None or args.no_execute:
        config = dataclasses.replace(config, execute_per_case=0 if args.no_execute else args.execute)
    if args.summarize_only:
        if not (Path(args.out) / "trials.csv").is_file():
            raise ValueError(f"--summarize-only: {Path(args.out) / 'trials.csv'} does not exist")
        args.resume = True                     # the recorded trials are kept; plan() lists only those
    return config


def plan(config, args) -> List[dict]:
    """Per location, planner, roadmap mode: `iterations` queries (the case order the roadmaps depend on; --trial K
    and --resume start from a cleared roadmap and a fresh planner seed). --summarize-only: the keys of the recorded
    rows, so that nothing runs."""
    if getattr(args, "summarize_only", False):
        return [{"trial": int(row["trial"]), "location": int(row["location"]), "planner": row["planner"],
                 "reuse": row["reuse"] == "True", "iteration": int(row["iteration"])}
                for row in read_rows(Path(args.out) / "trials.csv")]
    keys = []
    for location in range(len(config.pick_locations_m)):
        for name in config.planners:
            for reuse in config.reuse_modes(name):
                keys += [{"location": location, "planner": name, "reuse": reuse, "iteration": iteration}
                         for iteration in range(config.iterations)]
    return [dict(key, trial=trial) for trial, key in enumerate(keys)]
