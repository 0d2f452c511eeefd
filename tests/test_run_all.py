"""tests/run_all.py --under-load: two CPU burners beside the suite, ended with it, also on Ctrl-C or SIGTERM."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from ros_utils import testing

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import run_all  # noqa: E402


def test_cpu_burners_run_in_their_own_sessions_and_end():
    with run_all.CpuBurners(2) as burners:
        assert len(burners.processes) == 2 and burners.all_running()
        identities = [testing.process_identity(process.pid) for process in burners.processes]
        assert all(os.getsid(process.pid) == process.pid for process in burners.processes)
    assert all(process.poll() is not None for process in burners.processes)
    assert not [identity for identity in identities if testing.alive(identity)]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl_c", "sigterm"])
def test_interrupted_suite_ends_its_burners(tmp_path, sig):
    command = [sys.executable, str(ROOT / "tests" / "run_all.py"), "--under-load", "--no-rostest",
               "-k", "no_test_has_this_name", "--results", str(tmp_path)]
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True)
    try:
        first = process.stdout.readline()
        match = re.match(r"under load: 2 CPU-bound burner processes \(pids (\d+), (\d+)\) beside the suite", first)
        assert match, first
        burners = [testing.process_identity(int(pid)) for pid in match.groups()]
        assert all(identity and testing.alive(identity) for identity in burners)
        os.killpg(process.pid, sig)  # as a terminal's Ctrl-C does: the runner and its pytest child
        process.communicate(timeout=120)
        assert process.returncode != 0
        assert not [identity for identity in burners if testing.alive(identity)]
    finally:
        testing.stop_process_tree(process)
        process.stdout.close()


def test_under_load_is_announced_before_the_final_line(tmp_path):
    command = [sys.executable, str(ROOT / "tests" / "run_all.py"), "--under-load", "--no-rostest", "--no-pytest",
               "--results", str(tmp_path)]
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True)
    try:
        out, _ = process.communicate(timeout=120)
    finally:
        testing.stop_process_tree(process)
    lines = out.strip().splitlines()
    assert lines[-1] == "0 passed, 0 failed, 0 skipped"  # nothing ran: exit 1, but the format holds
    assert lines[-2] == "under load: the 2 CPU-bound burner processes ran beside the whole suite"
    assert process.returncode == 1


def test_scripts_test_help_documents_under_load():
    helped = subprocess.run([str(ROOT / "scripts" / "test"), "--help"], capture_output=True, text=True, timeout=120,
                            start_new_session=True)  # exits before the set-up; no children
    assert helped.returncode == 0 and "--under-load" in helped.stdout, helped.stdout + helped.stderr
