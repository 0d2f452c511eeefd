"""Python client of the planner node (imports rospy: for nodes only, e.g. the orchestrator).

    planner = RemotePlanner("/planner", scene=motion.scene)     # pushes the caller's scene whenever it changed
    result = planner.plan(q_start, ur5_planner.JointGoal(q_goal))   # the same PlanResult as MotionPlanner.plan

Outcomes are ``PlanResult`` statuses as in process; a malformed request raises ``InvalidInputError`` (an unknown
planner ``UnknownPlannerError``) before anything is sent, and a node that cannot be reached ``PlannerUnavailableError``.
"""
from __future__ import annotations

import dataclasses
import uuid
import weakref
from typing import Optional, Sequence, Union

from .exceptions import InvalidInputError, PlannerUnavailableError
from .plan_types import JointGoal, PlanResult, PoseGoal, check_planner
from .scene import PlanningScene, _q


class RemotePlanner:
    """``~plan`` and ``~set_planning_scene`` of the planner node under ``ns`` (waited for up to ``timeout_wall_s``).

    ``scene``: if given, every ``plan`` first pushes it (``sync_scene``) when its version changed since the last
    push, so the node plans in the caller's scene (without it, the scene last pushed with ``sync_scene`` is kept in
    sync the same way). ``joint_names``: the column order of the returned trajectories
    (default: the node's ``~joint_names`` order, which is the arm's kinematic order)."""

    def __init__(self, ns: str = "/planner", timeout_wall_s: float = 60.0, scene: Optional[PlanningScene] = None,
                 joint_names: Optional[Sequence[str]] = None):
        import rospy
        from rovi_msgs.srv import PlanTrajectory, SetPlanningScene

        self.ns = ns.rstrip("/")
        self.scene = scene
        self.joint_names = list(joint_names) if joint_names is not None else None
        self._pushed = (None, None)    # (weak reference to the scene, its version) of the last push
        self._id = f"{rospy.get_name()}/{uuid.uuid4().hex[:12]}"    # this client, in the scene ids it pushes
        names = {"plan": f"{self.ns}/plan", "set_planning_scene": f"{self.ns}/set_planning_scene"}
        for name in names.values():
            try:
                rospy.wait_for_service(name, timeout=timeout_wall_s)
            except rospy.ROSException as error:
                raise PlannerUnavailableError(f"RemotePlanner: no service {name} within {timeout_wall_s} s") \
                    from error
        self._plan = rospy.ServiceProxy(names["plan"], PlanTrajectory, persistent=False)
        self._set_scene = rospy.ServiceProxy(names["set_planning_scene"], SetPlanningScene, persistent=False)

    def _call(self, proxy, request):
        import rospy

        try:
            return proxy(request)
        except (rospy.ServiceException, rospy.ROSException) as error:
            raise PlannerUnavailableError(f"RemotePlanner: {proxy.resolved_name}: {error}") from error

    def _scene_id(self, scene: PlanningScene) -> str:
        return f"{self._id}/{id(scene)}"

    def sync_scene(self, scene: Optional[PlanningScene] = None, force: bool = False) -> bool:
        """Push ``scene`` (default: the constructor's) to the node when it is another scene or its version
        changed since the last push (or ``force``). Returns whether it pushed."""
        from .ros_adapter import to_scene_request
        from .scene_state import snapshot

        scene = scene if scene is not None else self.scene
        if scene is None:
            raise InvalidInputError("sync_scene: no scene given and none set in the constructor")
        pushed, version = self._pushed
        if not force and pushed is not None and pushed() is scene and version == scene.version:
            return False
        version = int(scene.version)
        state = dataclasses.replace(snapshot(scene), scene_id=self._scene_id(scene))
        reply = self._call(self._set_scene, to_scene_request(state))
        if not reply.success:
            raise InvalidInputError(f"planner node refused the scene: {reply.message}")
        self._pushed = (weakref.ref(scene), version)
        return True

    def plan(self, q_start, goal: Union[JointGoal, PoseGoal], planner: Optional[str] = None,
             max_planning_time_s: Optional[float] = None, planning_attempts: Optional[int] = None) -> PlanResult:
        """MotionPlanner.plan on the node, in the client's scene: the constructor's, else the one last pushed with
        ``sync_scene``; it is pushed first when it changed, and again when the node answers from another scene."""
        from .ros_adapter import from_plan_response, to_plan_request

        if planner:
            check_planner(planner)
        start = None if q_start is None else _q(q_start, "q_start")
        request = to_plan_request(start, goal, planner, max_planning_time_s, planning_attempts)
        scene = self.scene if self.scene is not None else (self._pushed[0]() if self._pushed[0] else None)
        if scene is not None:
            self.sync_scene(scene)
        reply = self._call(self._plan, request)
        if scene is not None and (reply.scene_id, reply.scene_version) != (self._scene_id(scene), scene.version):
            # the node planned in another scene (it restarted, or another client pushed one): push ours, plan again
            self.sync_scene(scene, force=True)
            reply = self._call(self._plan, request)
        return from_plan_response(reply, self.joint_names)
