"""The merged robot (fixed-joint links folded into their parents) is the same robot: dynamics and frames."""
import numpy as np
import pybullet
import pytest

import ur5_description
from bullet_sim import ARM_CONTROLLER, load_workcell
from bullet_sim.urdf_merge import combine_inertials


@pytest.fixture(scope="module")
def sims():
    merged = load_workcell(physics={"objects": False, "obstacles": False, "merge_fixed_links": True})
    plain = load_workcell(physics={"objects": False, "obstacles": False, "merge_fixed_links": False})
    yield merged, plain
    merged.close()
    plain.close()


def test_merged_robot_has_one_link_per_moving_body(sims):
    merged, plain = sims
    assert len(merged.robot.links) == 9 and len(plain.robot.links) == 17      # base + 8 moving bodies
    assert set(merged.link_names("ur5")) == set(plain.link_names("ur5"))       # every URDF frame still there


def test_merged_robot_has_the_same_dynamics(sims):
    merged, plain = sims
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = list(rng.uniform(-3.0, 3.0, 6)) + list(rng.uniform(0.0, 0.03, 2))
        qd, qdd = list(rng.uniform(-1, 1, 8)), list(rng.uniform(-1, 1, 8))
        M = [np.array(pybullet.calculateMassMatrix(s.robot.body, q, physicsClientId=s.client_id)) for s in sims]
        tau = [np.array(pybullet.calculateInverseDynamics(s.robot.body, q, qd, qdd, physicsClientId=s.client_id))
               for s in sims]
        assert np.abs(M[0] - M[1]).max() <= 1e-9 * np.abs(M[1]).max()
        assert np.abs(tau[0] - tau[1]).max() <= 1e-9 * np.abs(tau[1]).max()


def test_merged_frames_follow_the_arm(sims):
    for s in sims:
        s.controller(ARM_CONTROLLER).command_setpoint([1.2, -1.3, 1.1, 0.4, 1.0, 0.5])
        s.step(1500)
    merged, plain = sims
    for link in ("link0", "ee", "tcp", "wsg50_base", "wsg50_finger_l", "wsg50_tip_r"):
        (Ta, va), (Tb, vb) = merged.get_link_state("ur5", link), plain.get_link_state("ur5", link)
        np.testing.assert_allclose(Ta, Tb, atol=1e-6)       # pybullet link states are float32
        np.testing.assert_allclose(va, vb, atol=1e-6)


def test_combined_inertia_of_two_point_masses():
    # two 1 kg points at x = +-1 (zero own inertia): I = diag(0, 2, 2) about the midpoint
    T1, T2 = np.eye(4), np.eye(4)
    T1[0, 3], T2[0, 3] = 1.0, -1.0
    mass, frame, moments = combine_inertials([(1.0, T1, np.zeros((3, 3))), (1.0, T2, np.zeros((3, 3)))])
    assert mass == 2.0
    np.testing.assert_allclose(frame[:3, 3], 0.0, atol=1e-15)
    np.testing.assert_allclose(sorted(moments), [0.0, 2.0, 2.0], atol=1e-12)
    assert np.linalg.det(frame[:3, :3]) == pytest.approx(1.0)


def test_merging_a_merged_description_changes_nothing():
    import xml.etree.ElementTree as ET
    from bullet_sim.urdf_merge import carriers_of, merge_fixed_links

    def summary(xml):
        robot = ET.fromstring(xml)
        masses = {l.get("name"): float(l.find("inertial/mass").get("value")) for l in robot.findall("link")
                  if l.find("inertial/mass") is not None}
        return sorted(masses), sorted(j.get("name") for j in robot.findall("joint")), sum(masses.values())

    once = merge_fixed_links(ur5_description.urdf_xml())
    twice = merge_fixed_links(once)
    assert summary(twice)[:2] == summary(once)[:2]
    assert summary(twice)[2] == pytest.approx(summary(once)[2], rel=1e-12)
    # nothing is fixed any more: every link is its own carrier
    assert all(carrier == name for name, (carrier, _) in carriers_of(ET.fromstring(once)).items())
