"""ur5_dynamics' mass matrix M(q), Coriolis torque C(q, qd) qd and gravity g(q) against pybullet's on the same URDF
(ur5_description's, fingers at ur5_dynamics' nominal payload position), at 50 random states: within 1e-6 relative.

This check lives in bullet_sim because pybullet's dynamics is its independent reference and bullet_sim is the only
package that imports pybullet; ur5_dynamics' own checks stay in ur5_dynamics/test/test_dynamics.py.
"""
import numpy as np
import pybullet as p
import pytest

import ur5_description
import ur5_dynamics as u

FINGER_Q = u.NOMINAL_FINGER_Q_M


def rel_err(a, b):
    return np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12)


@pytest.fixture(scope="module")
def bullet():
    client = p.connect(p.DIRECT)
    p.setGravity(*u.GRAVITY, physicsClientId=client)
    body = p.loadURDF(str(ur5_description.URDF_PATH), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                      physicsClientId=client)
    movable = [i for i in range(p.getNumJoints(body, physicsClientId=client))
               if p.getJointInfo(body, i, physicsClientId=client)[2] != p.JOINT_FIXED]
    names = [p.getJointInfo(body, i, physicsClientId=client)[1].decode() for i in movable]
    yield client, body, names
    p.disconnect(client)


def full_state(names, q_arm, fill):
    """Arm values in the pybullet DOF order, fingers at `fill` (a dict or a number)."""
    values = []
    for name in names:
        if name in u.JOINT_NAMES:
            values.append(float(q_arm[u.JOINT_NAMES.index(name)]))
        else:
            values.append(float(fill[name] if isinstance(fill, dict) else fill))
    return values


def test_matches_pybullet(bullet):
    client, body, names = bullet
    arm = [names.index(name) for name in u.JOINT_NAMES]
    rng = np.random.default_rng(11)
    worst = {"M": 0.0, "g": 0.0, "Cqd": 0.0}
    for _ in range(50):
        q = rng.uniform(u.Q_MIN, u.Q_MAX)
        qd = rng.uniform(-u.QD_MAX, u.QD_MAX)
        q_all = full_state(names, q, FINGER_Q)
        zeros = [0.0] * len(names)
        M_pb = np.array(p.calculateMassMatrix(body, q_all, physicsClientId=client))[np.ix_(arm, arm)]
        g_pb = np.array(p.calculateInverseDynamics(body, q_all, zeros, zeros, physicsClientId=client))[arm]
        tau_pb = np.array(p.calculateInverseDynamics(body, q_all, full_state(names, qd, 0.0), zeros,
                                                     physicsClientId=client))[arm]
        worst["M"] = max(worst["M"], rel_err(u.mass(q), M_pb))
        worst["g"] = max(worst["g"], rel_err(u.gravity(q), g_pb))
        worst["Cqd"] = max(worst["Cqd"], rel_err(u.coriolis(q, qd) @ qd, tau_pb - g_pb))
    print(f"\nworst relative error against pybullet: {worst}")
    assert max(worst.values()) <= 1e-6, worst
