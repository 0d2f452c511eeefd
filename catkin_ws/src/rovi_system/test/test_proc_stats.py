"""proc_stats: this process's figures, a zombie's and a missing process's."""
import os
import subprocess
import sys
import time
from pathlib import Path

from rovi_system.proc_stats import process_stats


def test_this_process():
    stats = process_stats()
    assert stats["rss_mb"] > 1.0 and stats["threads"] >= 1 and stats["cpu_s"] >= 0.0
    assert stats["open_fds"] == len(os.listdir("/proc/self/fd")) - 1      # not counting listdir's own descriptor
    assert process_stats(os.getpid())["rss_mb"] > 1.0


def test_a_zombie_and_a_missing_process_are_none():
    child = subprocess.Popen([sys.executable, "-c", "pass"], start_new_session=True)
    while "zombie" not in Path(f"/proc/{child.pid}/status").read_text():
        time.sleep(0.01)
    assert process_stats(child.pid) is None
    child.wait()
    assert process_stats(child.pid) is None
