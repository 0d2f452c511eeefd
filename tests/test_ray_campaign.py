"""Parallel pick-and-place campaigns on Ray (issue 17, acceptance): serial and --workers 2 give the same rows apart
from the timing, RSS and worker columns; --trial K re-runs row K of the parallel campaign; a two-node cluster on
127.0.0.1 (ray.cluster_utils.Cluster) runs a campaign whose rows come from both nodes; a worker killed mid-trial
(kill -9) has its trial re-queued and every row is recorded exactly once; --resume after a kill -9 of the driver
finishes the campaign. Every campaign is a child process in its own session, its process tree ended on teardown;
the Ray instances are local ones on loopback (no dashboard). Few trials: the scene is the random pose and layout
campaign of test_ray_determinism, whose trials use the grasp fallbacks and the OMPL carries."""
from __future__ import annotations

import importlib.util
import json
import os
import signal
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ray_support as support  # noqa: E402  pylint: disable=wrong-import-position

pytestmark = pytest.mark.skipif(importlib.util.find_spec("ray") is None,
                                reason="ray is not importable (requirements.txt pins it, scripts/setup installs it)")
TRIALS = 6              # the acceptance's serial vs --workers 2 campaign; the other campaigns run its first trials
WAIT_S = 3600.0         # a bound on waits that end when a campaign, a row or a file is done (a loaded CI), no figure


@pytest.fixture(autouse=True)
def _no_cluster_from_the_environment(monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The serial campaign's rows by (scenario, trial)."""
    out = tmp_path_factory.mktemp("serial") / "campaign"
    os.environ.pop("RAY_ADDRESS", None)
    done = support.run(out, "--trials", TRIALS, stderr_path=out.parent / "serial.err", timeout_s=WAIT_S)
    assert done.returncode == 0, done.stderr
    return support.by_trial(support.rows(out / "trials.csv"))


@pytest.fixture(scope="module")
def parallel(tmp_path_factory):
    """The same campaign on --workers 2: its folder and rows."""
    out = tmp_path_factory.mktemp("parallel") / "campaign"
    os.environ.pop("RAY_ADDRESS", None)
    done = support.run(out, "--trials", TRIALS, "--workers", 2, stderr_path=out.parent / "parallel.err",
                       timeout_s=WAIT_S)
    assert done.returncode == 0, done.stderr
    return out, support.rows(out / "trials.csv")


def _once_each(table, trials=TRIALS):
    keys = [(r["scenario"], r["trial"]) for r in table]
    assert sorted(keys) == sorted(("pick_location_1", str(k)) for k in range(trials)), keys


def _same_outcomes(table, serial_rows):
    for row in table:
        key = (row["scenario"], row["trial"])
        assert support.outcome(row) == support.outcome(serial_rows[key]), f"trial {key} differs from the serial one"


def test_workers_2_rows_equal_the_serial_rows(serial, parallel):
    out, table = parallel
    _once_each(table)
    _same_outcomes(table, serial)
    assert all(r["attempt"] == "1" and r["worker_node"] and r["worker_pid"] for r in table)
    assert len({r["worker_pid"] for r in table}) == 2                 # both actors ran trials
    summary = json.loads((out / "summary.json").read_text())
    report = summary["parallel"]
    assert report["workers"] == 2 and report["local"] and report["address"] == "127.0.0.1"
    assert report["retries"] == [] and report["lost"] == [] and len(report["worker_rss_mb"]) == 2
    assert summary["trials"] == TRIALS and summary["backend"] == "in_process_sim"
    workers = json.loads((out / "ray_workers.json").read_text())
    assert sorted(str(w["pid"]) for w in workers["workers"]) == sorted({r["worker_pid"] for r in table})


def test_trial_k_re_runs_row_k_of_the_parallel_campaign(parallel, tmp_path):
    out, table = parallel
    k = 4
    done = support.run(out, "--trials", TRIALS, "--trial", k, stderr_path=tmp_path / "trial.err", timeout_s=WAIT_S)
    assert done.returncode == 0, done.stderr
    assert "differs from the campaign" not in done.stderr, done.stderr    # the worker columns aside, the same
    (alone,) = support.rows(out / f"trial_{k}.csv")
    row = next(r for r in table if r["trial"] == str(k))
    assert support.outcome(alone) == support.outcome(row)
    assert "worker_node" not in alone                                  # a serial re-run: the experiment's header


def test_a_two_node_cluster_on_loopback_runs_rows_on_both_nodes(serial, tmp_path, monkeypatch):
    from rovi_system.experiments import ray_campaign
    for name in ("RAY_USAGE_STATS_ENABLED", "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"):
        monkeypatch.setenv(name, os.environ.get(name, "0"))           # restored after the test
    ray_campaign.loopback_environment("127.0.0.1")                    # before ray is imported
    from ray.cluster_utils import Cluster
    node = {"num_cpus": 1, "include_dashboard": False, "node_ip_address": "127.0.0.1"}
    cluster = Cluster(initialize_head=True, head_node_args=node)
    try:
        cluster.add_node(**{k: v for k, v in node.items() if k != "include_dashboard"})
        cluster.wait_for_nodes()
        out = tmp_path / "campaign"
        trials = 2                                   # one per actor, one actor per node (SPREAD)
        done = support.run(out, "--trials", trials, "--ray-address", cluster.address,
                           stderr_path=tmp_path / "cluster.err", timeout_s=WAIT_S)
        assert done.returncode == 0, done.stderr
    finally:
        cluster.shutdown()
    table = support.rows(out / "trials.csv")
    _once_each(table, trials)
    _same_outcomes(table, serial)
    assert len({r["worker_node"] for r in table}) == 2, [r["worker_node"] for r in table]
    report = json.loads((out / "summary.json").read_text())["parallel"]
    assert not report["local"] and report["workers"] == 2 and len(report["nodes"]) == 2


def _data_rows(path: Path) -> int:
    return max(path.read_bytes().count(b"\n") - 1, 0) if path.exists() else 0


def _workers(out: Path):
    path = out / "ray_workers.json"
    return json.loads(path.read_text())["workers"] if path.exists() else []


def test_a_worker_killed_mid_trial_has_its_trial_re_run_and_every_row_once(serial, tmp_path):
    out = tmp_path / "campaign"
    trials = 4
    child = support.Child(support.command(out, "--trials", trials, "--workers", 2), tmp_path / "kill.err")
    try:
        # a row recorded and three trials to go: both actors are in a trial
        child.wait_for(lambda: _data_rows(out / "trials.csv") >= 1 and len(_workers(out)) == 2, WAIT_S,
                       "the first row")
        victim = int(_workers(out)[0]["pid"])
        os.kill(victim, signal.SIGKILL)
        assert child.wait(WAIT_S) == 0, child.stderr()
    finally:
        child.stop()
    table = support.rows(out / "trials.csv")
    _once_each(table, trials)
    _same_outcomes(table, serial)                    # the re-run trial too, on a new actor
    retried = [r for r in table if r["attempt"] == "2"]
    assert len(retried) == 1 and all(r["worker_pid"] != str(victim) for r in retried), table
    report = json.loads((out / "summary.json").read_text())["parallel"]
    assert report["replacements"] == 1 and len(report["retries"]) == 1 and report["lost"] == []


def test_resume_after_a_kill_9_of_the_driver_records_every_trial_once(serial, tmp_path):
    out = tmp_path / "campaign"
    trials = 4
    argv = ("--trials", trials, "--workers", 2)
    child = support.Child(support.command(out, *argv), tmp_path / "first.err")
    try:
        child.wait_for(lambda: _data_rows(out / "trials.csv") >= 2, WAIT_S, "two rows")
        below = support.campaign_fakes.descendants(child.process.pid)
        child.process.kill()
        child.wait(60)
        deadline = time.monotonic() + 180.0          # Ray's processes share the driver's fate (they are its children)
        while support.campaign_fakes.alive(below) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not support.campaign_fakes.alive(below), "Ray processes outlived the killed driver"
    finally:
        child.stop()
    before = _data_rows(out / "trials.csv")
    done = support.run(out, *argv, "--resume", stderr_path=tmp_path / "resume.err", timeout_s=WAIT_S)
    assert done.returncode == 0, done.stderr
    table = support.rows(out / "trials.csv")
    _once_each(table, trials)
    _same_outcomes(table, serial)
    assert before >= 2 and len(table) == trials


@pytest.mark.parametrize("argv, message", [
    (("--workers", "0"), "--workers must be >= 1"),
    (("--workers", "2", "--max-attempts", "0"), "--max-attempts must be >= 1"),
    (("--workers", "2", "--backend", "ros"), "drop --backend ros"),
])
def test_bad_parallel_flags_are_exit_2_before_anything_starts(tmp_path, capsys, argv, message):
    from rovi_system.experiments import pick_and_place
    out = tmp_path / "campaign"
    assert pick_and_place.main(["--out", str(out), "--trials", "1", *argv]) == 2
    assert message in capsys.readouterr().err
    assert not (out / "trials.csv").exists()


def test_sigint_stops_a_parallel_campaign_in_flight_unrecorded_and_leaves_no_process(tmp_path):
    """The runner's Ctrl-C rule on the Ray path: exit 130, the trial in flight is not recorded, no summary, and the
    local Ray instance (raylet, GCS, actors) is gone. The runner's cheap fake experiment: trial 1 on waits."""
    fakes = support.campaign_fakes
    out = tmp_path / "campaign"
    child = support.Child(fakes.fake_command("--out", out, "--trials-n", 3, "--hang-from", 1, "--workers", 1),
                          tmp_path / "sigint.err")
    try:
        child.wait_for(lambda: _data_rows(out / "trials.csv") >= 1, WAIT_S, "trial 0's row")
        time.sleep(1.0)                                  # trial 1 handed out and waiting in the actor
        below = fakes.descendants(child.process.pid)
        before = fakes.sha256(out / "trials.csv")
        child.signal(signal.SIGINT)
        assert child.wait(120) == 130, child.stderr()
        assert "stopped by SIGINT" in child.stderr() and "--resume" in child.stderr()
        assert fakes.sha256(out / "trials.csv") == before and not (out / "summary.json").exists()
        deadline = time.monotonic() + 180.0
        while fakes.alive(below) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not fakes.alive(below), "Ray processes outlived the stopped campaign"
    finally:
        child.stop()


@pytest.mark.parametrize("script, argv", [
    ("pose_estimation", ("--method", "ransac", "--quick", "--no-plots", "--quiet")),
    ("planning_sampling", ("--quick", "--quiet")),
])
def test_other_experiments_of_the_runner_run_on_workers_with_the_serial_rows(script, argv, tmp_path):
    """--workers on any experiment of the shared runner: its summary is written (the worker columns are no trial
    data: a node id such as '8e644f8a576e' once broke the summaries and plots that parse every column as a number);
    pose_estimation's rows are the serial ones apart from the process, timing and worker columns (planning_sampling's
    planning times and the paths that depend on them are not compared)."""
    tables = {}
    for name, extra in (("serial", ()), ("parallel", ("--workers", "2"))):
        out = tmp_path / name
        cmd = [sys.executable, str(support.PACKAGE / "scripts" / script), "--out", str(out), *argv, *extra]
        child = support.Child(cmd, tmp_path / f"{name}.err")
        try:
            code = child.wait(WAIT_S)
            assert code == 0, child.stderr()
        finally:
            child.stop()
        assert (out / "summary.json").exists()
        tables[name] = support.rows(out / "trials.csv")

    def trial_data(row):
        return {k: v for k, v in support.outcome(row).items() if k not in ("cpu_s", "query_time_s", "goal_time_s",
                                                                          "simplify_time_s", "planning_time_s")
                and not k.endswith("_time_s")}
    key = ("pose", "sigma", "iteration") if script == "pose_estimation" else None
    serial, parallel = tables["serial"], tables["parallel"]
    assert len(serial) == len(parallel)
    if key:
        serial = sorted(serial, key=lambda r: tuple(r[k] for k in key))
        parallel = sorted(parallel, key=lambda r: tuple(r[k] for k in key))
        assert [trial_data(r) for r in serial] == [trial_data(r) for r in parallel]
