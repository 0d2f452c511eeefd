"""Shared by tests/test_ray_*.py: run pick_and_place as a child process (its own session, its process tree ended
on teardown) and compare trials.csv rows apart from the columns that measure the process or the worker."""
from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path
from typing import Dict, List, Tuple

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "catkin_ws" / "src" / "rovi_system"
PICK_AND_PLACE = PACKAGE / "scripts" / "pick_and_place"
sys.path.insert(0, str(PACKAGE / "test"))      # campaign_fakes.Child: a child in its own session
import campaign_fakes  # noqa: E402  pylint: disable=wrong-import-position

Child = campaign_fakes.Child
#: what a row measures about the process that made it (wall times, memory, descriptors, threads) or where it ran
PROCESS_COLUMNS = ("wall_s", "planning_wall_s", "rss_mb", "open_fds", "threads", "worker_node", "worker_pid",
                   "attempt")
#: a scene with every source of history the trials had: random poses and layouts, grasp fallbacks, OMPL carries
CAMPAIGN = ("--scenario", "scenarios/pick_location_1.yaml", "--random-poses", "--random-layout", "--no-plots",
            "--quiet")


def is_process_column(name: str) -> bool:
    return (name in PROCESS_COLUMNS or (name.startswith("t_") and name.endswith("_s"))
            or name.startswith("wall_"))          # trial_row's wall-time split


def rows(path: Path) -> List[dict]:
    with Path(path).open(newline="") as handle:
        return list(csv.DictReader(handle))


def by_trial(table: List[dict]) -> Dict[Tuple[str, str], dict]:
    return {(r["scenario"], r["trial"]): r for r in table}


def outcome(row: dict) -> dict:
    """A row less its process and worker columns."""
    return {k: v for k, v in row.items() if not is_process_column(k)}


def command(out: Path, *argv) -> List[str]:
    return [sys.executable, str(PICK_AND_PLACE), "--out", str(out), *CAMPAIGN, *map(str, argv)]


def run(out: Path, *argv, stderr_path: Path, timeout_s: float = 3600.0) -> subprocess.CompletedProcess:
    """pick_and_place to completion in its own session (its process tree ended if it overruns)."""
    child = Child(command(out, *argv), stderr_path)
    try:
        code = child.wait(timeout_s)
        return subprocess.CompletedProcess(child.process.args, code, "", child.stderr())
    finally:
        child.stop()
