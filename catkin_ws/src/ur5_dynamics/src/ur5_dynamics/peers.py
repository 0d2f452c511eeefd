"""The same UR5 in the peer libraries, for side-by-side figures: Pinocchio (PyPI ``pin``) built from our URDF with the
gripper's fingers locked where ours lumps them, and ur_analytic_ik's frames for the IK.

``pinocchio_model()`` -> PinocchioUr5 (model, data, a gravity-free copy for C qd); ``pinocchio_agreement(n, seed)``
-> the largest relative differences of M, g, C qd and RNEA between ours and Pinocchio's over random states;
``ur_analytic_ik_poses(theirs, Ts)`` -> the same poses in ur_analytic_ik's base and tool frames;
``ik_solution_sets_agree(theirs, their_Ts, ours, counts)`` -> the fraction of poses with the same solution set.
Each peer is optional: ``PeerUnavailable`` says why one cannot be imported.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Dict, List

import numpy as np

import ur5_description
import ur5_dynamics as u


class PeerUnavailable(RuntimeError):
    """A peer library cannot be imported (the message says which and why)."""


def _import_pinocchio():
    try:
        import pinocchio  # pylint: disable=import-outside-toplevel
    except ImportError as error:
        raise PeerUnavailable(f"pinocchio (PyPI pin) cannot be imported: {error}") from error
    return pinocchio


@dataclass
class PinocchioUr5:
    pin: object            # the pinocchio module
    model: object          # six revolute joints, root link0, the gripper merged into link6, our GRAVITY
    data: object
    model_no_gravity: object  # the same with zero gravity: nonLinearEffects is then C qd alone
    data_no_gravity: object
    version: str


def _urdf_rooted_at_base(urdf_xml: str) -> str:
    """The URDF without the links above BASE_LINK (world and its fixed joint): Pinocchio's universe is then link0,
    the frame our Dynamics and its gravity vector are in."""
    root = ET.fromstring(urdf_xml)
    above = set()
    for joint in root.findall("joint"):
        if joint.find("child").get("link") == ur5_description.BASE_LINK:
            above.add(joint.find("parent").get("link"))
            root.remove(joint)
    for link in root.findall("link"):
        if link.get("name") in above:
            root.remove(link)
    return ET.tostring(root, encoding="unicode")


def pinocchio_model(urdf_xml: str = "") -> PinocchioUr5:
    """Pinocchio's model of the committed URDF (or urdf_xml): the fingers locked at NOMINAL_FINGER_Q_M (Pinocchio
    merges the locked bodies into link6, as our payload lumping does), gravity GRAVITY."""
    pin = _import_pinocchio()
    xml = urdf_xml or ur5_description.URDF_PATH.read_text(encoding="utf-8")
    full = pin.buildModelFromXML(_urdf_rooted_at_base(xml))
    q_lock = pin.neutral(full)
    locked = []
    for name, position_m in u.NOMINAL_FINGER_Q_M.items():
        joint_id = full.getJointId(name)
        if joint_id >= full.njoints:
            raise ValueError(f"pinocchio_model: finger joint '{name}' is not in the URDF")
        q_lock[full.joints[joint_id].idx_q] = position_m
        locked.append(joint_id)
    model = pin.buildReducedModel(full, locked, q_lock)
    names = [model.names[i] for i in range(1, model.njoints)]
    if names != list(u.JOINT_NAMES):
        raise ValueError(f"pinocchio_model: joints {names}, expected {list(u.JOINT_NAMES)}")
    model.gravity.linear = np.array(u.GRAVITY)
    model_no_gravity = model.copy()
    model_no_gravity.gravity.linear = np.zeros(3)
    return PinocchioUr5(pin, model, model.createData(), model_no_gravity, model_no_gravity.createData(),
                        str(pin.__version__))


def pinocchio_terms(peer: PinocchioUr5, q, qd, qdd) -> Dict[str, np.ndarray]:
    """Pinocchio's M (crba fills the upper triangle: mirrored here), g, C qd and RNEA at one state."""
    pin = peer.pin
    M = np.array(pin.crba(peer.model, peer.data, q))
    M = np.triu(M) + np.triu(M, 1).T
    return {"M": M, "g": np.array(pin.computeGeneralizedGravity(peer.model, peer.data, q)),
            "c": np.array(pin.nonLinearEffects(peer.model_no_gravity, peer.data_no_gravity, q, qd)),
            "tau": np.array(pin.rnea(peer.model, peer.data, q, qd, qdd))}


def pinocchio_agreement(peer: PinocchioUr5, n: int = 1000, seed: int = 0) -> Dict[str, float]:
    """max over n random states of |ours - Pinocchio's| / max(1, |Pinocchio's|) (largest entries), per quantity."""
    rng = np.random.default_rng(seed)
    worst = {"M": 0.0, "g": 0.0, "c": 0.0, "tau": 0.0}
    for _ in range(n):
        q = rng.uniform(u.Q_MIN, u.Q_MAX)
        qd = rng.uniform(-u.QD_MAX, u.QD_MAX)
        qdd = rng.uniform(-20.0, 20.0, 6)
        theirs = pinocchio_terms(peer, q, qd, qdd)
        ours = {"M": u.mass(q), "g": u.gravity(q), "c": u.coriolis_torque(q, qd),
                "tau": u.inverse_dynamics(q, qd, qdd)}
        for key, value in theirs.items():
            error = float(np.max(np.abs(ours[key] - value)) / max(1.0, float(np.max(np.abs(value)))))
            worst[key] = max(worst[key], error)
    return worst


def import_ur_analytic_ik():
    """ur_analytic_ik.ur5, or PeerUnavailable."""
    try:
        from ur_analytic_ik import ur5  # pylint: disable=import-outside-toplevel
    except ImportError as error:
        raise PeerUnavailable(f"ur_analytic_ik cannot be imported: {error}") from error
    return ur5


def ur_analytic_ik_poses(theirs, Ts) -> List[np.ndarray]:
    """Our base_T_ee poses (N, 4, 4) in ur_analytic_ik's frames: its base is the DH base (link0 turned by pi about
    z), its tool frame differs from ee by a constant found through both FKs."""
    link0_T_dh0 = np.diag([-1.0, -1.0, 1.0, 1.0])
    q_ref = np.array([0.3, -1.1, 0.9, -0.4, 1.2, 0.5])
    their_T_ee = np.linalg.inv(theirs.forward_kinematics(*q_ref)) @ np.linalg.inv(link0_T_dh0) @ u.fwd_kin(q_ref)
    ee_T_their = np.linalg.inv(their_T_ee)
    return [np.ascontiguousarray(np.linalg.inv(link0_T_dh0) @ T @ ee_T_their) for T in Ts]


def wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


def ik_solution_sets_agree(theirs, their_Ts, ours, counts) -> float:
    """The fraction of poses for which ur_analytic_ik finds as many solutions as ours (inv_kin_batch's solutions and
    counts) and every one of its solutions is one of ours (mod 2 pi, 1e-6 rad)."""
    agree = 0
    for k, T in enumerate(their_Ts):
        sols = np.array(theirs.inverse_kinematics(T)).reshape(-1, 6)
        sols = sols[np.all(np.isfinite(sols), axis=1)]
        mine = ours[k, :counts[k]]
        matched = all(np.any(np.max(np.abs(wrap(mine - s)), axis=1) < 1e-6) for s in sols)
        agree += int(matched and len(sols) == counts[k])
    return agree / max(1, len(their_Ts))
