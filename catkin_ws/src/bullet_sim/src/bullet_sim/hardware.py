"""The robot as a ros_control-style hardware interface: joint state handles plus an effort command interface.

``RobotHardware`` reads the state of every actuated joint with one pybullet call per step, and writes every effort
command with one call. Controllers never see pybullet: they get :class:`JointHandle` objects (read position,
velocity, effort; write an effort command) and may group them with :class:`JointGroup` for vector access.
"""
from dataclasses import dataclass

import numpy as np
import pybullet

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


class RobotHardware:
    """The actuated joints of one pybullet body, with effort control.

    On construction the default velocity motors are switched off (VELOCITY_CONTROL with force 0), so an effort
    command is the only actuation. ``read()`` and ``write()`` are called once per physics step by the Simulator.
    """
    interfaces = (EFFORT_INTERFACE,)

    def __init__(self, client_id, body_id):
        self._client = client_id
        self._body = body_id
        names, indices, limits, damping = [], [], [], []
        for j in range(pybullet.getNumJoints(body_id, physicsClientId=client_id)):
            info = pybullet.getJointInfo(body_id, j, physicsClientId=client_id)
            if info[2] not in (pybullet.JOINT_REVOLUTE, pybullet.JOINT_PRISMATIC):
                continue
            names.append(info[1].decode())
            indices.append(j)
            damping.append(info[6])
            limits.append(JointLimits(lower=info[8], upper=info[9], velocity=info[11], effort=info[10]))
        self.joint_names = names
        self.joint_indices = indices
        n = len(names)
        self.position = np.zeros(n)
        self.velocity = np.zeros(n)
        self.effort = np.zeros(n)     # the effort applied in the last step
        self.command = np.zeros(n)    # the effort to apply in the next step
        self._handles = {name: JointHandle(self, name, i, limits[i], damping[i]) for i, name in enumerate(names)}
        pybullet.setJointMotorControlArray(body_id, indices, pybullet.VELOCITY_CONTROL, forces=[0.0] * n,
                                           physicsClientId=client_id)
        self.read()

    def handle(self, name, interface=EFFORT_INTERFACE):
        """The handle of joint ``name`` for ``interface``; raises ControllerError if either is unknown."""
        if interface not in self.interfaces:
            raise ControllerError(f"hardware has no '{interface}' interface (it offers {list(self.interfaces)})")
        try:
            return self._handles[name]
        except KeyError:
            raise ControllerError(f"unknown joint '{name}' (the robot has {self.joint_names})") from None

    def read(self):
        # in place: JointGroup views and controllers keep referring to these arrays
        position, velocity, _, _ = zip(*pybullet.getJointStates(self._body, self.joint_indices,
                                                                physicsClientId=self._client))
        self.position[:] = position
        self.velocity[:] = velocity

    def write(self):
        pybullet.setJointMotorControlArray(self._body, self.joint_indices, pybullet.TORQUE_CONTROL,
                                           forces=self.command.tolist(), physicsClientId=self._client)
        self.effort[:] = self.command

    def reset(self, positions):
        """Set joint positions (dict name -> value) with zero velocity, and clear the commands."""
        for name, value in positions.items():
            h = self.handle(name)
            pybullet.resetJointState(self._body, self.joint_indices[h.index], float(value), 0.0,
                                     physicsClientId=self._client)
        self.command[:] = 0.0
        self.effort[:] = 0.0
        self.read()
