"""UR5 kinematics and dynamics (C++ core in ur5_dynamics._core).

All arrays are float64 numpy; the base frame is link0; joint order joint1..joint6; SI units.

Kinematics (closed form, from the report's DH table):
  fwd_kin(q) -> (4, 4) base_T_ee;  fwd_kin_tcp(q, ee_T_tcp=None) -> (4, 4) base_T_tcp;  fwd_kin_batch(Q) -> (N, 4, 4)
  inv_kin(base_T_ee) -> (k, 6), every solution within the joint limits, k = 0 when unreachable;
  inv_kin(base_T_ee, q0) -> (6,) the solution nearest q0 (L2), or an empty (0,) array when unreachable;
  inv_kin_tcp(base_T_tcp, q0=None, ee_T_tcp=None) likewise; inv_kin_batch(Ts) -> (solutions (N, 8, 6), counts (N,))
  jacobian(q) -> (6, 6) of the flange origin, base coordinates, rows (v, w).
Dynamics (RNEA and CRBA on the URDF's chain as KDL parses it, KDL itself for the Jacobian and as the reference; the
WSG50 gripper with its fingers at NOMINAL_FINGER_Q_M lumped into link6 as a payload, gravity GRAVITY in the base frame):
  mass(q, out=None) -> M (6, 6); gravity(q, out=None) -> g (6,); coriolis_torque(q, qd, out=None) -> C qd (6,);
  inverse_dynamics(q, qd, qdd, out=None) -> M qdd + C qd + g (6,), by RNEA; with out (a float64 C-contiguous array
  of the result's shape) the result is written there and out is returned: no allocation;
  mass_coriolis_torque_gravity(q, qd, out=None) -> (M, C qd, g), the link transforms computed once;
  coriolis(q, qd) -> C (6, 6) with C @ qd the Coriolis/centrifugal torque and Mdot - 2C skew-symmetric;
  mass_coriolis_gravity(q, qd) -> (M, C, g) in one pass;
  computed_torque(q, qd, q_d, qd_d, qdd_d, kp, kd, damping, tau_max, tau_out) -> clamped joint count, the
  computed-torque law written into tau_out (the simulator controller's hot path).
Batches over rows of (N, 6) arrays, the GIL released, threads from 1000 states on (threads=0: automatic; the numbers
do not depend on the thread count and equal a loop of single calls bit for bit): inverse_dynamics_batch(Q, QD, QDD,
out=None, threads=0) -> (N, 6); mass_coriolis_torque_gravity_batch(Q, QD, threads=0) -> ((N, 6, 6), (N, 6), (N, 6));
mass_batch(Q, out=None, threads=0); gravity_batch(Q, out=None, threads=0); jacobian_batch(Q);
batch_threads(n, requested=0) says how many threads a batch of n states gets.
Constants, each from the robot's metadata: JOINT_NAMES and HOME_Q from ur5_description (config/robot.yaml), Q_MIN,
Q_MAX (rad), QD_MAX (rad/s) and TAU_MAX (N m) from its URDF (ur5_description.joint_limits), EE_T_TCP from wsg50.
Bad input (wrong length, NaN, a non-rigid transform) raises ValueError saying what is wrong.
For another URDF, payload or gravity build your own ``Dynamics(urdf_xml, payload_joint_positions, gravity)``.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

import ur5_description
import wsg50
from ur5_dynamics._core import (DH, Dynamics, Payload, batch_threads, fwd_kin,  # noqa: F401 (re-exported)
                                fwd_kin_batch, inv_kin, inv_kin_batch)
from ur5_dynamics import _core

__all__ = ["JOINT_NAMES", "HOME_Q", "Q_MIN", "Q_MAX", "QD_MAX", "TAU_MAX", "EE_T_TCP", "GRAVITY", "DH",
           "NOMINAL_FINGER_Q_M", "Dynamics", "Payload", "default_dynamics", "fwd_kin", "fwd_kin_tcp",
           "fwd_kin_batch", "inv_kin", "inv_kin_tcp", "inv_kin_batch", "jacobian", "mass", "coriolis", "gravity",
           "inverse_dynamics", "computed_torque", "mass_coriolis_gravity", "mass_batch", "gravity_batch", "jacobian_batch",
           "coriolis_torque", "mass_coriolis_torque_gravity", "inverse_dynamics_batch",
           "mass_coriolis_torque_gravity_batch", "batch_threads"]


def _constant(values) -> np.ndarray:
    array = np.array(values, dtype=np.float64)
    array.setflags(write=False)
    return array


# The robot's constants come from its metadata: names and home from ur5_description (config/robot.yaml), limits
# from its URDF, the TCP from wsg50. The C++ IK keeps its own position limits; a test checks they are the URDF's.
JOINT_NAMES = ur5_description.ARM_JOINT_NAMES
HOME_Q = _constant(ur5_description.HOME_Q_RAD)
_LIMITS = ur5_description.joint_limits(JOINT_NAMES)
Q_MIN = _constant(_LIMITS.lower)
Q_MAX = _constant(_LIMITS.upper)
QD_MAX = _constant(_LIMITS.velocity)
TAU_MAX = _constant(_LIMITS.effort)
del _LIMITS
EE_T_TCP = wsg50.EE_T_TCP
GRAVITY = _constant([0.0, 0.0, -9.80665])
#: finger joint positions at which the gripper is lumped into the arm's last link (half open; jaw gap 52 mm)
NOMINAL_FINGER_Q_M = {name: 0.5 * wsg50.STROKE_M for name in wsg50.FINGER_JOINT_NAMES}


def default_dynamics() -> Dynamics:
    """A new Dynamics object for the committed URDF (UR5 + WSG50, fingers at NOMINAL_FINGER_Q_M, GRAVITY)."""
    return Dynamics(ur5_description.URDF_PATH.read_text(encoding="utf-8"),
                    payload_joint_positions=NOMINAL_FINGER_Q_M, gravity=GRAVITY,
                    root_link=ur5_description.BASE_LINK, flange_link=ur5_description.FLANGE_LINK)


def fwd_kin_tcp(q, ee_T_tcp: Optional[np.ndarray] = None) -> np.ndarray:
    """base_T_tcp (4, 4) = fwd_kin(q) @ ee_T_tcp (default EE_T_TCP, the WSG50's)."""
    return _core.fwd_kin_tcp(q, EE_T_TCP if ee_T_tcp is None else ee_T_tcp)


def inv_kin_tcp(base_T_tcp, q0=None, ee_T_tcp: Optional[np.ndarray] = None) -> np.ndarray:
    """inv_kin(base_T_tcp @ inv(ee_T_tcp), q0): all solutions (k, 6), or the one nearest q0 (6,) / empty (0,)."""
    return _core.inv_kin_tcp(base_T_tcp, q0, EE_T_TCP if ee_T_tcp is None else ee_T_tcp)


# The module-level dynamics functions are bound methods of one model, built at import. The RNEA/CRBA calls and their
# batches (which release the GIL) use no shared buffers; the KDL ones (jacobian, *_kdl) keep work buffers and hold
# the GIL throughout.
_DYNAMICS = default_dynamics()
mass = _DYNAMICS.mass
coriolis = _DYNAMICS.coriolis
gravity = _DYNAMICS.gravity
inverse_dynamics = _DYNAMICS.inverse_dynamics
computed_torque = _DYNAMICS.computed_torque
mass_coriolis_gravity = _DYNAMICS.mass_coriolis_gravity
jacobian = _DYNAMICS.jacobian
mass_batch = _DYNAMICS.mass_batch
gravity_batch = _DYNAMICS.gravity_batch
jacobian_batch = _DYNAMICS.jacobian_batch
coriolis_torque = _DYNAMICS.coriolis_torque
mass_coriolis_torque_gravity = _DYNAMICS.mass_coriolis_torque_gravity
inverse_dynamics_batch = _DYNAMICS.inverse_dynamics_batch
mass_coriolis_torque_gravity_batch = _DYNAMICS.mass_coriolis_torque_gravity_batch
