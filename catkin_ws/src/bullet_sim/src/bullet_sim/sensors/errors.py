"""Exceptions raised by bullet_sim.sensors."""


class SensorError(ValueError):
    """Bad sensor input or configuration (names the offending field and value)."""


class UnknownSensorError(SensorError, KeyError):
    """A sensor name that the rig does not know."""

    def __str__(self):
        return str(self.args[0]) if self.args else ""
