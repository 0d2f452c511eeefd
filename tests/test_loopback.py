"""Every TCP listener of the ROS graph binds loopback (issue 12, item 6).

Launches ``pick_and_place.launch orchestrator:=false`` on a private master port, in the environment of
scripts/env.sh, then reads the machine's listeners (``ss -ltnp``, or /proc/net/tcp* and /proc/<pid>/fd where ss is
missing) and keeps those owned by the launch's process tree (roslaunch setsid's its nodes: the tree is read by
parent links), so that the machine's unrelated listeners are ignored.

Known limit: roscpp's XML-RPC port (xmlrpcpp's XmlRpcSocket::bind) binds INADDR_ANY whatever ROS_IP/ROS_HOSTNAME
say; only its TCPROS port follows ROS_IP. Those listeners (rosout, robot_state_publisher) are checked by a strict
xfail, so the day they bind loopback the suite says so.
"""
from __future__ import annotations

import ipaddress
import os
import re
import shutil
import signal
import subprocess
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
    """The master, every Python node's ports and the C++ nodes' TCPROS ports: 127.0.0.1 only."""
    exposed = [f"{graph['tree'][pid]} (pid {pid}) on {host}:{port}" for host, port, pid in _ours(graph)
               if not is_loopback(host) and not _is_roscpp_xmlrpc(graph, port, pid)]
    assert not exposed, "listeners of the graph not on loopback: " + "; ".join(exposed)


@pytest.mark.xfail(strict=True, reason="xmlrpcpp's XmlRpcSocket::bind always binds INADDR_ANY/in6addr_any "
                   "(roscpp XMLRPCManager::start); no ROS_IP/ROS_HOSTNAME value changes it")
def test_roscpp_xmlrpc_listeners_bind_loopback(graph):
    cpp = [(host, port, pid) for host, port, pid in _ours(graph) if _is_roscpp_xmlrpc(graph, port, pid)]
    assert cpp, "no roscpp node's XML-RPC listener found (rosout, robot_state_publisher)"
    exposed = [f"{graph['xmlrpc_ports'][port]} (pid {pid}) on {host}:{port}" for host, port, pid in cpp
               if not is_loopback(host)]
    assert not exposed, "roscpp XML-RPC listeners not on loopback: " + "; ".join(exposed)


def test_proc_reading_agrees_with_ss(graph):
    """The /proc fallback finds the same listeners of ours as ss (so the check holds where ss is missing)."""
    if not shutil.which("ss"):
        pytest.skip("ss is not installed: only the /proc reading is used")
    by_ss = {item for item in _ss_listeners() if item[2] in graph["tree"]}
    by_proc = {item for item in _proc_listeners() if item[2] in graph["tree"]}
    def normalise(items):  # ss spells the wildcard "*", "0.0.0.0" or "::"
        return {(port, pid, is_loopback(host)) for host, port, pid in items}
    assert normalise(by_ss) == normalise(by_proc)
