"""A process's resources from Linux /proc: resident memory, threads (native ones included), open file descriptors
and CPU time. The trial rows, the soak's outside watcher and the ROS graph's per-node figures all read them here."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Optional, Union


def process_stats(pid: Union[int, str] = "self") -> Optional[dict]:
    """``{"rss_mb", "threads", "open_fds", "cpu_s"}`` of ``pid`` (default this process); None if it has exited (a
    zombie, exited but not reaped, included) or /proc cannot be read."""
    proc = Path("/proc") / str(pid)
    try:
        status = (proc / "status").read_text()
        stat = (proc / "stat").read_text().rsplit(")", 1)[1].split()
        open_fds = len(os.listdir(proc / "fd"))
    except (OSError, IndexError):
        return None
    fields = dict(line.split(":", 1) for line in status.splitlines() if ":" in line)
    if "VmRSS" not in fields:          # a zombie has no memory left
        return None
    if pid == "self":
        open_fds -= 1                  # the descriptor listdir itself opened
    return {"rss_mb": int(fields["VmRSS"].split()[0]) / 1024.0, "threads": int(fields["Threads"]),
            "open_fds": open_fds, "cpu_s": (int(stat[11]) + int(stat[12])) / os.sysconf("SC_CLK_TCK")}
