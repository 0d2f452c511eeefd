"""ROS conversions for ur5_planner: trajectories, plan requests and results, planning scenes (message modules only;
no rospy, no master needed). The node (``ros_planner_node``) and the client (``ros_client``) share them, so both
ends read and write the same fields."""
from __future__ import annotations

import re
from typing import Optional, Sequence

import numpy as np
import ur5_description
from ros_utils import transforms as tf

from .exceptions import InvalidInputError
from .plan_types import JointGoal, PlanResult, PlanStatus, PoseGoal
from .scene import Attachment
from .scene_state import SceneObjectState, SceneState
from .timing import Trajectory

ARM_JOINT_NAMES = ur5_description.ARM_JOINT_NAMES      # robot.yaml, the one source
BASE_FRAME = "link0"
# ~set_planning_scene's limits (docs/CONTRACTS.md "Limits"): a cell has a handful of objects; each one costs
# collision checks in every plan, so a scene beyond these is a client's bug, refused before anything changes
MAX_SCENE_OBJECTS = 256
MAX_ALLOWED_PAIRS = 4096
OBJECT_NAME_RE = re.compile(r"[A-Za-z0-9_]{1,64}")


def to_joint_trajectory(trajectory: Trajectory, joint_names=ARM_JOINT_NAMES, frame_id: str = "world",
                        stamp=None):
    """trajectory_msgs/JointTrajectory with one point per sample (positions, velocities, accelerations)."""
    import genpy
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.joint_names = list(joint_names)
    for t, q, qd, qdd in zip(trajectory.t_s, trajectory.q_rad, trajectory.qd_rad_s, trajectory.qdd_rad_s2):
        msg.points.append(JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist(),
                                               accelerations=qdd.tolist(),
                                               time_from_start=genpy.Duration.from_sec(float(t))))
    return msg


def from_joint_trajectory(msg, method: str = "message", joint_names: Optional[Sequence[str]] = None) -> Trajectory:
    """Trajectory from a JointTrajectory (missing velocities/accelerations become zeros); with ``joint_names`` its
    columns are put in that order (InvalidInputError when the message has other joints)."""
    t = np.array([p.time_from_start.to_sec() for p in msg.points], dtype=float)
    q = np.array([p.positions for p in msg.points], dtype=float).reshape(len(msg.points), -1)

    def column(name):
        rows = [getattr(p, name) for p in msg.points]
        return np.array(rows, dtype=float) if all(len(r) == q.shape[1] for r in rows) else np.zeros_like(q)

    qd, qdd = column("velocities"), column("accelerations")
    if joint_names is not None and list(joint_names) != list(msg.joint_names):
        if sorted(joint_names) != sorted(msg.joint_names):
            raise InvalidInputError(f"trajectory joints {list(msg.joint_names)} are not {list(joint_names)}")
        order = [list(msg.joint_names).index(n) for n in joint_names]
        q, qd, qdd = q[:, order], qd[:, order], qdd[:, order]
    return Trajectory(t, q, qd, qdd, method)


# ---- plans ----------------------------------------------------------------------------------------------------
def to_plan_request(start_q_rad, goal, planner: Optional[str] = None, max_planning_time_s: Optional[float] = None,
                    planning_attempts: Optional[int] = None):
    """rovi_msgs/PlanTrajectoryRequest for MotionPlanner.plan's arguments (a PoseGoal goes in the base frame)."""
    from rovi_msgs.srv import PlanTrajectoryRequest

    req = PlanTrajectoryRequest(planner=planner or "", max_planning_time_s=float(max_planning_time_s or 0.0),
                                planning_attempts=int(planning_attempts or 0))
    req.start_q_rad = [] if start_q_rad is None else np.asarray(start_q_rad, dtype=float).tolist()
    if isinstance(goal, JointGoal):
        req.goal_q_rad = np.asarray(goal.q_rad, dtype=float).tolist()
    elif isinstance(goal, PoseGoal):
        goal.to_core()                                         # validates it here, as MotionPlanner.plan would
        req.goal_tcp.header.frame_id = BASE_FRAME
        req.goal_tcp.pose = tf.to_pose_msg(goal.base_T_tcp)
        req.position_tolerance_m = [float(v) for v in goal.position_tolerance_m]
        req.orientation_tolerance_rad = [float(v) for v in goal.orientation_tolerance_rad]
    else:
        raise InvalidInputError(f"goal must be a JointGoal or a PoseGoal, got {type(goal).__name__}")
    return req


def goal_from_request(req, world_T_base: np.ndarray):
    """The JointGoal or PoseGoal (base frame) of a PlanTrajectoryRequest."""
    if req.goal_q_rad:
        return JointGoal(np.asarray(req.goal_q_rad, dtype=float))
    frame = req.goal_tcp.header.frame_id
    T = tf.from_pose_msg(req.goal_tcp.pose, "goal_tcp.pose")
    if frame in ("", "world"):
        T = tf.invert(world_T_base) @ T
    elif frame != BASE_FRAME:
        raise InvalidInputError(f"goal_tcp frame_id {frame!r}: use world or {BASE_FRAME}")
    return PoseGoal(T, tuple(req.position_tolerance_m) or (0.001,) * 3,
                    tuple(req.orientation_tolerance_rad) or (0.001, 0.001, 3.14))


def to_plan_response(result: PlanResult, joint_names=ARM_JOINT_NAMES, stamp=None, scene_id: str = "",
                     scene_version: int = 0):
    """rovi_msgs/PlanTrajectoryResponse carrying every field of a PlanResult but start_contacts (in the message)."""
    from rovi_msgs.srv import PlanTrajectoryResponse

    res = PlanTrajectoryResponse(success=result.success and result.trajectory is not None,
                                 status=int(result.status), status_name=result.status.name, message=result.message,
                                 planner=result.planner, path_length_rad=result.path_length_rad,
                                 planning_time_s=result.planning_time_s, goal_time_s=result.goal_time_s,
                                 simplify_time_s=result.simplify_time_s,
                                 parameterization_time_s=result.parameterization_time_s, attempts=result.attempts,
                                 roadmap_reused=result.roadmap_reused, roadmap_vertices=result.roadmap_vertices,
                                 scene_id=scene_id, scene_version=int(scene_version))
    res.path_q_rad = np.asarray(result.path_q_rad, dtype=float).ravel().tolist()
    if result.trajectory is not None:
        res.trajectory = to_joint_trajectory(result.trajectory, joint_names, stamp=stamp)
        res.trajectory_method, res.duration_s = result.trajectory.method, result.trajectory.duration_s
    return res


def from_plan_response(res, joint_names: Optional[Sequence[str]] = None) -> PlanResult:
    """The PlanResult of a PlanTrajectoryResponse (InvalidInputError for a request the node called malformed)."""
    if res.invalid_request:
        raise InvalidInputError(f"planner node: {res.message}")
    path = np.asarray(res.path_q_rad, dtype=float)
    if path.size % 6:
        raise InvalidInputError(f"planner node: path_q_rad has {path.size} values, not a multiple of 6")
    trajectory = from_joint_trajectory(res.trajectory, res.trajectory_method, joint_names) \
        if res.trajectory.points else None
    return PlanResult(status=PlanStatus(res.status), message=res.message, planner=res.planner,
                      path_q_rad=path.reshape(-1, 6), trajectory=trajectory, planning_time_s=res.planning_time_s,
                      goal_time_s=res.goal_time_s, simplify_time_s=res.simplify_time_s,
                      parameterization_time_s=res.parameterization_time_s, path_length_rad=res.path_length_rad,
                      attempts=res.attempts, roadmap_reused=res.roadmap_reused,
                      roadmap_vertices=res.roadmap_vertices)


# ---- planning scenes ------------------------------------------------------------------------------------------
def to_scene_request(state: SceneState):
    """rovi_msgs/SetPlanningSceneRequest of a SceneState."""
    from rovi_msgs.msg import SceneObject
    from rovi_msgs.srv import SetPlanningSceneRequest

    req = SetPlanningSceneRequest(finger_opening_m=float(state.finger_opening_m), padding_m=float(state.padding_m),
                                  world_T_base=tf.to_pose_msg(state.world_T_base), scene_id=state.scene_id,
                                  version=int(state.version))
    for o in state.objects:
        msg = SceneObject(name=o.name, model_type=o.model_type, pose=tf.to_pose_msg(o.world_T_obj))
        if o.attachment is not None:
            msg.attached, msg.link = True, o.attachment.link
            msg.touch_links = list(o.attachment.touch_links)
            msg.attach_q_rad = np.asarray(o.attachment.q_rad, dtype=float).tolist()
        req.objects.append(msg)
    req.allowed_first = [a for a, _ in state.allowed_pairs]
    req.allowed_second = [b for _, b in state.allowed_pairs]
    return req


def from_scene_request(req) -> SceneState:
    """The SceneState of a SetPlanningSceneRequest (InvalidInputError for malformed fields or a scene beyond
    ``MAX_SCENE_OBJECTS`` objects, ``MAX_ALLOWED_PAIRS`` pairs or object names not ``[A-Za-z0-9_]{1,64}``)."""
    if len(req.objects) > MAX_SCENE_OBJECTS:
        raise InvalidInputError(f"{len(req.objects)} objects, more than the limit of {MAX_SCENE_OBJECTS}")
    if len(req.allowed_first) > MAX_ALLOWED_PAIRS:
        raise InvalidInputError(f"{len(req.allowed_first)} allowed pairs, more than the limit of {MAX_ALLOWED_PAIRS}")
    for o in req.objects:
        if not OBJECT_NAME_RE.fullmatch(o.name):
            shown = o.name[:80] + "..." if len(o.name) > 80 else o.name
            raise InvalidInputError(f"object name {shown!r}: 1 to 64 letters, digits or '_'")
    if len(req.allowed_first) != len(req.allowed_second):
        raise InvalidInputError(f"allowed_first has {len(req.allowed_first)} names, allowed_second "
                                f"{len(req.allowed_second)}")
    objects = []
    for o in req.objects:
        pose = tf.from_pose_msg(o.pose, f"object {o.name!r} pose")
        attachment = Attachment(o.link, tuple(o.touch_links), np.asarray(o.attach_q_rad, dtype=float)) \
            if o.attached else None
        objects.append(SceneObjectState(o.name, o.model_type, pose, attachment))
    pairs = tuple(sorted((min(a, b), max(a, b)) for a, b in zip(req.allowed_first, req.allowed_second)))
    return SceneState(tuple(objects), pairs, req.finger_opening_m, req.padding_m,
                      tf.from_pose_msg(req.world_T_base, "world_T_base"), int(req.version), req.scene_id)
