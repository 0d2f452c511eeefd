"""A ROS graph for the campaign commands' ROS backend: attach to a running one, or launch
``pick_and_place.launch orchestrator:=false`` on a master of its own (a free port) and stop it afterwards.

Also reads each node's RSS and CPU time (from /proc, through the pid its XML-RPC API reports), for the figures.
"""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from pathlib import Path
from typing import Dict, Optional

from rovi_system.proc_stats import process_stats


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def master_is_up(uri: Optional[str] = None, timeout_s: float = 1.0) -> bool:
    import xmlrpc.client
    uri = uri or os.environ.get("ROS_MASTER_URI", "http://localhost:11311")
    socket.setdefaulttimeout(timeout_s)
    try:
        xmlrpc.client.ServerProxy(uri).getSystemState("/rovi_probe")
        return True
    except (OSError, xmlrpc.client.Error):
        return False
    finally:
        socket.setdefaulttimeout(None)


#: roslaunch's own escalation for a node that ignores SIGINT: 15 s, then SIGTERM and 2 s (roslaunch.nodeprocess)
CLOSE_TIMEOUT_S = 30.0


def _parent_death_signal() -> list:
    """A command prefix that makes the child get SIGTERM when this process dies, however it dies (a second Ctrl-C's
    os._exit, SIGKILL): roslaunch then stops its nodes itself. setpriv is util-linux; without it, no prefix."""
    import shutil
    setpriv = shutil.which("setpriv")
    return [setpriv, "--pdeathsig", "TERM"] if setpriv else []


class LaunchedGraph:
    """``roslaunch rovi_system pick_and_place.launch orchestrator:=false`` with ``launch_args``, on a new master.

    Sets ROS_MASTER_URI in this process (before rospy.init_node). roslaunch runs in a session of its own (a
    terminal's Ctrl-C reaches this process only, which then stops the graph in order) and gets SIGTERM if this
    process dies first (its parent-death signal: the thread that starts it must live as long as the graph).
    ``close()`` stops it and waits; ``abort()`` only asks it to stop, for a process about to exit at once.
    """

    def __init__(self, launch_args: Dict[str, object], log_path: Path):
        self.port = _free_port()
        self.uri = f"http://localhost:{self.port}"
        os.environ["ROS_MASTER_URI"] = self.uri
        args = [f"{k}:={str(v).lower() if isinstance(v, bool) else v}" for k, v in launch_args.items()]
        log_path.parent.mkdir(parents=True, exist_ok=True)
        self._log = open(log_path, "ab")
        self.process = subprocess.Popen([*_parent_death_signal(), "roslaunch", "-p", str(self.port), "--screen",
                                         "rovi_system", "pick_and_place.launch", "orchestrator:=false", *args],
                                        stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            deadline = time.monotonic() + 60.0
            while not master_is_up(self.uri):
                if self.process.poll() is not None:
                    raise RuntimeError(f"roslaunch exited with code {self.process.returncode}; see {log_path}")
                if time.monotonic() > deadline:
                    raise RuntimeError(f"no ROS master on {self.uri} within 60 s; see {log_path}")
                time.sleep(0.2)
        except BaseException:            # Ctrl-C while it starts included: never leave the graph behind
            self.close()
            raise

    def abort(self) -> None:
        """Ask roslaunch to stop its nodes (SIGINT), without waiting: for a process that exits right after."""
        try:
            if self.process.poll() is None:
                os.killpg(self.process.pid, signal.SIGINT)
        except ProcessLookupError:
            pass

    def close(self) -> None:
        """Stop the graph and wait: SIGINT (roslaunch stops its nodes in order, escalating itself), then whatever
        of the tree is left gets SIGTERM and SIGKILL. The tree is recorded from /proc first: roslaunch starts every
        node in a session of its own, so a signal to its group never reaches them (ros_utils.testing)."""
        from ros_utils.testing import stop_process_tree
        try:
            stop_process_tree(self.process, first_signal=signal.SIGINT, grace_s=CLOSE_TIMEOUT_S)
        finally:
            if not self._log.closed:
                self._log.close()


def node_usage() -> Dict[str, Dict[str, float]]:
    """{node name: {"rss_mb", "cpu_s"}} of every node on this machine's master (needs rospy initialised)."""
    import rosgraph
    import xmlrpc.client
    master = rosgraph.Master("/rovi_probe")
    usage = {}
    names = sorted({n for _, nodes in master.getSystemState()[0] + master.getSystemState()[1] for n in nodes})
    for name in names:
        try:
            code, _, pid = xmlrpc.client.ServerProxy(master.lookupNode(name)).getPid("/rovi_probe")
        except Exception:                # a node that went away or does not answer: no figure for it
            continue
        if code == 1:
            figures = _proc_usage(int(pid))
            if figures:
                usage[name] = figures
    return usage


def _proc_usage(pid: int) -> Optional[Dict[str, float]]:
    stats = process_stats(pid)
    return None if stats is None else {"pid": pid, "rss_mb": stats["rss_mb"], "cpu_s": stats["cpu_s"]}
