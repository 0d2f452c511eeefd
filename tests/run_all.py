#!/usr/bin/env python3
"""Run ROVI's whole test suite and end with one line ``N passed, N failed``.

- pytest, once per test folder (each catkin package's ``test/`` and the top-level ``tests/``), in
  separate processes so no package's pybullet clients or rospy state leaks into another's;
- every rostest file ``catkin_ws/src/<pkg>/test/*.test`` (rostest starts its own master).

Exit status 0 only if something ran and nothing failed.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "catkin_ws" / "src"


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
    env = dict(os.environ, ROS_HOME=str(results / "ros_home"))
    try:
        completed = subprocess.run(["rostest", str(test_file)], cwd=ROOT, env=env,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                   timeout=timeout_s)
        output = re.sub(r"\x1b\[[0-9;]*m", "", completed.stdout)  # drop colour codes
    except subprocess.TimeoutExpired as error:
        output = (error.stdout or b"").decode() if isinstance(error.stdout, bytes) else (error.stdout or "")
        print(output[-4000:])
        print(f"rostest {test_file.name}: timed out after {timeout_s:.0f} s")
        return {"passed": 0, "failed": 1, "skipped": 0}
    print(output[-6000:])
    def field(name):
        match = re.search(rf"\* {name}: (\d+)", output)
        return int(match.group(1)) if match else None
    tests, errors, failures = field("TESTS"), field("ERRORS"), field("FAILURES")
    if tests is None:
        return {"passed": 0, "failed": 1, "skipped": 0}
    failed = (errors or 0) + (failures or 0)
    if completed.returncode != 0 and failed == 0:
        failed = 1
    return {"passed": max(tests - failed, 0), "failed": failed, "skipped": 0}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", default=str(ROOT / "results" / "tests"), help="folder for junit XML and logs")
    parser.add_argument("--no-rostest", action="store_true", help="skip the rostest files")
    parser.add_argument("--no-pytest", action="store_true", help="skip the pytest folders")
    parser.add_argument("--rostest-timeout", type=float, default=300.0, help="seconds per rostest file")
    parser.add_argument("-k", default=None, help="pytest -k expression (rostests are skipped when given)")
    args = parser.parse_args()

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
    print(f"{total['passed']} passed, {total['failed']} failed, {total['skipped']} skipped")
    return 0 if total["failed"] == 0 and total["passed"] > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
