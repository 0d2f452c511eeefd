"""ur5_planner: collision-aware OMPL planning, time-optimal trajectories and reachability for the UR5 + WSG50.

- ``PlanningScene`` (``scene.py``): URDF collision primitives of the robot, workcell models, attach/detach,
  allowed collisions, ``is_valid`` / ``check_batch`` / ``contacts``;
- ``MotionPlanner`` (``planner.py``): OMPL planners by name, joint or TCP-pose goals, ``PlanResult`` with a
  ``PlanStatus``, the path and a time-parameterised ``Trajectory`` (``timing.py``);
- ``get_tcp_given_pose`` and the grasps ``T_SIDE`` / ``T_TOP`` (``grasp.py``); ``reachability`` (report §3.1).
- ``grasp_synthesis``: side grasps generated from a model's shape (antipodal pairs for the WSG50), imported on use.
- ``scene_state``: a scene as plain data (``snapshot`` / ``apply``), to copy it into the planner node.
No rospy here: the ROS conversions live in ``ur5_planner.ros_adapter``, the node in ``ros_planner_node`` and its
client (``RemotePlanner``) in ``ros_client``.
"""
from .exceptions import (InvalidInputError, NoIkError, PlannerUnavailableError, UnknownPlannerError, UrdfError,
                         Ur5PlannerError)
from .scene import GRIPPER_LINKS, HOME_Q_RAD, Attachment, PlanningScene, SceneConfig
from .planner import (JointGoal, MotionPlanner, PlannerConfig, PlanResult, PlanStatus, PoseGoal, check_planner,
                      is_roadmap_planner, planner_names, planner_params)
from .timing import Trajectory, blend_corners, linear_trajectory, time_parameterize, time_parameterize_dense
from .grasp import EE_T_TCP, GRASPS, PICK_OFFSET, T_SIDE, T_TOP, get_tcp_given_pose, obj_T_ee
from .reachability import count_reachable, reachability_grid
