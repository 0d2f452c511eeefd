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
