"""Test helpers: a private roscore on a free loopback port, and stopping every process a test started.

roslaunch (and so roscore) starts each of its nodes with ``os.setsid``: the nodes are in sessions of their own, and
``os.killpg`` on roscore's group never reaches rosmaster or rosout. If roscore then dies first (SIGKILL under load),
they are orphaned and keep the port. ``stop_process_tree`` therefore records the whole tree (by /proc parent links)
before it signals anything, and ends every recorded process, whatever its session.
"""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from pathlib import Path

# Generous bounds: they only cap a wait that ends as soon as its condition holds, so a loaded machine only makes
# them slower, never makes them fail. roslaunch itself waits up to 15 s (SIGINT) + 2 s (SIGTERM) per node.
GRACE_S = 30.0
KILL_WAIT_S = 30.0
PORT_CLOSE_WAIT_S = 30.0
POLL_S = 0.05


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def port_open(port: int, host: str = "127.0.0.1") -> bool:
    """Whether something accepts TCP connections on host:port now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        return sock.connect_ex((host, port)) == 0


def _stat_fields(pid: int) -> list[str] | None:
    """/proc/<pid>/stat after the command name (fields 3...), or None if the process is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    return text[text.rindex(")") + 2:].split()  # the name may hold spaces and parentheses


def process_identity(pid: int) -> tuple[int, int] | None:
    """(pid, start time in clock ticks): tells a process from a later one that reused its pid; None if gone."""
    fields = _stat_fields(pid)
    return None if fields is None else (pid, int(fields[19]))


def alive(identity: tuple[int, int]) -> bool:
    """Whether the process of this identity still runs (a zombie has closed its sockets: it counts as gone)."""
    fields = _stat_fields(identity[0])
    return fields is not None and int(fields[19]) == identity[1] and fields[0] not in ("Z", "X")


def process_tree(root_pid: int) -> list[tuple[int, int]]:
    """Identities of root_pid and all its descendants now, in any session."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            fields = _stat_fields(int(entry.name))
            if fields is not None:
                children.setdefault(int(fields[1]), []).append(int(entry.name))
    tree, todo = [], [root_pid]
    while todo:
        pid = todo.pop()
        identity = process_identity(pid)
        if identity is not None:
            tree.append(identity)
            todo.extend(children.get(pid, []))
    return tree


def _signal(identity: tuple[int, int], sig: int) -> None:
    """Send sig to the process and, if it leads a group (setsid), to its whole group."""
    if not alive(identity):
        return
    pid = identity[0]
    try:
        if os.getpgid(pid) == pid:
            os.killpg(pid, sig)
        else:
            os.kill(pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def _wait_gone(identities, popen: subprocess.Popen | None, timeout_s: float) -> list[tuple[int, int]]:
    """Wait until none of identities runs (reaping popen, our child), at most timeout_s; the ones left."""
    deadline = time.monotonic() + timeout_s
    while True:
        if popen is not None:
            popen.poll()
        left = [identity for identity in identities if alive(identity)]
        if not left or time.monotonic() >= deadline:
            return left
        time.sleep(POLL_S)


def stop_process_tree(popen: subprocess.Popen, first_signal: int = signal.SIGTERM, grace_s: float = GRACE_S,
                      kill_wait_s: float = KILL_WAIT_S) -> list[tuple[int, int]]:
    """End popen (best started with start_new_session=True) and every process below it; wait for all of them.

    first_signal goes to popen's group (or popen alone if it leads none), then the root gets grace_s to stop its children itself (roslaunch does on
    SIGINT). What is left gets SIGTERM (each group), then SIGKILL, each followed by a wait. Returns the identities
    of the whole tree, all gone; raises RuntimeError naming the pids that survived SIGKILL.
    """
    tree = process_tree(popen.pid)
    if popen.poll() is None and tree:
        _signal(tree[0], first_signal)  # its group if it leads one (start_new_session=True), else it alone
    left = _wait_gone(tree[:1], popen, grace_s)
    tree = list(dict.fromkeys(tree + [i for i in process_tree(popen.pid) if i not in tree]))
    left = _wait_gone(tree, popen, 0.0 if left else grace_s / 3)
    for sig, wait_s in ((signal.SIGTERM, grace_s / 3), (signal.SIGKILL, kill_wait_s)):
        if not left:
            break
        for identity in left:
            _signal(identity, sig)
        left = _wait_gone(left, popen, wait_s)
    if popen.poll() is None:
        popen.wait(timeout=kill_wait_s)
    if left:
        raise RuntimeError(f"processes {[pid for pid, _ in left]} of the tree of pid {popen.pid} survived SIGKILL")
    return tree


class LoopbackRoscore:
    """Context manager that starts ``roscore -p PORT`` on 127.0.0.1 and points this process at it.

    Usage::

        with LoopbackRoscore() as master_uri:
            rospy.init_node("checker")   # talks to the private master

    On exit, roscore, rosmaster and rosout are all gone and the port is closed (``self.stopped`` lists their
    identities), or RuntimeError says which pid or port is left.
    """

    def __init__(self, port: int | None = None, timeout_s: float = 60.0):
        self.port = port or free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.timeout_s = timeout_s
        self.stopped: list[tuple[int, int]] = []
        self._process = None
        self._saved_env = {}

    def __enter__(self) -> str:
        for key, value in (("ROS_MASTER_URI", self.uri), ("ROS_IP", "127.0.0.1")):
            self._saved_env[key] = os.environ.get(key)
            os.environ[key] = value
        self._saved_env["ROS_HOSTNAME"] = os.environ.pop("ROS_HOSTNAME", None)
        self._process = subprocess.Popen(
            ["roscore", "-p", str(self.port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        self._wait_until_up()
        return self.uri

    def _wait_until_up(self):
        import rosgraph

        deadline = time.monotonic() + self.timeout_s
        master = rosgraph.Master("/loopback_roscore_probe", master_uri=self.uri)
        while time.monotonic() < deadline:
            if self._process.poll() is not None:
                code = self._process.returncode
                self.__exit__(None, None, None)
                raise RuntimeError(f"roscore on port {self.port} exited with code {code}")
            try:
                # rosout registers last: once it has, the tree that __exit__ stops is complete.
                master.lookupNode("/rosout")
                return
            except Exception:  # the master is not answering yet, or rosout has not registered
                time.sleep(0.1)
        self.__exit__(None, None, None)
        raise RuntimeError(f"roscore on port {self.port} did not answer within {self.timeout_s} s")

    def _wait_until_port_closed(self) -> bool:
        deadline = time.monotonic() + PORT_CLOSE_WAIT_S
        while port_open(self.port):
            if time.monotonic() >= deadline:
                return False
            time.sleep(POLL_S)
        return True

    def __exit__(self, exc_type, *exc):
        problem = None
        try:
            if self._process is not None:
                # roslaunch shuts its nodes down cleanly on SIGINT.
                self.stopped = stop_process_tree(self._process, first_signal=signal.SIGINT)
                if not self._wait_until_port_closed():
                    problem = f"port {self.port} still accepts connections after roscore's processes ended"
        except RuntimeError as error:
            problem = str(error)
        finally:
            self._process = None
            for key, value in self._saved_env.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value
        if problem and exc_type is None:  # never mask the test's own failure
            raise RuntimeError(f"LoopbackRoscore: {problem}")
        return False
