"""SimWorkcell.set_release_contact: the friction anchors of the jaw links and the object are off while the gripper
is open (after a reset and during the release) and back to the ~physics settings for the grasp; obstacles are left
alone, and release_anchors_off False switches nothing. Observed through bullet_sim's friction-anchor API."""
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


def _scene():
    return scene_from_scenario(load_scenario(package_dir() / "scenarios" / "pick_location_1.yaml"))


def _jaw_links(wc):
    """The simulated links carrying the jaw links whose friction anchor physics.yaml sets."""
    sim = wc.sim
    carriers = {sim.robot.frames[link][0] for link, c in sim.config.robot_links.items()
                if c.friction_anchor is not None}
    return {sim.robot.link_of_index[i] for i in carriers}


def test_anchors_off_while_open_and_restored_for_the_grasp(workcell):
    wc = workcell
    scene = _scene()
    wc.reset(scene)
    sim, robot, milk = wc.sim, wc.robot, scene.object_name
    jaws = _jaw_links(wc)
    assert jaws, "physics.yaml sets no friction anchor on the jaw links"
    # the reset leaves the gripper open: anchors off on the jaws and on every link of the object
    assert sim.friction_anchor_overrides(robot) == {j: False for j in jaws}
    assert set(sim.friction_anchor_overrides(milk).values()) == {False}
    assert sim.root_link(milk) in sim.friction_anchor_overrides(milk)
    for obstacle in scene.obstacles:
        assert sim.friction_anchor_overrides(obstacle.name) == {}

    wc.set_release_contact(False)                     # the grasp: back to the configured settings
    assert sim.friction_anchor_overrides(robot) == {} and sim.friction_anchor_overrides(milk) == {}
    wc.set_release_contact(True)
    assert sim.friction_anchor_overrides(robot) == {j: False for j in jaws}
    assert set(sim.friction_anchor_overrides(milk).values()) == {False}


def test_switch_can_be_turned_off(workcell):
    wc = workcell
    wc.reset(_scene())
    wc.set_release_contact(False)
    saved = wc.config
    try:
        wc.config = SimWorkcellConfig(release_anchors_off=False)
        wc.set_release_contact(True)
        assert wc.sim.friction_anchor_overrides(wc.robot) == {}
        wc.set_release_contact(False)
        assert wc.sim.friction_anchor_overrides(wc.robot) == {}
    finally:
        wc.config = saved
