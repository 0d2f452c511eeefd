#!/usr/bin/env python3
"""Run ROVI's whole test suite and end with one line ``N passed, N failed``.

- pytest, once per test folder (each catkin package's ``test/`` and the top-level ``tests/``), in
  separate processes so no package's pybullet clients or rospy state leaks into another's;
- every rostest file ``catkin_ws/src/<pkg>/test/*.test`` (rostest starts its own master).

``--under-load`` runs it all beside two CPU-bound burner processes (each in a session of its own, ended with their
group when the suite ends, fails or is interrupted): the suite must hold on a loaded machine, so no test may assert
a wall-clock rate or a short wall-clock wait.

Exit status 0 only if something ran and nothing failed.
"""
from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

from ros_utils.testing import stop_process_tree  # needs scripts/env.sh (as scripts/test does)

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "catkin_ws" / "src"


BURNERS = 2


class CpuBurners:
    """``count`` processes that spin a CPU each until stopped: the suite's ``--under-load`` neighbours."""

    def __init__(self, count: int):
        self.count = count
        self.processes: list[subprocess.Popen] = []

    def __enter__(self) -> "CpuBurners":
        for _ in range(self.count):
            self.processes.append(subprocess.Popen([sys.executable, "-c", "while True: pass"],
                                                   start_new_session=True))
        return self

    def all_running(self) -> bool:
        return all(process.poll() is None for process in self.processes)

    def __exit__(self, *exc) -> bool:
        for sig, wait_s in ((signal.SIGTERM, 30.0), (signal.SIGKILL, 60.0)):
            for process in self.processes:
                if process.poll() is None:
                    try:
                        os.killpg(process.pid, sig)
                    except ProcessLookupError:
                        pass
            for process in self.processes:
                try:
                    process.wait(timeout=wait_s)
                except subprocess.TimeoutExpired:
                    pass
        return False


def _exit_on_sigterm(signum, frame):
    raise SystemExit(128 + signum)  # unwinds through CpuBurners.__exit__, as Ctrl-C does


def pytest_folders() -> list[Path]:
    folders = sorted(p for p in SRC.glob("*/test") if any(p.rglob("test_*.py")))
    if any((ROOT / "tests").glob("test_*.py")):
        folders.append(ROOT / "tests")
    return folders


def run_pytest(folder: Path, results: Path, extra: list[str]) -> dict:
    xml_path = results / f"pytest-{folder.parent.name}-{folder.name}.xml"
    command = [sys.executable, "-m", "pytest", str(folder), "-q", "-rfE", f"--junitxml={xml_path}", *extra]
    print(f"\n=== pytest {folder.relative_to(ROOT)}", flush=True)
    code = subprocess.call(command, cwd=ROOT)
    counts = {"passed": 0, "failed": 0, "skipped": 0}
    if not xml_path.exists():
        counts["failed"] = 1  # pytest crashed before writing results
        return counts
    for suite in ET.parse(xml_path).getroot().iter("testsuite"):
        tests, failures = int(suite.get("tests", 0)), int(suite.get("failures", 0))
        errors, skipped = int(suite.get("errors", 0)), int(suite.get("skipped", 0))
        counts["failed"] += failures + errors
        counts["skipped"] += skipped
        counts["passed"] += tests - failures - errors - skipped
    if code not in (0, 1, 5) and counts["failed"] == 0:  # interrupted or internal error
        counts["failed"] = 1
    return counts


def run_rostest(test_file: Path, results: Path, timeout_s: float) -> dict:
    print(f"\n=== rostest {test_file.relative_to(ROOT)}", flush=True)
    env = dict(os.environ, ROS_HOME=str(results / "ros_home"), ROS_IP="127.0.0.1")  # loopback-only nodes
    env.pop("ROS_HOSTNAME", None)  # it would take precedence over ROS_IP
    # Own session, and on timeout the whole tree (roslaunch setsid's each node): no node outlives its rostest.
    process = subprocess.Popen(["rostest", str(test_file)], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        raw, _ = process.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        stop_process_tree(process)
        raw, _ = process.communicate()
        print(re.sub(r"\x1b\[[0-9;]*m", "", raw or "")[-4000:])
        print(f"rostest {test_file.name}: timed out after {timeout_s:.0f} s")
        return {"passed": 0, "failed": 1, "skipped": 0}
    finally:
        if process.poll() is None:  # interrupted (Ctrl-C, SIGTERM): end its tree too
            stop_process_tree(process, first_signal=signal.SIGINT)
    output = re.sub(r"\x1b\[[0-9;]*m", "", raw)  # drop colour codes
    print(output[-6000:])
    def field(name):
        match = re.search(rf"\* {name}: (\d+)", output)
        return int(match.group(1)) if match else None
    tests, errors, failures = field("TESTS"), field("ERRORS"), field("FAILURES")
    if tests is None:
        return {"passed": 0, "failed": 1, "skipped": 0}
    failed = (errors or 0) + (failures or 0)
    if process.returncode != 0 and failed == 0:
        failed = 1
    return {"passed": max(tests - failed, 0), "failed": failed, "skipped": 0}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", default=str(ROOT / "results" / "tests"), help="folder for junit XML and logs")
    parser.add_argument("--no-rostest", action="store_true", help="skip the rostest files")
    parser.add_argument("--no-pytest", action="store_true", help="skip the pytest folders")
    parser.add_argument("--rostest-timeout", type=float, default=300.0, help="seconds per rostest file")
    parser.add_argument("-k", default=None, help="pytest -k expression (rostests are skipped when given)")
    parser.add_argument("--under-load", action="store_true",
                        help=f"run beside {BURNERS} CPU-bound burner processes (ended when the suite ends)")
    args = parser.parse_args()

    signal.signal(signal.SIGTERM, _exit_on_sigterm)
    with CpuBurners(BURNERS if args.under_load else 0) as burners:
        if args.under_load:
            pids = ", ".join(str(process.pid) for process in burners.processes)
            print(f"under load: {BURNERS} CPU-bound burner processes (pids {pids}) beside the suite", flush=True)
        code, summary = run_suite(args)
        if args.under_load:
            state = "ran beside the whole suite" if burners.all_running() else "ended early: NOT the whole suite"
            print(f"under load: the {BURNERS} CPU-bound burner processes {state}")
    print(summary)
    return code


def run_suite(args) -> tuple[int, str]:
    """Run the parts args select; (exit status, the final "N passed, N failed, N skipped" line)."""
    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    extra = ["-k", args.k] if args.k else []
    start = time.monotonic()
    total = {"passed": 0, "failed": 0, "skipped": 0}
    failed_parts = []
    for folder in [] if args.no_pytest else pytest_folders():
        counts = run_pytest(folder, results, extra)
        if counts["failed"]:
            failed_parts.append(str(folder.relative_to(ROOT)))
        for key in total:
            total[key] += counts[key]
    if not args.no_rostest and not args.k:
        for test_file in sorted(SRC.glob("*/test/*.test")):
            counts = run_rostest(test_file, results, args.rostest_timeout)
            if counts["failed"]:
                failed_parts.append(str(test_file.relative_to(ROOT)))
            for key in total:
                total[key] += counts[key]
    print(f"\nwall time {time.monotonic() - start:.0f} s")
    if failed_parts:
        print("failing: " + ", ".join(failed_parts))
    summary = f"{total['passed']} passed, {total['failed']} failed, {total['skipped']} skipped"
    return (0 if total["failed"] == 0 and total["passed"] > 0 else 1), summary

if __name__ == "__main__":
    sys.exit(main())
