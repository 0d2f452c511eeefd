"""Every TCP listener of the ROS graph binds loopback (issue 12, item 6).

Launches ``pick_and_place.launch orchestrator:=false`` on a private master port, in the environment of
scripts/env.sh, then reads the machine's listeners (``ss -ltnp``, or /proc/net/tcp* and /proc/<pid>/fd where ss is
missing) and keeps those owned by the launch's process tree (roslaunch setsid's its nodes: the tree is read by
parent links), so that the machine's unrelated listeners are ignored.

roscpp's XML-RPC port goes through xmlrpcpp's XmlRpcSocket::bind, which binds INADDR_ANY whatever ROS_IP says (only
its TCPROS port follows ROS_IP); the ros_utils shim (ros_utils/src/loopback_bind.c, preloaded by env.sh) makes that
bind a loopback one under a loopback ROS_IP. Its own tests are at the end.
"""
from __future__ import annotations

import ipaddress
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlparse

import pytest

from ros_utils import testing

ROOT = Path(__file__).resolve().parents[1]
NODES = ("/rosout", "/bullet_sim", "/robot_state_publisher", "/pose_estimation", "/planner")
UP_TIMEOUT_S = 300.0  # a bound on a wait that ends when every node has registered, not a figure
pytestmark = pytest.mark.skipif(shutil.which("roslaunch") is None, reason="roslaunch is not installed")


def _ss_listeners() -> list[tuple[str, int, int]]:
    """(local address, port, pid) of every TCP listener, from ``ss -ltnpH``."""
    out = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True, timeout=60).stdout
    listeners = []
    for line in out.splitlines():
        fields = line.split()
        if len(fields) < 6:
            continue
        host, _, port = fields[3].rpartition(":")
        for pid in re.findall(r"pid=(\d+)", " ".join(fields[5:])):
            listeners.append((host.strip("[]"), int(port), int(pid)))
    return listeners


def _proc_listeners() -> list[tuple[str, int, int]]:
    """The same from /proc/net/tcp{,6} (state 0A = LISTEN) and the socket inodes in /proc/<pid>/fd."""
    by_inode = {}
    for name, width in (("tcp", 8), ("tcp6", 32)):
        path = Path("/proc/net") / name
        for line in path.read_text().splitlines()[1:] if path.exists() else []:
            fields = line.split()
            if fields[3] != "0A":
                continue
            hex_host, hex_port = fields[1].split(":")
            raw = bytes.fromhex(hex_host)
            # The kernel prints each 32-bit word in host (little-endian) order.
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            by_inode[fields[9]] = (str(ipaddress.ip_address(raw)), int(hex_port, 16))
    listeners = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            links = [os.readlink(fd) for fd in (proc / "fd").iterdir()]
        except OSError:
            continue
        for link in links:
            inode = link[len("socket:["):-1] if link.startswith("socket:[") else None
            if inode in by_inode:
                listeners.append((*by_inode[inode], int(proc.name)))
    return listeners


def listeners() -> list[tuple[str, int, int]]:
    return _ss_listeners() if shutil.which("ss") else _proc_listeners()


def is_loopback(host: str) -> bool:
    if host in ("*", ""):
        return False
    address = ipaddress.ip_address(host.split("%")[0])
    mapped = getattr(address, "ipv4_mapped", None)
    return (mapped or address).is_loopback


def _exe(pid: int) -> str:
    try:
        return os.readlink(f"/proc/{pid}/exe")
    except OSError:
        return "?"


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    """The launched graph: {"tree": {pid: exe}, "xmlrpc_ports": {port: node}}; stopped (whole tree) at the end."""
    import rosgraph

    port = testing.free_port()
    uri = f"http://127.0.0.1:{port}"
    home = tmp_path_factory.mktemp("ros_home")
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=str(home))
    env.pop("ROS_IP", None)  # env.sh must set it
    env["ROS_HOSTNAME"] = "example.invalid"  # ... and drop this one
    command = (f'source "{ROOT}/scripts/env.sh" && exec roslaunch -p {port} rovi_system pick_and_place.launch '
               "orchestrator:=false")
    log = open(home / "roslaunch.log", "wb")
    process = subprocess.Popen(["bash", "-c", command], env=env, stdout=log, stderr=subprocess.STDOUT,
                               start_new_session=True)
    try:
        master = rosgraph.Master("/loopback_probe", master_uri=uri)
        deadline = time.monotonic() + UP_TIMEOUT_S
        xmlrpc_ports = {}
        while len(xmlrpc_ports) < len(NODES):
            assert process.poll() is None, f"roslaunch exited with {process.returncode}; see {home}/roslaunch.log"
            assert time.monotonic() < deadline, f"nodes {NODES} not all up; see {home}/roslaunch.log"
            for node in NODES:
                try:
                    xmlrpc_ports[urlparse(master.lookupNode(node)).port] = node
                except Exception:  # the master, or that node, is not up yet
                    pass
            time.sleep(0.5)
        tree = {pid: _exe(pid) for pid, _ in testing.process_tree(process.pid)}
        yield {"tree": tree, "xmlrpc_ports": xmlrpc_ports, "master_port": port}
    finally:
        testing.stop_process_tree(process, first_signal=signal.SIGINT)
        log.close()


def _ours(graph):
    found = [(host, port, pid) for host, port, pid in listeners() if pid in graph["tree"]]
    assert any(port == graph["master_port"] for _, port, _ in found), f"the master's port is not among {found}"
    return found


def _is_roscpp_xmlrpc(graph, port: int, pid: int) -> bool:
    return port in graph["xmlrpc_ports"] and "python" not in Path(graph["tree"][pid]).name


def test_graph_listeners_bind_loopback(graph):
    """The master, every node's XML-RPC and TCPROS ports, Python and C++: 127.0.0.1 only."""
    exposed = [f"{graph['tree'][pid]} (pid {pid}) on {host}:{port}" for host, port, pid in _ours(graph)
               if not is_loopback(host)]
    assert not exposed, "listeners of the graph not on loopback: " + "; ".join(exposed)


def test_roscpp_xmlrpc_listeners_are_among_them(graph):
    """The check covers the C++ nodes' XML-RPC ports (xmlrpcpp binds INADDR_ANY unless the shim is preloaded)."""
    cpp = {graph["xmlrpc_ports"][port] for _, port, pid in _ours(graph) if _is_roscpp_xmlrpc(graph, port, pid)}
    assert cpp == {"/rosout", "/robot_state_publisher"}, cpp


def test_proc_reading_agrees_with_ss(graph):
    """The /proc fallback finds the same listeners of ours as ss (so the check holds where ss is missing)."""
    if not shutil.which("ss"):
        pytest.skip("ss is not installed: only the /proc reading is used")
    by_ss = {item for item in _ss_listeners() if item[2] in graph["tree"]}
    by_proc = {item for item in _proc_listeners() if item[2] in graph["tree"]}
    def normalise(items):  # ss spells the wildcard "*", "0.0.0.0" or "::"
        return {(port, pid, is_loopback(host)) for host, port, pid in items}
    assert normalise(by_ss) == normalise(by_proc)


SHIM = ROOT / "catkin_ws" / "devel" / "lib" / "librovi_loopback_bind.so"
_BIND = """
import json, socket, sys
family = socket.AF_INET6 if sys.argv[1] == "6" else socket.AF_INET
sock = socket.socket(family, socket.SOCK_STREAM)
sock.bind(("::" if family == socket.AF_INET6 else "0.0.0.0", 0))
print(sock.getsockname()[0])
"""


def _bound_host(family: str, **env_overrides) -> str:
    """Where a wildcard bind() lands in a child with the shim preloaded and the given ROS environment."""
    assert SHIM.exists(), f"{SHIM} is missing: build ros_utils (catkin build ros_utils)"
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_IP", "ROS_HOSTNAME")}
    env.update(LD_PRELOAD=str(SHIM), **env_overrides)
    child = subprocess.Popen([sys.executable, "-c", _BIND, family], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = child.communicate(timeout=120)
    finally:
        testing.stop_process_tree(child)
    assert child.returncode == 0, err
    return out.strip()


@pytest.mark.parametrize("env_overrides", [{"ROS_IP": "127.0.0.1"}, {"ROS_IP": "127.0.1.1"}, {"ROS_IP": "::1"},
                                           {"ROS_HOSTNAME": "localhost"}], ids=lambda e: "=".join(*e.items()))
def test_shim_makes_a_wildcard_bind_loopback_under_a_loopback_ros_ip(env_overrides):
    assert _bound_host("4", **env_overrides) == "127.0.0.1"


@pytest.mark.parametrize("env_overrides", [{"ROS_IP": "192.0.2.1"}, {"ROS_HOSTNAME": "cell.example"}, {}],
                         ids=["ROS_IP=192.0.2.1", "ROS_HOSTNAME=cell.example", "unset"])
def test_shim_leaves_a_wildcard_bind_alone_otherwise(env_overrides):
    assert _bound_host("4", **env_overrides) == "0.0.0.0"


@pytest.mark.skipif(not socket.has_ipv6, reason="no IPv6 sockets here")
def test_shim_makes_the_ipv6_wildcard_loopback():
    assert _bound_host("6", ROS_IP="127.0.0.1") == "::1"
    assert _bound_host("6", ROS_IP="192.0.2.1") == "::"
