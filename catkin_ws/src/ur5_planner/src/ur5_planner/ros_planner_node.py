"""The planner node's ROS side (``scripts/planner_node``): ~set_planning_scene and ~plan over ur5_planner.

The scene starts as the world file's table and obstacles; the first ~set_planning_scene replaces it, and from then
on the client's scene is the only source (the node never reads the simulator's ground truth). Planning runs in the
service thread, never in a topic callback; one lock keeps a scene update from changing the scene during a plan.
"""
from __future__ import annotations

import threading

import numpy as np


class PlannerNode:
    """Built after ``rospy.init_node``: parameters, the scene, the planner, /joint_states and the services."""

    def __init__(self):
        import rospy
        from ros_utils.params import from_ros_params
        from rovi_msgs.srv import PlanTrajectory, SetPlanningScene

        import ur5_planner as up
        from ur5_planner.ros_adapter import ARM_JOINT_NAMES

        self.joint_names = list(rospy.get_param("~joint_names", list(ARM_JOINT_NAMES)))
        if len(self.joint_names) != 6:
            raise ValueError(f"~joint_names: expected the 6 arm joint names, got {self.joint_names}")
        self.scene = up.PlanningScene.from_world(config=from_ros_params(up.SceneConfig, "~scene"))
        self.planner = up.MotionPlanner(self.scene, from_ros_params(up.PlannerConfig, "~planner"))
        self.scene_key = ("", 0)        # (scene_id, version) of the client's scene in use (the world file's: "", 0)
        self.lock = threading.Lock()
        # /joint_states only while a request without start_q_rad waits for one: at a high real-time factor the
        # simulator sends thousands a second, and the orchestrator always gives the start
        self.joint_state_timeout_s = float(rospy.get_param("~joint_state_timeout_s", 5.0))
        rospy.Service("~set_planning_scene", SetPlanningScene, self.on_set_planning_scene)
        rospy.Service("~plan", PlanTrajectory, self.on_plan)
        rospy.loginfo("planner: ready (objects %s from the world file until ~set_planning_scene)",
                      self.scene.object_names())

    def _current_q(self) -> np.ndarray:
        import rospy
        from sensor_msgs.msg import JointState

        from ur5_planner import InvalidInputError

        try:
            msg = rospy.wait_for_message("/joint_states", JointState, timeout=self.joint_state_timeout_s)
        except rospy.ROSException as error:
            raise InvalidInputError(f"no start_q_rad given and no /joint_states within "
                                    f"{self.joint_state_timeout_s} s") from error
        index = {n: i for i, n in enumerate(msg.name)}
        missing = [n for n in self.joint_names if n not in index]
        if missing:
            raise InvalidInputError(f"/joint_states has no {missing} (~joint_names {self.joint_names})")
        return np.array([msg.position[index[n]] for n in self.joint_names])

    def on_set_planning_scene(self, req):
        import rospy
        from rovi_msgs.srv import SetPlanningSceneResponse

        from ur5_planner import InvalidInputError
        from ur5_planner.ros_adapter import from_scene_request
        from ur5_planner.scene_state import apply

        try:
            state = from_scene_request(req)
            with self.lock:
                apply(self.scene, state)
                self.scene_key = (state.scene_id, state.version)
        except (InvalidInputError, ValueError) as error:
            rospy.logwarn("planner: ~set_planning_scene refused: %s", error)
            return SetPlanningSceneResponse(success=False, message=str(error))
        rospy.logdebug("planner: scene %s version %d: %s", state.scene_id, state.version, self.scene.object_names())
        return SetPlanningSceneResponse(success=True, message=f"{len(state.objects)} objects")

    def on_plan(self, req):
        import rospy
        from rovi_msgs.srv import PlanTrajectoryResponse

        from ur5_planner import InvalidInputError, PlanStatus
        from ur5_planner.ros_adapter import goal_from_request, to_plan_response

        try:
            with self.lock:
                start = np.asarray(req.start_q_rad, dtype=float) if req.start_q_rad else self._current_q()
                goal = goal_from_request(req, self.scene.world_T_base)
                result = self.planner.plan(start, goal, planner=req.planner or None,
                                           max_planning_time_s=req.max_planning_time_s or None,
                                           planning_attempts=req.planning_attempts or None)
                scene_id, version = self.scene_key
        except (InvalidInputError, ValueError) as error:
            rospy.logwarn("planner: bad ~plan request: %s", error)
            return PlanTrajectoryResponse(success=False, invalid_request=True, status=int(PlanStatus.ABORT),
                                          status_name=PlanStatus.ABORT.name,
                                          message=f"bad request: {error}", scene_id=self.scene_key[0],
                                          scene_version=self.scene_key[1])
        return to_plan_response(result, self.joint_names, rospy.Time.now(), scene_id, version)


def main() -> None:
    import rospy

    rospy.init_node("planner")
    PlannerNode()
    rospy.spin()
