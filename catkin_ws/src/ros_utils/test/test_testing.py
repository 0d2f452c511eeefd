"""ros_utils.testing.LoopbackRoscore starts a private master and cleans up after itself."""
import os
import shutil

import pytest

from ros_utils.testing import LoopbackRoscore


@pytest.mark.skipif(shutil.which("roscore") is None, reason="roscore is not installed")
def test_private_master_on_loopback():
    import rosgraph

    before = os.environ.get("ROS_MASTER_URI")
    with LoopbackRoscore() as uri:
        assert uri.startswith("http://127.0.0.1:")
        assert os.environ["ROS_MASTER_URI"] == uri
        params = rosgraph.masterapi.Master("/probe", master_uri=uri).getParamNames()
        assert "/run_id" in params
    assert os.environ.get("ROS_MASTER_URI") == before
    with pytest.raises(Exception):
        rosgraph.Master("/probe", master_uri=uri).getPid()


@pytest.mark.skipif(shutil.which("roscore") is None, reason="roscore is not installed")
def test_from_ros_params_reads_private_and_global_namespaces():
    import dataclasses
    import subprocess
    import sys
    import textwrap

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
        completed = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert completed.returncode == 0 and "OK" in completed.stdout, completed.stderr
