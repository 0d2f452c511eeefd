"""ur5_planner's exceptions. Bad input raises a subclass of ValueError; planning outcomes are statuses."""


class Ur5PlannerError(Exception):
    """Base class of every ur5_planner error."""


class InvalidInputError(Ur5PlannerError, ValueError):
    """A malformed argument: wrong shape, NaN, unknown name, out-of-range value."""


class UnknownPlannerError(InvalidInputError):
    """A planner name that is not one of ``planner_names()``; the message lists the valid names."""


class UrdfError(InvalidInputError):
    """A URDF that cannot be turned into a collision model (the message names the file and element)."""


class NoIkError(Ur5PlannerError, RuntimeError):
    """A pose goal was requested but the package was built without ur5_dynamics' analytic IK."""


class PlannerUnavailableError(Ur5PlannerError, RuntimeError):
    """The planner node cannot be reached (no service, or the call failed): ur5_planner.ros_client."""
