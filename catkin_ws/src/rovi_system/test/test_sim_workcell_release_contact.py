"""SimWorkcell.set_release_contact: the friction anchors of the jaw links and the object are off while the gripper
is open (after a reset and during the release) and back to the ~physics settings for the grasp; obstacles are left
alone, and release_anchors_off False switches nothing."""
import pybullet
import pytest

from rovi_system.pipeline.config import package_dir
from rovi_system.pipeline.scene import scene_from_scenario
from rovi_system.pipeline.sim_workcell import SimWorkcell, SimWorkcellConfig
from rovi_system.scenario import load_scenario


@pytest.fixture(scope="module")
def workcell():
    wc = SimWorkcell()
    yield wc
    wc.close()


@pytest.fixture()
def calls(monkeypatch):
    recorded = []
    real = pybullet.changeDynamics

    def spy(body, link, **kwargs):
        if "frictionAnchor" in kwargs:
            recorded.append((body, link, kwargs["frictionAnchor"]))
        return real(body, link, **kwargs)

    monkeypatch.setattr(pybullet, "changeDynamics", spy)
    return recorded


def _scene():
    return scene_from_scenario(load_scenario(package_dir() / "scenarios" / "pick_location_1.yaml"))


def _jaw_links(wc):
    return {wc.sim.robot.frames[link][0] for link, c in wc.sim.config.robot_links.items()
            if c.friction_anchor is not None}


def test_anchors_off_while_open_and_restored_for_the_grasp(workcell, calls):
    wc = workcell
    scene = _scene()
    wc.reset(scene)
    robot, milk = wc._robot_body, wc.sim.body_id(scene.object_name)
    jaws = _jaw_links(wc)
    assert jaws, "physics.yaml sets no friction anchor on the jaw links"
    last = {(b, l): a for b, l, a in calls}          # the reset leaves the gripper open: anchors off
    assert all(last[(robot, j)] == 0 for j in jaws) and last[(milk, -1)] == 0

    del calls[:]
    wc.set_release_contact(True)
    assert {(robot, j) for j in jaws} | {(milk, -1)} <= {(b, l) for b, l, a in calls if a == 0}
    obstacles = {wc.sim.body_id(o.name) for o in scene.obstacles}
    assert not any(b in obstacles for b, _, _ in calls)

    del calls[:]
    wc.set_release_contact(False)
    assert {(robot, j) for j in jaws} | {(milk, -1)} <= {(b, l) for b, l, a in calls if a == 1}
    del calls[:]
    wc.set_release_contact(True)
    assert all(a == 0 for _, _, a in calls) and (milk, -1) in {(b, l) for b, l, _ in calls}


def test_switch_can_be_turned_off(workcell, calls):
    wc = workcell
    wc.reset(_scene())
    saved = wc.config
    try:
        wc.config = SimWorkcellConfig(release_anchors_off=False)
        del calls[:]
        wc.set_release_contact(True)
        wc.set_release_contact(False)
        assert calls == []
    finally:
        wc.config = saved
