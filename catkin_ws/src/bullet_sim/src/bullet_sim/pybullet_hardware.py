"""The robot of a pybullet body as a rovi_control hardware interface with effort control.

``RobotHardware`` reads the state of every actuated joint with one pybullet call per step, and writes every effort
command with one call. Controllers never see pybullet: they get rovi_control's joint handles.
"""
import pybullet

from rovi_control.hardware import HardwareInterface, JointLimits


class RobotHardware(HardwareInterface):
    """The actuated (revolute and prismatic) joints of one pybullet body, with effort control.

    On construction the default velocity motors are switched off (VELOCITY_CONTROL with force 0), so an effort
    command is the only actuation. ``read()`` and ``write()`` are called once per physics step by the Simulator.
    """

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
        super().__init__(names, limits, damping)
        self.joint_indices = indices
        pybullet.setJointMotorControlArray(body_id, indices, pybullet.VELOCITY_CONTROL, forces=[0.0] * len(names),
                                           physicsClientId=client_id)
        self.read()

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
