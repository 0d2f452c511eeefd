"""One long-lived actor of a parallel campaign (``ray_campaign``): it builds the experiment's context once (workcell,
estimator templates, planner), then runs the trials the driver hands it, one at a time, and returns their rows.

What it gets is configuration only: the ``Experiment`` (pickled by reference: its functions are importable names of
the workspace, which must exist on every node), the parsed command line (paths made absolute) and the driver's
working directory. It resolves the config itself, as the driver did (``runner._prepare``), so a trial's row depends
on (campaign seed, scenario, trial index) only, never on the worker (the experiments make each trial start from the
same state: see pipeline/sim_workcell.py and ur5_planner's seed_plans).

No ray import here: ``ray_campaign`` wraps the class with ``ray.remote``, and the class runs in-process as well.
"""
from __future__ import annotations

import argparse
import os
import socket
import time
from pathlib import Path
from typing import List

from rovi_system.proc_stats import process_stats


class TrialWorker:
    """The experiment's context in this process, and the trials run in it."""

    def __init__(self, experiment, args: argparse.Namespace, cwd: str, node_id: str = ""):
        from rovi_system.experiments import runner
        t0 = time.perf_counter()
        if cwd and Path(cwd).is_dir():         # relative paths of the command line mean what they meant there
            os.chdir(cwd)
        self.experiment = experiment
        self.args = args
        self.config, _, _ = runner._prepare(experiment, args)
        self.context = experiment.setup(self.config, args, Path(args.out))
        self.node_id = node_id or _ray_node_id()
        self.setup_s = time.perf_counter() - t0
        self.trials_run = 0

    def identity(self) -> dict:
        """Where this worker runs, how long its setup took and its memory now."""
        stats = process_stats() or {}
        return {"node": self.node_id, "host": socket.gethostname(), "pid": os.getpid(), "setup_s": self.setup_s,
                "rss_mb": stats.get("rss_mb"), "trials_run": self.trials_run}

    def run(self, key: dict) -> dict:
        """Trial ``key``: {"rows": what the experiment's trial function returns, as a list, "node", "pid"}."""
        produced = self.experiment.trial(self.context, self.config, key)
        self.trials_run += 1
        rows = [produced] if isinstance(produced, dict) else list(produced)
        return {"rows": rows, "node": self.node_id, "pid": os.getpid()}

    def finish(self, rows: List[dict], out_dir: str) -> dict:
        """The experiment's ``finish`` fields (they may read the context, which lives here)."""
        if self.experiment.finish is None:
            return {}
        return self.experiment.finish(self.context, self.config, rows, Path(out_dir)) or {}

    def close(self) -> None:
        close = getattr(self.context, "close", None)
        if callable(close):
            close()


def _ray_node_id() -> str:
    try:
        import ray
        return ray.get_runtime_context().get_node_id()
    except Exception:                  # noqa: BLE001  not in a Ray worker: this host
        return socket.gethostname()
