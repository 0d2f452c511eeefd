"""Exceptions of rovi_planner.

Bad arguments (fewer than two waypoints, non-rigid transforms, non-positive limits, a corner radius too large for its
segments, wrong array shapes) raise the built-in ValueError, with what was wrong and where. The classes below are for
expected outcomes that a caller asked to be turned into exceptions (JointTrajectoryResult.raise_for_status()) and for a
missing kinematics module.
"""


class RoviPlannerError(Exception):
    """Base class of rovi_planner's own exceptions."""


class KinematicsUnavailableError(RoviPlannerError, ImportError):
    """The ur5_dynamics module (analytic IK) needed for a joint-space conversion cannot be imported."""


class JointTrajectoryError(RoviPlannerError):
    """A Cartesian trajectory could not be turned into an executable joint trajectory."""


class UnreachableError(JointTrajectoryError):
    """Some samples of the trajectory have no IK solution within the joint limits."""


class JointVelocityLimitError(JointTrajectoryError):
    """The joint trajectory exceeds a joint velocity limit."""
