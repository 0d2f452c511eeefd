"""Exceptions of rovi_vision. Expected outcomes (object not found) are result fields, not exceptions."""


class RoviVisionError(Exception):
    """Base class of rovi_vision's exceptions."""


class UnknownModelError(RoviVisionError, ValueError):
    """A model name that the model source does not know; the message lists the known models."""

    def __init__(self, name, known):
        self.name = name
        self.known = sorted(known)
        super().__init__(f"unknown model {name!r}; known models: {', '.join(self.known) or '(none)'}")


class ModelSourceError(RoviVisionError, RuntimeError):
    """The model source cannot provide clouds (e.g. rovi_models is not installed)."""


class EstimatorInputError(RoviVisionError, RuntimeError):
    """The pose-estimation node had no input for a request: ``code`` is rovi_msgs/EstimatePose's NO_INPUT (no
    cloud or image newer than asked within the timeout) or NO_TRANSFORM (no tf to the world frame)."""

    def __init__(self, code: int, message: str):
        self.code = code
        super().__init__(message)


class EstimatorUnavailableError(RoviVisionError, RuntimeError):
    """The pose-estimation node cannot be reached (no service, or the call failed): rovi_vision.ros_client."""
