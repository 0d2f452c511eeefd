"""The planner node end to end on a private roscore, through ur5_planner.ros_client.RemotePlanner: the remote plan
in the client's scene behaves as the in-process plan (same config and seed), the scene follows the client's changes
(obstacle, attached object, detach, a scene pushed by someone else), pose goals, /joint_states starts, joint names and bad requests."""
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

rospy = pytest.importorskip("rospy")
from ros_utils.testing import LoopbackRoscore, stop_process_tree  # noqa: E402
from ros_utils.transforms import make_transform  # noqa: E402

import ur5_planner as up  # noqa: E402

NODE = Path(__file__).resolve().parents[1] / "scripts" / "planner_node"
HOME = up.HOME_Q_RAD
GOAL_Q = np.array([2.4, -1.2, 1.2, 1.57, 1.57, 0.3])
Q_HELD_HITS_CRATE = np.array([1.019, -1.292, 1.707, 1.004, 1.833, -0.581])   # the held carton in the crate
UR_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
             "wrist_3_joint"]
CONFIG = dict(planner="RRTConnect", seed=7, max_planning_time_s=5.0, log_level="error")


def _client_scene():
    """The world file's scene (the node's start) minus the mug plus a carton across the straight line home-goal."""
    scene = up.PlanningScene.from_world()
    scene.remove_object("mug1")
    scene.add_model("milk2", "milk", make_transform((0.148, 0.85, 0.864)))
    return scene


@pytest.fixture(scope="module")
def node():
    with LoopbackRoscore():
        args = [f"_planner/{k}:={v}" for k, v in CONFIG.items()]
        process = subprocess.Popen([sys.executable, str(NODE), "__name:=planner", f"_joint_names:={UR_JOINTS}",
                                    *args], env=dict(os.environ), stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            rospy.init_node("planner_checker", anonymous=True, disable_signals=True)
            yield
        finally:
            stop_process_tree(process, first_signal=signal.SIGINT)


def _local(scene):
    return up.MotionPlanner(scene, up.PlannerConfig(**CONFIG))


def _assert_free_plan(result, local, start, goal_q=None):
    assert result.status == up.PlanStatus.EXACT, result.message
    np.testing.assert_allclose(result.path_q_rad[0], start, atol=1e-9)
    if goal_q is not None:
        np.testing.assert_allclose(result.path_q_rad[-1], goal_q, atol=1e-9)
    assert local.check_path(result.path_q_rad), "the remote path collides in the client's scene"
    assert local.trajectory_is_valid(result.trajectory)
    assert result.trajectory.within_limits(local.config.max_velocity_rad_s, local.config.max_acceleration_rad_s2,
                                           1e-6)


def test_remote_plans_behave_as_in_process_plans_in_the_clients_scene(node):
    from ur5_planner.ros_client import RemotePlanner

    scene = _client_scene()
    local = _local(scene)
    remote = RemotePlanner("/planner", timeout_wall_s=60.0, scene=scene, joint_names=UR_JOINTS)
    assert not local.check_path(np.array([HOME, GOAL_Q])), "the carton must block the straight line"
    in_process, over_ros = local.plan(HOME, up.JointGoal(GOAL_Q)), remote.plan(HOME, up.JointGoal(GOAL_Q))
    _assert_free_plan(in_process, local, HOME, GOAL_Q)
    _assert_free_plan(over_ros, local, HOME, GOAL_Q)
    assert over_ros.planner == "RRTConnect" and over_ros.trajectory.t_s[0] == 0.0
    assert over_ros.path_length_rad > np.linalg.norm(GOAL_Q - HOME)     # around the carton
    assert not remote.sync_scene(), "an unchanged scene is not pushed again"

    # a goal inside the carton: invalid in the client's scene, so at the node as well
    q_in_carton = next(q for q in np.linspace(HOME, GOAL_Q, 201) if not scene.is_valid(q))
    assert local.plan(HOME, up.JointGoal(q_in_carton)).status == up.PlanStatus.INVALID_GOAL
    assert remote.plan(HOME, up.JointGoal(q_in_carton)).status == up.PlanStatus.INVALID_GOAL
    # another client pushes another scene (as a restarted node would have): the client notices and pushes its own
    assert RemotePlanner("/planner").sync_scene(up.PlanningScene.from_world())
    assert remote.plan(HOME, up.JointGoal(q_in_carton)).status == up.PlanStatus.INVALID_GOAL

    # an attached carton: a goal where only the held carton hits the crate is invalid, then valid once released
    tcp = scene.link_poses(HOME)["tcp"]
    scene.add_model("milk1", "milk", tcp @ make_transform((0.0, 0.0, -0.10)))
    scene.attach("milk1", HOME)
    assert {"crate1", "milk1"} <= {n for c in scene.contacts(Q_HELD_HITS_CRATE) for n in c[:2]}
    assert remote.plan(HOME, up.JointGoal(Q_HELD_HITS_CRATE)).status == up.PlanStatus.INVALID_GOAL
    q_release = HOME.copy()
    q_release[0] += 1.2          # put it down away from the arm's path
    scene.detach("milk1", q_release)
    scene.remove_object("milk1")
    assert scene.is_valid(Q_HELD_HITS_CRATE)
    _assert_free_plan(remote.plan(HOME, up.JointGoal(Q_HELD_HITS_CRATE)), local, HOME, Q_HELD_HITS_CRATE)


def test_pose_goals_joint_state_starts_and_joint_names(node):
    from geometry_msgs.msg import PoseStamped
    from rovi_msgs.srv import PlanTrajectory
    from sensor_msgs.msg import JointState
    from ur5_planner.ros_client import RemotePlanner

    scene = _client_scene()
    local = _local(scene)
    remote = RemotePlanner("/planner")
    assert remote.sync_scene(scene) and not remote.sync_scene(scene)    # pushed once, then kept in sync by plan
    base_T_tcp = local.base_T_tcp(GOAL_Q)
    result = remote.plan(HOME, up.PoseGoal(base_T_tcp, (0.001,) * 3, (0.001, 0.001, 0.001)))
    _assert_free_plan(result, local, HOME)
    np.testing.assert_allclose(local.base_T_tcp(result.path_q_rad[-1])[:3, 3], base_T_tcp[:3, 3], atol=1e-3)

    publisher = rospy.Publisher("/joint_states", JointState, queue_size=1, latch=True)
    start = HOME + 0.05
    publisher.publish(JointState(name=UR_JOINTS[::-1], position=start[::-1].tolist()))   # any order, by name
    plan = rospy.ServiceProxy("/planner/plan", PlanTrajectory)
    deadline = rospy.Time.now() + rospy.Duration(30.0)
    while True:    # until the node has a /joint_states message
        reply = plan(goal_q_rad=GOAL_Q.tolist())
        if not reply.invalid_request or rospy.Time.now() > deadline:
            break
        rospy.sleep(0.1)
    assert reply.success, reply.message
    assert list(reply.trajectory.joint_names) == UR_JOINTS
    np.testing.assert_allclose(reply.path_q_rad[:6], start, atol=1e-9)

    goal = PoseStamped()
    goal.header.frame_id = "camera"
    goal.pose.orientation.w = 1.0
    bad = plan(start_q_rad=HOME.tolist(), goal_tcp=goal)
    assert bad.invalid_request and not bad.success and bad.status == up.PlanStatus.ABORT
    with pytest.raises(up.UnknownPlannerError):
        remote.plan(HOME, up.JointGoal(GOAL_Q), planner="NoSuchPlanner")
    with pytest.raises(up.InvalidInputError):
        remote.plan(HOME[:5], up.JointGoal(GOAL_Q))


def test_goal_equal_to_start_and_out_of_range_requests_over_the_wire(node):
    """The node returns the library's stationary trajectory for goal == start, and invalid_request (with the
    range in the message) for a planning budget or q outside its limits; its scene is untouched by either."""
    from rovi_msgs.srv import PlanTrajectory, SetPlanningScene
    from ur5_planner.ros_adapter import to_scene_request
    from ur5_planner.scene_state import snapshot

    plan = rospy.ServiceProxy("/planner/plan", PlanTrajectory)
    same = plan(start_q_rad=HOME.tolist(), goal_q_rad=HOME.tolist())
    assert same.success and same.status == up.PlanStatus.EXACT, same.message
    assert same.trajectory_method == "stationary" and len(same.trajectory.points) == 2
    np.testing.assert_allclose(same.trajectory.points[-1].positions, HOME, atol=1e-9)
    scene_key = (same.scene_id, same.scene_version)
    for kwargs, match in ((dict(max_planning_time_s=1e9), "(0, 60]"), (dict(max_planning_time_s=float("nan")),
                                                                          "(0, 60]"),
                          (dict(planning_attempts=100000), "[1, 64]"),
                          (dict(start_q_rad=[float("nan")] * 6), "NaN"), (dict(goal_q_rad=[0.0] * 7), "6 joint")):
        request = dict(start_q_rad=HOME.tolist(), goal_q_rad=GOAL_Q.tolist())
        request.update(kwargs)
        reply = plan(**request)
        assert reply.invalid_request and not reply.success and match in reply.message, (kwargs, reply.message)
        assert (reply.scene_id, reply.scene_version) == scene_key
    req = to_scene_request(snapshot(_client_scene()))
    req.objects[0].name = "x" * 100_000
    refused = rospy.ServiceProxy("/planner/set_planning_scene", SetPlanningScene)(req)
    assert not refused.success and "1 to 64 letters" in refused.message and len(refused.message) < 400
    assert (plan(start_q_rad=HOME.tolist(), goal_q_rad=HOME.tolist()).scene_version) == scene_key[1]
