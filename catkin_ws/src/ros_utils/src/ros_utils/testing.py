"""Test helpers: a private roscore on a free loopback port, so tests never share a master."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import time


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class LoopbackRoscore:
    """Context manager that starts ``roscore -p PORT`` on 127.0.0.1 and points this process at it.

    Usage::

        with LoopbackRoscore() as master_uri:
            rospy.init_node("checker")   # talks to the private master
    """

    def __init__(self, port: int | None = None, timeout_s: float = 20.0):
        self.port = port or free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.timeout_s = timeout_s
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
                raise RuntimeError(f"roscore on port {self.port} exited with code {self._process.returncode}")
            try:
                # roslaunch sets /run_id once the master is up and before it starts rosout.
                if master.hasParam("/run_id"):
                    return
            except Exception:  # the master is not answering yet
                time.sleep(0.1)
        self.__exit__(None, None, None)
        raise RuntimeError(f"roscore on port {self.port} did not answer within {self.timeout_s} s")

    def _wait_until_port_closed(self, timeout_s: float = 5.0):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
                if sock.connect_ex(("127.0.0.1", self.port)) != 0:
                    return
            time.sleep(0.05)

    def __exit__(self, *exc):
        if self._process is not None and self._process.poll() is None:
            os.killpg(self._process.pid, signal.SIGINT)  # roslaunch shuts down cleanly on SIGINT
            try:
                self._process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass
        if self._process is not None:
            # roscore's children (rosmaster, rosout) can outlive it for a moment: end the whole group.
            try:
                os.killpg(self._process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self._process.wait()
            self._wait_until_port_closed()
        self._process = None
        for key, value in self._saved_env.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        return False
