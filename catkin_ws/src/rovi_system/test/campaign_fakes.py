#!/usr/bin/env python3
"""A cheap experiment on the runner for the campaign tests, and the helpers to run a campaign as a child process.

As a script: ``campaign_fakes.py --out DIR [--trials-n N] [--hang-from K] [--hang-close]`` runs N trials that each
print "[trial K] start" on stderr; trials from K on wait until a signal stops them; --hang-close makes the
workcell's close() never return. Those two knobs are test controls, not campaign settings (manifest_ignore).
"""
import argparse
import dataclasses
import hashlib
import os
import subprocess
import sys
import time
from pathlib import Path

from ros_utils.testing import stop_process_tree
from rovi_system.experiments import runner

HERE = Path(__file__).resolve()


@dataclasses.dataclass
class FakeConfig:
    trials: int = 3

    def validate(self):
        if self.trials < 1:
            raise ValueError(f"trials must be >= 1, got {self.trials}")


class Context:
    def __init__(self, args):
        self.args = args

    def close(self):
        print("[close] start", file=sys.stderr, flush=True)
        while self.args.hang_close:                # a workcell whose close never returns
            time.sleep(0.1)


def _add_arguments(parser):
    parser.add_argument("--trials-n", type=int, default=None, help="trials in the plan")
    parser.add_argument("--hang-from", type=int, default=-1, help="trials from this one on wait for a signal")
    parser.add_argument("--hang-close", action="store_true", help="close() never returns")


def _configure(config, args):
    if args.trials_n is not None:
        config.trials = args.trials_n
    return config


def _trial(context, config, key):
    print(f"[trial {key['trial']}] start", file=sys.stderr, flush=True)
    while 0 <= context.args.hang_from <= key["trial"]:
        time.sleep(0.05)
    return {"trial": key["trial"], "success": 1, "value": 0.5 * key["trial"]}


EXPERIMENT = runner.Experiment(
    name="fake_campaign", description=__doc__, config_type=FakeConfig, config_path=None,
    fieldnames=["trial", "success", "value"], plan=lambda config, args: [{"trial": k} for k in range(config.trials)],
    setup=lambda config, args, out: Context(args), trial=_trial,
    summarize=lambda config, rows, meta: {"n": len(rows)}, add_arguments=_add_arguments, configure=_configure,
    manifest_ignore=("hang_from", "hang_close"))


# --- helpers for the tests ---------------------------------------------------------------------------------------
def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class Child:
    """A command in a session of its own, stderr to a file; ``stop()`` ends its whole process tree."""

    def __init__(self, command, stderr_path: Path):
        self.stderr_path = Path(stderr_path)
        self._stderr = self.stderr_path.open("wb")
        self.process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=self._stderr,
                                        start_new_session=True)

    def stderr(self) -> str:
        return self.stderr_path.read_text(errors="replace")

    def wait_for(self, condition, timeout_s: float = 300.0, what: str = "a condition") -> None:
        """Poll ``condition()`` until true; fail (with the child's stderr) if the child ends or time runs out."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if self.process.poll() is not None:
                raise AssertionError(f"the child exited ({self.process.returncode}) before {what}:\n{self.stderr()}")
            if time.monotonic() > deadline:
                raise AssertionError(f"no {what} within {timeout_s} s:\n{self.stderr()}")
            time.sleep(0.05)

    def signal(self, signum) -> None:
        self.process.send_signal(signum)          # the child only, as a terminal's Ctrl-C reaches the campaign

    def wait(self, timeout_s: float = 300.0) -> int:
        return self.process.wait(timeout=timeout_s)

    def stop(self) -> None:
        """End the child and every process below it, in any session (ros_utils.testing.stop_process_tree)."""
        try:
            stop_process_tree(self.process)
        finally:
            self._stderr.close()


def descendants(pid: int) -> set:
    """Every living process below ``pid`` (children in sessions of their own included), from /proc."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            parents[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, todo = set(), [pid]
    while todo:
        parent = todo.pop()
        for child, ppid in parents.items():
            if ppid == parent and child not in found:
                found.add(child)
                todo.append(child)
    return found


def alive(pids) -> set:
    """Those of ``pids`` that still run (zombies count as gone)."""
    living = set()
    for pid in pids:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            living.add(pid)
    return living


def fake_command(*argv) -> list:
    return [sys.executable, str(HERE), *map(str, argv)]


if __name__ == "__main__":
    sys.exit(runner.main(EXPERIMENT))
