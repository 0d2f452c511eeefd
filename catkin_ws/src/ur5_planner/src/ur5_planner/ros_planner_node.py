"""The planner node's logic (``scripts/planner_node``): serves ~plan (rovi_msgs/PlanTrajectory) with ur5_planner.

Imports rospy and the message modules only when a node is built (never at import).
"""
import numpy as np


def make_planner_node():
    """Build the node (after ``rospy.init_node``): parameters, the scene, the planner, /joint_states and ~plan."""
    import rospy
    from ros_utils.params import from_ros_params
    from ros_utils.transforms import from_pose_msg, invert
    from rovi_msgs.srv import GetModelState, GetWorldProperties, PlanTrajectory, PlanTrajectoryResponse
    from sensor_msgs.msg import JointState
    import ur5_planner as up
    from ur5_planner.ros_adapter import ARM_JOINT_NAMES, to_joint_trajectory
    from ur5_planner.scene import model_type_of

    class PlannerNode:
        def __init__(self):
            self.scene_source = rospy.get_param("~scene_source", "world")
            scene_config = from_ros_params(up.SceneConfig, "~scene")
            self.scene = up.PlanningScene.from_world(config=scene_config)
            self.planner = up.MotionPlanner(self.scene, from_ros_params(up.PlannerConfig, "~planner"))
            self.joint_state = None
            rospy.Subscriber("/joint_states", JointState, self._on_joint_state, queue_size=1)
            if self.scene_source == "sim":
                self.update_scene()
            rospy.Service("~plan", PlanTrajectory, self.on_plan)
            rospy.loginfo("planner_node: ready (objects %s)", self.scene.object_names())

        def _on_joint_state(self, msg):
            self.joint_state = msg        # stored only; converted when a request needs it

        def update_scene(self):
            get_world = rospy.ServiceProxy("/sim/get_world_properties", GetWorldProperties)
            get_state = rospy.ServiceProxy("/sim/get_model_state", GetModelState)
            for name in get_world().model_names:
                model_type = model_type_of(name)
                if model_type in up.scene.NON_COLLISION_MODELS:
                    continue
                pose = from_pose_msg(get_state(name, "world").pose)
                if name in self.scene.object_names():
                    if name not in self.scene.attached_objects():
                        self.scene.move_object(name, pose)
                else:
                    self.scene.add_model(name, model_type, pose)

        def _current_q(self):
            if self.joint_state is None:
                raise ValueError("no /joint_states received yet and no start_q given")
            index = {n: i for i, n in enumerate(self.joint_state.name)}
            return np.array([self.joint_state.position[index[n]] for n in ARM_JOINT_NAMES])

        def on_plan(self, req):
            response = PlanTrajectoryResponse()
            try:
                if req.update_scene and self.scene_source == "sim":
                    self.update_scene()
                start = np.array(req.start_q) if req.start_q else self._current_q()
                if req.goal_q:
                    goal = up.JointGoal(np.array(req.goal_q))
                else:
                    T = from_pose_msg(req.goal_tcp.pose)
                    if req.goal_tcp.header.frame_id in ("", "world"):
                        T = invert(self.scene.world_T_base) @ T
                    elif req.goal_tcp.header.frame_id != "link0":
                        raise ValueError(f"goal_tcp frame_id {req.goal_tcp.header.frame_id!r}: use world or link0")
                    goal = up.PoseGoal(T, tuple(req.position_tolerance) or (0.001,) * 3,
                                       tuple(req.orientation_tolerance) or (0.001, 0.001, 3.14))
                result = self.planner.plan(start, goal, planner=req.planner or None,
                                           max_planning_time_s=req.max_planning_time or None,
                                           planning_attempts=req.planning_attempts or None)
            except ValueError as error:
                response.status, response.status_name, response.message = -6, "ABORT", f"bad request: {error}"
                rospy.logwarn("planner_node: %s", response.message)
                return response
            response.success = result.success
            response.status, response.status_name = int(result.status), result.status.name
            response.message = result.message
            response.planning_time, response.path_length = result.planning_time_s, result.path_length_rad
            if result.trajectory is not None:
                response.trajectory = to_joint_trajectory(result.trajectory, stamp=rospy.Time.now())
                response.duration = result.trajectory.duration_s
            return response

    return PlannerNode()


def main() -> None:
    import rospy

    rospy.init_node("planner")
    make_planner_node()
    rospy.spin()
