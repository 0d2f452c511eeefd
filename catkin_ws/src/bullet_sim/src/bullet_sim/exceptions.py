"""Exceptions raised by the bullet_sim library."""


class BulletSimError(Exception):
    """Base class of every bullet_sim error."""


class ModelError(BulletSimError, ValueError):
    """A model name is unknown, already taken, or may not be changed (e.g. the robot)."""


class ControllerError(BulletSimError):
    """A controller could not be loaded, initialised, started or commanded."""
