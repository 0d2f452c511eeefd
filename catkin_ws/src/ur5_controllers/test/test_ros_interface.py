"""ur5_controllers.ros_interface without a master: its codes are control_msgs' and per-joint tolerances map by name."""
import numpy as np
import pytest
from control_msgs.msg import FollowJointTrajectoryResult as R, JointTolerance

from ur5_controllers import ros_interface
from ur5_controllers import trajectory as tj


def test_error_codes_are_control_msgs_codes():
    assert (tj.SUCCESSFUL, tj.INVALID_GOAL, tj.INVALID_JOINTS, tj.OLD_HEADER_TIMESTAMP, tj.PATH_TOLERANCE_VIOLATED,
            tj.GOAL_TOLERANCE_VIOLATED) == (R.SUCCESSFUL, R.INVALID_GOAL, R.INVALID_JOINTS, R.OLD_HEADER_TIMESTAMP,
                                            R.PATH_TOLERANCE_VIOLATED, R.GOAL_TOLERANCE_VIOLATED)
    assert tj.PREEMPTED not in (R.SUCCESSFUL, R.INVALID_GOAL, R.INVALID_JOINTS, R.OLD_HEADER_TIMESTAMP,
                                R.PATH_TOLERANCE_VIOLATED, R.GOAL_TOLERANCE_VIOLATED)


def test_tolerances_zero_keeps_the_default_negative_disables_and_names_map_to_the_controller_order():
    names = ["a", "b", "c"]
    msgs = [JointTolerance(name="c", position=0.2), JointTolerance(name="a", position=-1.0),
            JointTolerance(name="b", position=0.0)]
    out = ros_interface.tolerances(names, msgs, "position", [0.1, 0.1, 0.1])
    np.testing.assert_array_equal(out, [0.0, 0.1, 0.2])
    with pytest.raises(tj.TrajectoryError, match="unknown joint 'z'") as info:
        ros_interface.tolerances(names, [JointTolerance(name="z", position=0.1)], "position", [0.1] * 3)
    assert info.value.code == R.INVALID_JOINTS
