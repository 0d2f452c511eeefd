"""Exceptions raised by the controller layer."""


class ControllerError(Exception):
    """A controller could not be loaded, initialised, started or commanded, or a joint/interface is unknown."""
