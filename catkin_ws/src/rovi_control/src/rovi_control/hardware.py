"""Hardware handles (ros_control style): what a controller sees of the robot.

A :class:`HardwareInterface` holds the state arrays of its joints (position, velocity, effort) and their command
array; a backend (bullet_sim's pybullet hardware, a fake in tests, a real driver) fills and reads them in its
``read()``/``write()``. Controllers get :class:`JointHandle` objects (read position, velocity, effort; write an
effort command) and may group them with :class:`JointGroup` for vector access.
"""
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .exceptions import ControllerError

EFFORT_INTERFACE = "effort"


@dataclass(frozen=True)
class JointLimits:
    """Limits from the URDF: position [rad or m], velocity [rad/s or m/s], effort [N·m or N]."""
    lower: float
    upper: float
    velocity: float
    effort: float


class JointHandle:
    """One joint of the hardware: read its state, write its effort command.

    The handle is a view into the hardware's arrays; it allocates nothing when read or written.
    """
    __slots__ = ("name", "index", "limits", "damping", "_hw")

    def __init__(self, hw, name, index, limits, damping):
        self._hw = hw
        self.name = name
        self.index = index          # position in the hardware's state arrays
        self.limits = limits
        self.damping = damping      # viscous joint damping from the URDF [N·m·s/rad or N·s/m]

    @property
    def position(self):
        return self._hw.position[self.index]

    @property
    def velocity(self):
        return self._hw.velocity[self.index]

    @property
    def effort(self):
        """The effort applied in the last step [N·m or N]."""
        return self._hw.effort[self.index]

    def set_command(self, effort):
        self._hw.command[self.index] = effort


class JointGroup:
    """Vector access to several handles of one hardware.

    For contiguous joints ``position``/``velocity``/``effort`` are views made once, which the hardware updates in
    place every cycle (so a controller may keep them); otherwise each access gathers by an index array (a copy).
    """

    def __init__(self, handles):
        if not handles:
            raise ControllerError("a joint group needs at least one joint")
        hws = {id(h._hw) for h in handles}
        if len(hws) != 1:
            raise ControllerError("a joint group's handles must come from one hardware interface")
        self.handles = list(handles)
        self.names = [h.name for h in handles]
        self._hw = handles[0]._hw
        idx = np.array([h.index for h in handles])
        self.contiguous = bool(np.all(np.diff(idx) == 1))
        self._sel = slice(int(idx[0]), int(idx[-1]) + 1) if self.contiguous else idx
        if self.contiguous:
            self._views = (self._hw.position[self._sel], self._hw.velocity[self._sel], self._hw.effort[self._sel],
                           self._hw.command[self._sel])
        self.lower = np.array([h.limits.lower for h in handles])
        self.upper = np.array([h.limits.upper for h in handles])
        self.velocity_limit = np.array([h.limits.velocity for h in handles])
        self.effort_limit = np.array([h.limits.effort for h in handles])
        self.damping = np.array([h.damping for h in handles])

    def __len__(self):
        return len(self.handles)

    @property
    def position(self):
        return self._views[0] if self.contiguous else self._hw.position[self._sel]

    @property
    def velocity(self):
        return self._views[1] if self.contiguous else self._hw.velocity[self._sel]

    @property
    def effort(self):
        return self._views[2] if self.contiguous else self._hw.effort[self._sel]

    def set_command(self, effort):
        if self.contiguous:
            self._views[3][:] = effort
        else:
            self._hw.command[self._sel] = effort


class HardwareInterface:
    """The joints of one robot with their state and command arrays, and the interfaces it offers.

    Subclasses fill ``position``/``velocity`` (in place: handles and groups keep views of them) in ``read()`` and
    send ``command`` in ``write()``; ``effort`` is the effort applied in the last step.
    """
    interfaces = (EFFORT_INTERFACE,)

    def __init__(self, joint_names: Sequence[str], limits: Sequence[JointLimits], damping: Sequence[float]):
        if not (len(joint_names) == len(limits) == len(damping)):
            raise ControllerError(f"hardware: {len(joint_names)} joint names, {len(limits)} limits and "
                                  f"{len(damping)} damping values")
        if len(set(joint_names)) != len(joint_names):
            raise ControllerError(f"hardware: joint names must be distinct, got {list(joint_names)}")
        self.joint_names = list(joint_names)
        n = len(self.joint_names)
        self.position = np.zeros(n)
        self.velocity = np.zeros(n)
        self.effort = np.zeros(n)     # the effort applied in the last step
        self.command = np.zeros(n)    # the effort to apply in the next step
        self._handles = {name: JointHandle(self, name, i, limits[i], damping[i])
                         for i, name in enumerate(self.joint_names)}

    def handle(self, name, interface=EFFORT_INTERFACE):
        """The handle of joint ``name`` for ``interface``; raises ControllerError if either is unknown."""
        if interface not in self.interfaces:
            raise ControllerError(f"hardware has no '{interface}' interface (it offers {list(self.interfaces)})")
        try:
            return self._handles[name]
        except KeyError:
            raise ControllerError(f"unknown joint '{name}' (the robot has {self.joint_names})") from None

    def read(self):
        """Update position/velocity from the robot (once per control cycle)."""
        raise NotImplementedError

    def write(self):
        """Send ``command`` to the robot (once per control cycle)."""
        raise NotImplementedError
