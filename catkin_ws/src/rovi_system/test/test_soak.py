"""soak's bookkeeping: /proc sampling, row counting with a torn last line, the checkpoints and the crash count."""
import os
import subprocess
import sys

from rovi_system.experiments import soak


def test_process_sample_reads_this_process():
    sample = soak.process_sample(os.getpid())
    assert sample["rss_mb"] > 1.0 and sample["threads"] >= 1 and sample["open_fds"] >= 3


def test_process_sample_of_an_exited_process_is_none():
    child = subprocess.Popen([sys.executable, "-c", "pass"], start_new_session=True)
    child.wait()
    assert soak.process_sample(child.pid) is None


def test_count_rows_ignores_a_torn_last_line(tmp_path):
    path = tmp_path / "trials.csv"
    assert soak.count_rows(path) == 0
    path.write_text("trial,success\n0,1\n1,0\n2,")
    assert soak.count_rows(path) == 2


def test_summary_checkpoints_growth_and_crashes(tmp_path):
    path = tmp_path / "trials.csv"
    path.write_text("trial,success\n" + "".join(f"{k},{int(k != 1)}\n" for k in range(4)))
    samples = [{"rows": r, "wall_s": r, "rss_mb": 100.0 + r, "threads": 9, "open_fds": 5 + r} for r in range(5)]
    summary = soak.summarize(samples, path, planned=6, exit_code=-9, checkpoints=[1, 3, 10])
    assert summary["rss_mb_at_trial"] == {"1": 101.0, "3": 103.0, "10": None}
    assert summary["rss_growth"] is None                # the run never reached trial 10
    assert summary["crashes"] == 1 and summary["missing_trials"] == 2
    assert summary["success_rate"] == 0.75
    assert summary["start"]["rows"] == 1 and summary["end"]["open_fds"] == 9
