"""scripts/env.sh: a free master port unless the user chose one, stable in the shell, loopback ROS_IP (issue 12)."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from pathlib import Path
from urllib.parse import urlparse

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Source twice, as a user re-sourcing after a build would, then once more in a child shell.
SCRIPT = (f'source "{ROOT}/scripts/env.sh"; echo "uri=$ROS_MASTER_URI ip=$ROS_IP host=${{ROS_HOSTNAME-unset}}"; '
          f'source "{ROOT}/scripts/env.sh"; echo "uri=$ROS_MASTER_URI"; '
          f'bash -c \'source "{ROOT}/scripts/env.sh"; echo "uri=$ROS_MASTER_URI"\'')


def _source_env_sh(**overrides) -> subprocess.CompletedProcess:
    env = {key: value for key, value in os.environ.items() if key not in ("ROS_MASTER_URI", "ROS_IP")}
    env.update(overrides)
    process = subprocess.Popen(["bash", "-c", SCRIPT], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert process.returncode == 0, stderr
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


@pytest.fixture
def port_11311_taken():
    """Something listens on 11311 (ours if it was free; otherwise whoever holds it already)."""
    sock = socket.socket()
    try:
        sock.bind(("127.0.0.1", 11311))
        sock.listen(1)
    except OSError:
        pass  # taken already: the case under test anyway
    yield
    sock.close()


def test_free_port_when_user_sets_none(port_11311_taken):
    completed = _source_env_sh(ROS_HOSTNAME="example.invalid")
    lines = completed.stdout.split()
    uris = [word[len("uri="):] for word in lines if word.startswith("uri=")]
    assert len(uris) == 3 and len(set(uris)) == 1, f"not stable within the shell: {uris}"
    uri = urlparse(uris[0])
    assert uri.scheme == "http" and uri.hostname == "127.0.0.1" and uri.port != 11311, uris[0]
    assert "ip=127.0.0.1" in lines and "host=unset" in lines, completed.stdout
    # Printed once, naming the URI and how to choose another.
    notes = [line for line in completed.stderr.splitlines() if line.startswith("ROS_MASTER_URI=")]
    assert notes == [f"ROS_MASTER_URI={uris[0]} (free port; set ROS_MASTER_URI to choose)"], completed.stderr
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", uri.port))  # free (nothing of ours holds it)


def test_keeps_the_users_master_uri():
    completed = _source_env_sh(ROS_MASTER_URI="http://127.0.0.1:23456")
    uris = [word for word in completed.stdout.split() if word.startswith("uri=")]
    assert uris == ["uri=http://127.0.0.1:23456"] * 3, completed.stdout
    assert "ROS_MASTER_URI=" not in completed.stderr, completed.stderr


def test_bare_roscore_serves_the_shells_uri(tmp_path):
    """roscore alone always takes 11311; env.sh's roscore gives it ROS_MASTER_URI's port, so rostopic agrees."""
    import rosgraph

    from ros_utils import testing

    uri = f"http://127.0.0.1:{testing.free_port()}"
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=str(tmp_path))
    process = subprocess.Popen(["bash", "-c", f'source "{ROOT}/scripts/env.sh" && roscore'], env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        master = rosgraph.Master("/env_sh_probe", master_uri=uri)
        for _ in range(600):  # polls until the master answers (at most ~5 min on a loaded machine)
            assert process.poll() is None, "roscore exited"
            try:
                master.getPid()
                break
            except Exception:  # not up yet
                time.sleep(0.5)
        assert master.getPid() > 0
    finally:
        testing.stop_process_tree(process, first_signal=signal.SIGINT)


def test_rosbash_functions_after_sourcing():
    """issue 14: roscd, rosls and rosed exist after `source scripts/env.sh`, and roscd finds a workspace package."""
    script = (f'source "{ROOT}/scripts/env.sh" 2>/dev/null; declare -F roscd rosls rosed roscp rospd; '
              f'roscd rovi_system && echo "pwd=$PWD"; rosls rovi_system/launch')
    env = {key: value for key, value in os.environ.items() if key not in ("ROS_PACKAGE_PATH",)}
    completed = subprocess.run(["bash", "-c", script], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, timeout=120, cwd="/")
    assert completed.returncode == 0, completed.stderr
    lines = completed.stdout.split()
    assert lines[:5] == ["roscd", "rosls", "rosed", "roscp", "rospd"], completed.stdout
    pwd = next(line for line in lines if line.startswith("pwd="))[len("pwd="):]
    assert Path(pwd).resolve() == (ROOT / "catkin_ws" / "src" / "rovi_system").resolve(), completed.stdout
    assert "workcell.launch" in lines, completed.stdout
