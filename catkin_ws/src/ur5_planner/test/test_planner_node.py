"""planner_node end to end on a private roscore: a joint goal and a pose goal through ~plan."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

rospy = pytest.importorskip("rospy")
from ros_utils.testing import LoopbackRoscore  # noqa: E402

NODE = Path(__file__).resolve().parents[1] / "scripts" / "planner_node"


def test_planner_node_serves_plans():
    from geometry_msgs.msg import PoseStamped
    from rovi_msgs.srv import PlanTrajectory

    with LoopbackRoscore():
        node = subprocess.Popen([sys.executable, str(NODE), "__name:=planner", "_planner/log_level:=error"],
                                env=dict(os.environ), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            rospy.init_node("planner_checker", anonymous=True)
            rospy.wait_for_service("/planner/plan", timeout=60.0)
            plan = rospy.ServiceProxy("/planner/plan", PlanTrajectory)
            home = [1.57, -1.57, 1.57, 1.57, 1.57, 0.0]
            reply = plan(planner="RRTConnect", start_q=home, goal_q=[2.4, -1.2, 1.2, 1.57, 1.57, 0.3])
            assert reply.success and reply.status == 0, reply.message
            assert reply.trajectory.joint_names[0] == "joint1"
            assert abs(reply.trajectory.points[-1].time_from_start.to_sec() - reply.duration) < 1e-6
            goal = PoseStamped()
            goal.header.frame_id = "world"
            goal.pose.position.x, goal.pose.position.y, goal.pose.position.z = 0.40, 1.05, 0.85
            goal.pose.orientation.w = 1.0
            reply = plan(planner="RRTConnect", start_q=home, goal_tcp=goal)
            assert reply.success, reply.message
            bad = plan(planner="NoSuchPlanner", start_q=home, goal_q=home)
            assert not bad.success and "valid planners" in bad.message
        finally:
            node.terminate()
            node.wait(timeout=10)
