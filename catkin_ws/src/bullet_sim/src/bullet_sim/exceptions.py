"""Exceptions raised by the bullet_sim library (ControllerError is rovi_control's, re-exported)."""
from rovi_control.exceptions import ControllerError  # noqa: F401 (re-exported: the simulator raises it too)


class BulletSimError(Exception):
    """Base class of every bullet_sim error."""


class ModelError(BulletSimError, ValueError):
    """A model name is unknown, already taken, or may not be changed (e.g. the robot)."""
