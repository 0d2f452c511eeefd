"""ros_utils.testing.LoopbackRoscore starts a private master and cleans up after itself."""
import os
import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from ros_utils import testing
from ros_utils.testing import LoopbackRoscore


def _processes_with_env(key: str, value: str) -> list[int]:
    """Pids (other than this one) whose environment has key=value: the processes started for one master.

    roslaunch hands its nodes the URI with a trailing slash, so both spellings count.
    """
    wanted, pids = {f"{key}={value}".encode(), f"{key}={value}/".encode()}, []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and int(entry.name) != os.getpid():
            try:
                if wanted & set((entry / "environ").read_bytes().split(b"\0")):
                    pids.append(int(entry.name))
            except OSError:  # gone, or not ours
                pass
    return pids


@pytest.mark.skipif(shutil.which("roscore") is None, reason="roscore is not installed")
def test_private_master_on_loopback():
    import rosgraph

    before = os.environ.get("ROS_MASTER_URI")
    roscore = LoopbackRoscore()
    with roscore as uri:
        assert uri.startswith("http://127.0.0.1:")
        assert os.environ["ROS_MASTER_URI"] == uri
        params = rosgraph.masterapi.Master("/probe", master_uri=uri).getParamNames()
        assert "/run_id" in params
        started = _processes_with_env("ROS_MASTER_URI", uri)
        assert len(started) >= 3, started  # roscore, rosmaster, rosout
    assert os.environ.get("ROS_MASTER_URI") == before
    # __exit__ returns only once every process of the tree has ended: no wall-clock wait here.
    assert {pid for pid, _ in roscore.stopped} >= set(started)
    assert not [identity for identity in roscore.stopped if testing.alive(identity)]
    assert _processes_with_env("ROS_MASTER_URI", uri) == []
    assert not testing.port_open(roscore.port)


def test_stop_process_tree_ends_children_in_their_own_sessions():
    # The shape of roscore: a parent whose child calls setsid (as roslaunch's nodes do) and ignores SIGTERM.
    script = textwrap.dedent("""
        import os, signal, subprocess, sys, time
        child = subprocess.Popen([sys.executable, "-c",
            "import signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); print('up', flush=True); "
            "time.sleep(600)"], start_new_session=True, stdout=sys.stdout)
        time.sleep(600)
    """)
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                              start_new_session=True)
    try:
        assert parent.stdout.readline().strip() == "up"
        tree = testing.process_tree(parent.pid)
        assert len(tree) == 2
        assert os.getpgid(tree[1][0]) != os.getpgid(parent.pid)  # killpg(parent) alone would miss it
        stopped = testing.stop_process_tree(parent, grace_s=2.0)
        assert set(tree) <= set(stopped)
        assert not [identity for identity in tree if testing.alive(identity)]
    finally:
        if parent.poll() is None:
            os.killpg(parent.pid, signal.SIGKILL)
            parent.wait()
        parent.stdout.close()


@pytest.mark.skipif(shutil.which("roscore") is None, reason="roscore is not installed")
def test_from_ros_params_reads_private_and_global_namespaces():
    import dataclasses

    # rospy.init_node can run once per process: do it in a child.
    script = textwrap.dedent("""
        import dataclasses, rospy
        from ros_utils.params import from_ros_params, ConfigError
        @dataclasses.dataclass
        class C:
            rate_hz: int = 1
            name: str = "x"
        rospy.init_node("params_probe")
        rospy.set_param("~rate_hz", 7)
        rospy.set_param("/other/name", "y")
        assert from_ros_params(C, "~").rate_hz == 7
        assert from_ros_params(C, "/other").name == "y"
        rospy.set_param("~rate_hz", "fast")
        try:
            from_ros_params(C, "~")
        except ConfigError as error:
            assert "params_probe" in str(error) and "rate_hz" in str(error), error
        else:
            raise AssertionError("a string rate_hz was accepted")
        print("OK")
    """)
    with LoopbackRoscore():
        child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True, start_new_session=True)
        try:
            out, err = child.communicate(timeout=300)  # a bound that ends on the child's exit
        finally:
            testing.stop_process_tree(child)
    assert child.returncode == 0 and "OK" in out, err


def test_stop_process_tree_on_a_child_in_our_group_signals_it_alone():
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])  # no session of its own
    assert os.getpgid(child.pid) == os.getpgid(0)
    stopped = testing.stop_process_tree(child)               # must not signal our own group (we are alive after)
    assert child.returncode == -signal.SIGTERM
    assert not [identity for identity in stopped if testing.alive(identity)]
