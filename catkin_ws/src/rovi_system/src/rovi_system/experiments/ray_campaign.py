"""Parallel campaigns on Ray, through the shared runner: ``--workers N`` starts a local Ray instance (127.0.0.1, no
dashboard) with N long-lived actors; ``--ray-address ADDR`` (or ``RAY_ADDRESS``) joins an existing cluster instead
(N: ``--workers``, default one actor per CPU of the cluster). Without either flag nothing here runs and ray is not
imported: the campaign runs in one process, as before.

- Each actor (``ray_worker.TrialWorker``) builds the experiment's context once, then runs the trials handed out one
  at a time to whichever actor is free. The driver receives each trial's rows and appends them to trials.csv
  (fsync) in completion order, with the trial index and the columns ``WORKER_COLUMNS``: the Ray node and the pid
  that ran it, and its attempt (1, or more where its worker died). A trial's row depends on (campaign seed,
  scenario, trial index) only, so it is the row the serial campaign and ``--trial K`` make, apart from the timing,
  RSS and worker columns.
- A worker that dies (kill -9, a lost node) has its trial re-queued (``--max-attempts`` in all) and is replaced
  by a new actor; a trial lost that often stays unrecorded and the campaign ends with exit code 1 (``--resume``
  runs it again). ``--resume`` after killing the driver continues with the rows on disk, as a serial campaign.
- The driver ships configuration only (the Experiment by reference, the parsed command line, its working directory
  and ``RUNTIME_ENV``'s thread limits): the workspace must exist, built and sourced, at the same path on every node.
- DIR/ray_workers.json names each actor (node, host, pid, setup time) as it starts, and summary.json gets
  ``parallel``: workers, nodes, the time to start Ray and the actors, each worker's RSS, retries and replacements.
- Ctrl-C / SIGTERM: the driver stops at once, the trials in flight are not recorded, the actors are killed (a local
  instance is shut down), exit 130 (the runner's rule).
"""
from __future__ import annotations

import argparse
import collections
import json
import logging
import os
import signal
import threading
import time
from pathlib import Path
from typing import Deque, Dict, List, Optional, Tuple

from rovi_system.experiments.common import write_text_atomic
from rovi_system.experiments.ray_worker import TrialWorker

WORKER_COLUMNS = ("worker_node", "worker_pid", "attempt")
FLAGS = ("workers", "ray_address", "max_attempts")       # argparse dests that change no row
WORKERS_FILE = "ray_workers.json"
LOCAL_HOST = "127.0.0.1"
OBJECT_STORE_BYTES = 96 * 2 ** 20      # rows are a few kB: the smallest store Ray accepts comfortably
# one core per actor: BLAS and OpenMP pools of N actors would otherwise share the N cores N-fold
RUNTIME_ENV = {"env_vars": {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}}
NODE_ID_CHARS = 12                     # of the hex node id in worker_node
# Ray gives its raylet 30 s to register (not configurable); on a machine loaded past that, one more try
LOCAL_START_ATTEMPTS = 2


class ParallelError(RuntimeError):
    """A parallel campaign could not start (no ray, a worker's setup failed) or lost trials."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("parallel campaigns (Ray; see experiments/ray_campaign.py and the README)")
    group.add_argument("--workers", type=int, default=None, metavar="N",
                       help="run the trials on N long-lived Ray actors (a local Ray instance unless --ray-address)")
    group.add_argument("--ray-address", default=os.environ.get("RAY_ADDRESS") or None, metavar="ADDR",
                       help="join this Ray cluster (host:port of its head; default $RAY_ADDRESS) instead of "
                            "starting one; --workers defaults to the cluster's CPUs")
    group.add_argument("--max-attempts", type=int, default=3, metavar="N",
                       help="runs of a trial whose worker dies before it is given up (default 3)")


def asked(args: argparse.Namespace) -> bool:
    """--workers or --ray-address (or RAY_ADDRESS) is set."""
    return getattr(args, "workers", None) is not None or bool(getattr(args, "ray_address", None))


def requested(args: argparse.Namespace) -> bool:
    """A parallel campaign: asked for, and not a --trial K re-run (that one always runs in this process)."""
    return asked(args) and getattr(args, "trial", None) is None


def check_args(args: argparse.Namespace) -> None:
    """ValueError naming the flag on bad parallel input (before anything starts)."""
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.max_attempts < 1:
        raise ValueError(f"--max-attempts must be >= 1, got {args.max_attempts}")
    import importlib.util
    if importlib.util.find_spec("ray") is None:        # not imported yet: loopback_environment() must come first
        raise ValueError("--workers / --ray-address need ray (pinned in requirements.txt, installed by "
                         "scripts/setup): no module named 'ray'")


def is_loopback_address(address: Optional[str]) -> bool:
    host = str(address or LOCAL_HOST).split("://")[-1].rsplit(":", 1)[0].strip("[]")
    return host in ("127.0.0.1", "localhost", "::1")


def loopback_environment(address: Optional[str]) -> None:
    """Before ray is imported: no usage report leaves the machine, and a local instance (or a cluster reached on
    127.0.0.1) keeps every Ray address on loopback. Ray replaces 127.0.0.1 by the machine's outward address unless
    RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 (its switch for single-machine instances; a firewalled outward address
    then also hangs ray.init). A local instance's actors keep the driver's priority (Ray renices its workers by
    +15 by default, under everything else on a shared machine). The variables reach the Ray processes started
    here; a cluster's nodes keep their own settings."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if is_loopback_address(address):
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    if not address:
        os.environ.setdefault("RAY_worker_niceness", "0")


def worker_args(args: argparse.Namespace) -> argparse.Namespace:
    """The command line an actor resolves: the driver's, with --out absolute and no parallel flags."""
    copy = argparse.Namespace(**vars(args))
    copy.out = Path(args.out).resolve()
    copy.workers, copy.ray_address = None, None
    return copy


def _short(node_id: str) -> str:
    return str(node_id)[:NODE_ID_CHARS]


class Pool:
    """The Ray side of one campaign run: start (or join) Ray, the actors, the hand-out loop, the report."""

    def __init__(self, experiment, args: argparse.Namespace, out: Path):
        self.experiment, self.args, self.out = experiment, args, Path(out)
        self.local = not args.ray_address
        self.actors: List[object] = []
        self.identities: List[dict] = []
        self.retries: List[dict] = []          # {trial key, attempt, worker, error}
        self.lost: List[dict] = []
        self.replacements = 0
        self.timing: Dict[str, float] = {}
        self._ray = None
        self._remote = None

    # --- start --------------------------------------------------------------------------------------------------
    def start(self) -> None:
        t0 = time.perf_counter()
        loopback_environment(self.args.ray_address)
        import ray
        self._ray = ray
        handlers = {signum: signal.getsignal(signum) for signum in (signal.SIGINT, signal.SIGTERM)}
        common = dict(include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING,
                      runtime_env=RUNTIME_ENV, namespace="rovi")
        if self.local:
            for attempt in range(1, LOCAL_START_ATTEMPTS + 1):
                try:
                    ray.init(address="local", num_cpus=self.args.workers, _node_ip_address=LOCAL_HOST,
                             object_store_memory=OBJECT_STORE_BYTES, **common)
                    break
                except Exception as error:     # noqa: BLE001  Ray raises a bare Exception for a slow raylet
                    ray.shutdown()
                    if attempt == LOCAL_START_ATTEMPTS or "timed out during startup" not in str(error):
                        raise ParallelError(f"the local Ray instance did not start: {error}") from error
        else:
            common.pop("include_dashboard")                        # the cluster's head decides that
            ray.init(address=self.args.ray_address, **common)
        if threading.current_thread() is threading.main_thread():  # ray.init puts its own SIGTERM handler in
            for signum, handler in handlers.items():
                signal.signal(signum, handler)
        self.timing["ray_init_s"] = time.perf_counter() - t0
        workers = self.args.workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        self._remote = ray.remote(num_cpus=1, max_restarts=0, max_task_retries=0)(TrialWorker)
        t1 = time.perf_counter()
        self.actors = [self._new_actor() for _ in range(workers)]
        self.identities = [self._identity(actor) for actor in self.actors]
        self.timing["actors_ready_s"] = time.perf_counter() - t1
        self.timing["start_s"] = time.perf_counter() - t0
        self._write_workers()

    def _new_actor(self):
        return self._remote.options(scheduling_strategy="SPREAD").remote(
            self.experiment, worker_args(self.args), os.getcwd())

    def _identity(self, actor) -> dict:
        try:
            return self._ray.get(actor.identity.remote())
        except self._ray.exceptions.RayError as error:
            raise ParallelError(f"a worker's setup failed: {error}") from error

    def _write_workers(self) -> None:
        data = {"local": self.local, "address": self.args.ray_address or LOCAL_HOST, "timing": self.timing,
                "workers": self.identities, "replacements": self.replacements}
        write_text_atomic(self.out / WORKERS_FILE, json.dumps(data, indent=2, default=str) + "\n")

    def _replace(self, slot: int) -> None:
        self._ray.kill(self.actors[slot], no_restart=True)
        self.replacements += 1
        self.actors[slot] = self._new_actor()
        self.identities[slot] = {"node": "", "pid": None, "replacing": self.identities[slot]}

    # --- the hand-out loop ----------------------------------------------------------------------------------
    def run(self, todo: List[dict], append, bar, label) -> None:
        """Run ``todo`` on the actors; ``append(rows)`` records one trial's rows (decorated with
        ``WORKER_COLUMNS``), ``bar.update(ok, text)`` counts it. Raises ParallelError if trials were lost."""
        ray = self._ray
        queue: Deque[Tuple[dict, int]] = collections.deque((key, 1) for key in todo)
        in_flight: Dict[object, Tuple[int, dict, int]] = {}
        idle = list(range(len(self.actors)))
        lost_errors = (ray.exceptions.RayActorError, ray.exceptions.WorkerCrashedError,
                       ray.exceptions.NodeDiedError, ray.exceptions.ObjectLostError)
        while queue or in_flight:
            while queue and idle:
                slot = idle.pop(0)
                key, attempt = queue.popleft()
                in_flight[self.actors[slot].run.remote(key)] = (slot, key, attempt)
            ready, _ = ray.wait(list(in_flight), num_returns=1, timeout=1.0)
            for ref in ready:
                slot, key, attempt = in_flight.pop(ref)
                try:
                    result = ray.get(ref)
                except lost_errors as error:
                    self._lost_worker(slot, key, attempt, error, queue)
                    idle.append(slot)
                    continue
                except ray.exceptions.RayTaskError as error:   # the trial raised: as in the serial loop
                    raise error.as_instanceof_cause()
                idle.append(slot)
                self._note_worker(slot, result)
                rows = [dict(row, worker_node=_short(result["node"]), worker_pid=str(result["pid"]),
                             attempt=str(attempt)) for row in result["rows"]]
                append(rows)
                bar.update(all(_ok(r) for r in rows),
                           f"{label(key)} w{slot}" + (f" attempt {attempt}" if attempt > 1 else ""))
        if self.lost:
            trials = ", ".join(label(item["key"]) for item in self.lost)
            raise ParallelError(f"{len(self.lost)} trial(s) lost after {self.args.max_attempts} attempts each "
                                f"(their workers died): {trials}; --resume runs them again")

    def _note_worker(self, slot: int, result: dict) -> None:
        if self.identities[slot].get("pid") != result["pid"]:     # a replacement's first trial
            self.identities[slot] = dict(self._ray.get(self.actors[slot].identity.remote()),
                                         replaced=self.identities[slot].get("replacing"))
            self._write_workers()

    def _lost_worker(self, slot: int, key: dict, attempt: int, error: BaseException, queue) -> None:
        record = {"key": key, "attempt": attempt, "worker": self.identities[slot].get("pid"),
                  "error": type(error).__name__}
        if attempt < self.args.max_attempts:
            self.retries.append(record)
            queue.appendleft((key, attempt + 1))
        else:
            self.lost.append(record)
        if self.replacements >= len(self.actors) * self.args.max_attempts:
            raise ParallelError(f"{self.replacements} workers died (the last running {key}: "
                                f"{type(error).__name__}); giving up") from error
        self._replace(slot)
        self._write_workers()

    # --- the end ------------------------------------------------------------------------------------------------
    def finish(self, rows: List[dict]) -> dict:
        """The experiment's finish fields, from one actor's context."""
        if self.experiment.finish is None:
            return {}
        error = None
        for actor in self.actors:                  # the first that answers (one may have died since its trial)
            try:
                return self._ray.get(actor.finish.remote(rows, str(self.out.resolve())))
            except (self._ray.exceptions.RayActorError, self._ray.exceptions.WorkerCrashedError) as lost:
                error = lost
        raise ParallelError(f"no worker left to finish the summary: {error}")

    def report(self) -> dict:
        """summary.json's ``parallel``: where the trials ran and what it cost."""
        ray = self._ray
        final = []
        for actor, identity in zip(self.actors, self.identities):
            try:
                final.append(ray.get(actor.identity.remote(), timeout=30))
            except ray.exceptions.RayError:
                final.append(dict(identity, rss_mb=None, alive=False))
        self.identities = final
        self._write_workers()
        rss = [w["rss_mb"] for w in final if w.get("rss_mb") is not None]
        return {"backend": "ray", "local": self.local, "address": self.args.ray_address or LOCAL_HOST,
                "workers": len(final), "nodes": sorted({_short(w["node"]) for w in final}), **self.timing,
                "worker_rss_mb": rss, "worker_rss_mb_max": max(rss) if rss else None,
                "worker_setup_s": [w.get("setup_s") for w in final], "retries": self.retries,
                "replacements": self.replacements, "lost": self.lost}

    def close(self) -> None:
        """Kill the actors (no waiting) and leave Ray (a local instance stops)."""
        ray = self._ray
        if ray is None:
            return
        for actor in self.actors:
            try:
                ray.kill(actor, no_restart=True)
            except Exception:          # noqa: BLE001  already gone
                pass
        self.actors = []
        ray.shutdown()
        self._ray = None


def _ok(row: dict) -> bool:
    return str(row.get("success", "1")) in ("1", "True", "true")
