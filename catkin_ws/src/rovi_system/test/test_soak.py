"""soak's bookkeeping: /proc sampling, row counting with a torn last line, the checkpoints and the crash count."""
import os
import subprocess
import sys
import time
from pathlib import Path

from rovi_system.experiments import soak


def test_process_sample_reads_this_process():
    sample = soak.process_sample(os.getpid())
    assert sample["rss_mb"] > 1.0 and sample["threads"] >= 1 and sample["open_fds"] >= 3


def test_process_sample_of_an_exited_process_is_none():
    child = subprocess.Popen([sys.executable, "-c", "pass"], start_new_session=True)
    while not Path(f"/proc/{child.pid}/status").read_text().count("zombie"):
        time.sleep(0.01)                             # exited, not yet reaped: /proc/PID/status has no VmRSS
    assert soak.process_sample(child.pid) is None
    child.wait()
    assert soak.process_sample(child.pid) is None


def test_count_rows_ignores_a_torn_last_line(tmp_path):
    path = tmp_path / "trials.csv"
    assert soak.count_rows(path) == 0
    path.write_text("trial,success\n0,1\n1,0\n2,")
    assert soak.count_rows(path) == 2


def test_summary_checkpoints_growth_and_crashes(tmp_path):
    path = tmp_path / "trials.csv"
    path.write_text("trial,success,rss_mb\n" + "".join(f"{k},{int(k != 1)},{200.0 + k}\n" for k in range(4)))
    samples = [{"trial": t, "wall_s": t, "rss_mb": 100.0 + t, "threads": 9, "open_fds": 5 + t} for t in range(1, 5)]
    summary = soak.summarize(samples, path, planned=6, exit_code=-9, checkpoints=[1, 3, 10])
    assert summary["rss_mb_at_trial_end"] == {"1": 200.0, "3": 202.0, "10": None}     # the campaign's own column
    assert summary["rss_mb_during_trial"] == {"1": 101.0, "3": 103.0, "10": None}     # the outside samples
    assert summary["rss_growth"] is None                # the run never reached trial 10
    assert summary["crashes"] == 1 and summary["missing_trials"] == 2
    assert summary["success_rate"] == 0.75
    assert summary["first_trial"]["trial"] == 1 and summary["last_trial"]["open_fds"] == 9


def test_watch_keeps_one_sample_per_trial_and_none_of_the_teardown(tmp_path):
    trials_csv = tmp_path / "trials.csv"
    script = (f"import pathlib, time\np = pathlib.Path({str(trials_csv)!r})\np.write_text('trial\\n')\n"
              "for k in range(3):\n    time.sleep(0.5)\n    p.write_text(p.read_text() + f'{k}\\n')\n"
              "time.sleep(0.5)\n")
    child = subprocess.Popen([sys.executable, "-c", script], start_new_session=True)
    try:
        samples = soak.watch(child, trials_csv, poll_s=0.05)
    finally:
        child.kill()
        child.wait()
    trials = [s["trial"] for s in samples]
    assert trials and trials == sorted(set(trials))           # one sample per trial, in order
    assert set(trials) <= {1, 2, 3}                           # not a "trial 4" sampled after the last row
