"""Ctrl-C and SIGTERM stop a campaign at once (issue 12, item 1): the trial in flight is not recorded, no summary is
written, exit 130, and --resume then runs every trial exactly once; a second signal while the workcell closes exits
at once. Every campaign is a child in its own session, its process group ended on teardown."""
import csv
import os
import signal
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))   # pytest's importlib mode does not add test/
import campaign_fakes as fakes  # noqa: E402  pylint: disable=wrong-import-position

PACKAGE = Path(__file__).resolve().parents[1]


@pytest.fixture
def children():
    started = []
    yield lambda command, stderr_path: started.append(fakes.Child(command, stderr_path)) or started[-1]
    for child in started:
        child.stop()


def _rows(path: Path):
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def _data_rows(path: Path) -> int:
    return max(path.read_bytes().count(b"\n") - 1, 0) if path.exists() else 0


def test_sigint_mid_trial_of_a_real_pick_and_place_campaign_then_resume(tmp_path, children):
    out = tmp_path / "campaign"
    argv = [sys.executable, str(PACKAGE / "scripts" / "pick_and_place"), "--out", out, "--quick", "--trials", "2",
            "--scenario", "scenarios/pick_location_1.yaml", "--no-plots", "--quiet"]
    child = children([*map(str, argv), "-v"], tmp_path / "first.err")
    # trial 0 recorded, and trial 1 in flight (its reset done: the verbose phase events on stderr)
    child.wait_for(lambda: _data_rows(out / "trials.csv") >= 1 and "[trial 1] reset: success" in child.stderr(),
                   what="trial 0's row and trial 1 in flight")
    before = fakes.sha256(out / "trials.csv")
    child.signal(signal.SIGINT)
    assert child.wait() == 130, child.stderr()
    err = child.stderr()
    assert "stopped by SIGINT" in err and str(out / "trials.csv") in err and "--resume" in err
    assert fakes.sha256(out / "trials.csv") == before                     # trial 1 is not recorded
    assert "KeyboardInterrupt" not in (out / "trials.csv").read_text()
    assert not (out / "summary.json").exists()
    rows = _rows(out / "trials.csv")
    assert [r["trial"] for r in rows] == ["0"]
    assert float(rows[0]["planning_wall_s"]) > 0.0                        # a trial that plans (issue 12, item 7)
    assert int(rows[0]["open_fds"]) >= 3 and int(rows[0]["threads"]) >= 1

    resumed = children([*map(str, argv), "--resume"], tmp_path / "resume.err")
    assert resumed.wait() == 0, resumed.stderr()
    rows = _rows(out / "trials.csv")
    assert sorted((r["scenario"], r["trial"]) for r in rows) == [("pick_location_1", "0"), ("pick_location_1", "1")]
    assert (out / "summary.json").exists()


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_signal_stops_a_campaign_and_resume_runs_every_trial_once(tmp_path, children, signum):
    out = tmp_path / "campaign"
    child = children(fakes.fake_command("--out", out, "--trials-n", 4, "--hang-from", 1), tmp_path / "first.err")
    child.wait_for(lambda: _data_rows(out / "trials.csv") >= 1 and "[trial 1] start" in child.stderr(),
                   what="trial 1 in flight")
    before = fakes.sha256(out / "trials.csv")
    child.signal(signum)
    assert child.wait() == 130, child.stderr()
    assert f"stopped by {signal.Signals(signum).name}" in child.stderr()
    assert fakes.sha256(out / "trials.csv") == before and not (out / "summary.json").exists()
    assert "Traceback" not in child.stderr()
    resumed = children(fakes.fake_command("--out", out, "--trials-n", 4, "--resume"), tmp_path / "resume.err")
    assert resumed.wait() == 0, resumed.stderr()
    assert [r["trial"] for r in _rows(out / "trials.csv")] == ["0", "1", "2", "3"]
    assert "[trial 0] start" not in resumed.stderr()                      # recorded trials are not re-run


def test_second_sigint_while_close_hangs_exits_at_once(tmp_path, children):
    out = tmp_path / "campaign"
    child = children(fakes.fake_command("--out", out, "--trials-n", 3, "--hang-from", 1, "--hang-close"),
                     tmp_path / "first.err")
    child.wait_for(lambda: "[trial 1] start" in child.stderr(), what="trial 1 in flight")
    child.signal(signal.SIGINT)
    child.wait_for(lambda: "[close] start" in child.stderr(), what="the hanging close")
    time.sleep(0.5)
    assert child.process.poll() is None                                   # the close hangs...
    child.signal(signal.SIGINT)
    assert child.wait(timeout_s=30.0) == 130                               # ...and a second Ctrl-C exits anyway
    assert "while shutting down: exiting now" in child.stderr()
    assert [r["trial"] for r in _rows(out / "trials.csv")] == ["0"]


def test_sigint_mid_trial_on_the_ros_backend_leaves_no_process_behind(tmp_path, children):
    """--backend ros --graph start: the campaign's roslaunch (in a session of its own) and every node stop too."""
    out = tmp_path / "campaign"
    argv = [sys.executable, str(PACKAGE / "scripts" / "pick_and_place"), "--out", out, "--backend", "ros",
            "--graph", "start", "--quick", "--trials", "2", "--scenario", "scenarios/pick_location_1.yaml",
            "--no-plots", "--quiet", "-v"]
    child = children([*map(str, argv)], tmp_path / "ros.err")
    graph = set()
    try:
        child.wait_for(lambda: _data_rows(out / "trials.csv") >= 1 and "[trial 1] reset: success" in child.stderr(),
                       timeout_s=600.0, what="trial 0's row and trial 1 in flight")
        graph = fakes.descendants(child.process.pid)
        assert len(graph) >= 5, graph                     # roslaunch, rosmaster, rosout, the nodes
        before = fakes.sha256(out / "trials.csv")
        child.signal(signal.SIGINT)
        assert child.wait(timeout_s=120.0) == 130, child.stderr()
        assert fakes.sha256(out / "trials.csv") == before
        deadline = time.monotonic() + 60.0               # roslaunch has stopped them before the campaign exits
        while fakes.alive(graph) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not fakes.alive(graph), [Path(f"/proc/{p}/cmdline").read_bytes()[:80] for p in fakes.alive(graph)]
    finally:
        for pid in fakes.alive(graph):                    # a failed run must not leave the graph behind either
            os.kill(pid, signal.SIGKILL)
