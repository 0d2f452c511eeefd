"""Simulator.spawn_model_xml (no ROS): a URDF or SDF text spawns as its own body, with its mass and inertia, and
falls and comes to rest as physics says; our model names still spawn our models; set_link_state and the link
properties and states."""
import numpy as np
import pytest

from bullet_sim import BulletSimError, ModelError, Simulator
from bullet_sim.model_xml import parse_model_xml
from ros_utils import transforms as tf

G = 9.80665                     # SimConfig's default gravity [m/s^2]
DT = 0.001


def _urdf(name, geometry, mass, inertia, z_com):
    return (f'<robot name="{name}"><link name="{name}_link"><inertial><origin xyz="0 0 {z_com}"/>'
            f'<mass value="{mass}"/><inertia ixx="{inertia[0]}" ixy="0" ixz="0" iyy="{inertia[1]}" iyz="0" '
            f'izz="{inertia[2]}"/></inertial><collision><origin xyz="0 0 {z_com}"/><geometry>{geometry}</geometry>'
            f'</collision><visual><origin xyz="0 0 {z_com}"/><geometry>{geometry}</geometry></visual></link></robot>')


# a 0.1 x 0.2 x 0.3 m box of 2.5 kg and a cylinder r 0.05 m, h 0.2 m of 0.8 kg, frames at the bottom centre
BOX = _urdf("box9", '<box size="0.1 0.2 0.3"/>', 2.5,
            (2.5 / 12 * (0.2 ** 2 + 0.3 ** 2), 2.5 / 12 * (0.1 ** 2 + 0.3 ** 2), 2.5 / 12 * (0.1 ** 2 + 0.2 ** 2)),
            0.15)
CYLINDER = _urdf("cyl9", '<cylinder radius="0.05" length="0.2"/>', 0.8,
                 (0.8 / 12 * (3 * 0.05 ** 2 + 0.2 ** 2),) * 2 + (0.8 / 2 * 0.05 ** 2,), 0.1)


@pytest.fixture
def sim():
    import rovi_models
    world = rovi_models.World(name="ground", models=(), sensors=(), robot=None, gravity_mps2=np.array([0, 0, -G]),
                              time_step_s=DT, real_time_factor=0.0, ground_plane=True)
    s = Simulator({"time_step_s": DT}, world=world)
    yield s
    s.close()


@pytest.mark.parametrize("urdf, mass_kg, top_m", [(BOX, 2.5, 0.3), (CYLINDER, 0.8, 0.2)])
def test_a_urdf_text_spawns_as_that_body_falls_freely_and_rests_on_the_ground(sim, urdf, mass_kg, top_m):
    spec = parse_model_xml(urdf)
    assert spec.urdf is not None
    z0 = 0.5
    sim.spawn_model_xml("thing", spec, tf.make_transform((0.2, -0.1, z0)))
    assert sim.model_type("thing") == f"urdf:{spec.name}"
    link = f"{spec.name}_link"
    mass, link_T_inertial, inertia = sim.link_properties("thing", link)
    root = spec.urdf[spec.urdf.index("<inertia "):]
    expected = [float(root.split(f'{k}="')[1].split('"')[0]) for k in ("ixx", "iyy", "izz")]
    assert mass == pytest.approx(mass_kg, rel=1e-9)
    np.testing.assert_allclose(link_T_inertial[:3, 3], [0, 0, top_m / 2], atol=1e-9)
    np.testing.assert_allclose(inertia, expected, rtol=1e-6)
    # free fall for 0.2 s (0.197 m, clear of the ground), undamped as in Gazebo: exactly what semi-implicit Euler
    # gives, z_n = z0 - g dt^2 n (n + 1) / 2 (0.5 % more than g t^2 / 2 at 200 steps)
    n = 200
    sim.step(n)
    fall_m = z0 - sim.get_model_state("thing")[0][2, 3]
    assert fall_m == pytest.approx(G * DT ** 2 * n * (n + 1) / 2, rel=1e-9)
    sim.step(2000)                                      # lands (0.5 m: 0.32 s) and settles
    T, twist = sim.get_model_state("thing")
    assert T[2, 3] == pytest.approx(0.0, abs=2e-3)      # its bottom on the ground's top (z = 0)
    assert np.linalg.norm(twist) < 1e-2
    assert abs(T[2, 2] - 1.0) < 1e-4                    # upright: it fell straight
    np.testing.assert_allclose(T[:2, 3], [0.2, -0.1], atol=5e-3)           # the impact moves it ~2 mm


def test_a_static_urdf_text_and_an_sdf_text_spawn_where_gazebo_puts_them(sim):
    static = BOX.replace("</robot>", "<gazebo><static>true</static></gazebo></robot>")
    T = tf.make_transform((0.0, 0.5, 0.4))
    sim.spawn_model_xml("shelf", parse_model_xml(static), T)
    sim.step(500)
    np.testing.assert_allclose(sim.get_model_state("shelf")[0], T, atol=1e-9)   # static: it does not fall
    sdf = ('<sdf version="1.6"><model name="can"><pose>0 0 0.1 0 0 0</pose><link name="body">'
           '<inertial><pose>0 0 0.06 0 0 0</pose><mass>0.4</mass><inertia><ixx>0.0006</ixx><iyy>0.0006</iyy>'
           '<izz>0.0003</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>'
           '<collision name="c"><pose>0 0 0.06 0 0 0</pose><geometry><cylinder><radius>0.04</radius>'
           '<length>0.12</length></cylinder></geometry></collision></link></model></sdf>')
    spawn = tf.make_transform((1.0, 0.0, 0.0))
    sim.spawn_model_xml("can1", parse_model_xml(sdf), spawn)
    np.testing.assert_allclose(sim.get_model_state("can1")[0][:3, 3], [1.0, 0.0, 0.1], atol=1e-9)  # spawn @ pose
    mass, _, inertia = sim.link_properties("can1", "body")
    assert mass == pytest.approx(0.4) and inertia == pytest.approx([0.0006, 0.0006, 0.0003], rel=1e-6)
    sim.step(1500)
    assert sim.get_model_state("can1")[0][2, 3] == pytest.approx(0.0, abs=2e-3)


def test_our_model_names_still_spawn_our_models(sim):
    import rovi_models
    urdf = open(rovi_models.model_urdf("milk"), encoding="utf-8").read()
    for name, xml in (("milk1", "milk"), ("milk2", '<robot name="milk"/>'), ("milk3", urdf)):
        sim.spawn_model_xml(name, parse_model_xml(xml), tf.make_transform((0.3 * len(name), 0, 0)))
        assert sim.model_type(name) == "milk"
        assert sim.link_properties(name, "milk_link")[0] == pytest.approx(1.011)


def test_set_link_state_moves_a_model_by_its_root_link_and_link_states_list_every_link(sim):
    sim.spawn_model_xml("box1", parse_model_xml(BOX), tf.make_transform((0, 0, 0.0)))
    T = tf.make_transform((0.4, 0.3, 0.2), rpy=(0, 0, 0.5))
    sim.set_link_state("box1", "box9_link", T, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.1]))
    T_got, twist = sim.get_link_state("box1", "box9_link")
    np.testing.assert_allclose(T_got, T, atol=1e-9)
    np.testing.assert_allclose(twist, [0, 0, 0, 0, 0, 0.1], atol=1e-9)
    names, Ts, _ = sim.link_states()
    assert len(names) == sum(len(sim.link_names(m)) for m in sim.model_names()) and "box1::box9_link" in names
    np.testing.assert_allclose(Ts[names.index("box1::box9_link")], T, atol=1e-9)
    with pytest.raises(ModelError, match="no link"):
        sim.set_link_state("box1", "nolink", T)
    with pytest.raises(ModelError, match="merged into|no link"):
        sim.link_properties("box1", "nolink")


@pytest.mark.parametrize("urdf, match", [
    ('<robot name="m"><link name="l"><visual><geometry><mesh filename="meshes/x.obj"/></geometry></visual></link>'
     '</robot>', "relative"),
    ('<robot name="m"><link name="l"><visual><geometry><mesh filename="package://no_such_pkg/x.obj"/></geometry>'
     '</visual></link></robot>', "unknown package"),
])
def test_a_urdf_text_that_cannot_load_is_a_clear_error_and_adds_nothing(sim, urdf, match):
    before = sim.model_names()
    with pytest.raises(BulletSimError, match=match):
        sim.spawn_model_xml("m1", parse_model_xml(urdf), np.eye(4))
    assert sim.model_names() == before


def test_an_articulated_urdf_keeps_its_joint_and_only_its_root_link_can_be_set(sim):
    inertial = ('<inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>'
                '</inertial>')
    urdf = (f'<robot name="hinge"><link name="base">{inertial}</link><link name="flap">{inertial}</link>'
            f'<link name="tag"/><joint name="j" type="revolute"><parent link="base"/><child link="flap"/>'
            f'<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            f'<joint name="f" type="fixed"><parent link="flap"/><child link="tag"/><origin xyz="0.05 0 0"/></joint>'
            f'<gazebo><static>true</static></gazebo></robot>')
    sim.spawn_model_xml("hinge1", parse_model_xml(urdf), tf.make_transform((0, 0, 1.0)))
    assert sorted(sim.link_names("hinge1")) == ["base", "flap", "tag"]
    np.testing.assert_allclose(sim.get_link_state("hinge1", "flap")[0][:3, 3], [0.1, 0, 1.0], atol=1e-9)
    assert sim.link_properties("hinge1", "flap")[0] == pytest.approx(0.5)
    with pytest.raises(ModelError, match="root link"):
        sim.set_link_state("hinge1", "flap", np.eye(4))
    T = tf.make_transform((0.5, 0, 1.0))
    sim.set_link_state("hinge1", "base", T)
    np.testing.assert_allclose(sim.get_link_state("hinge1", "flap")[0][:3, 3], [0.6, 0, 1.0], atol=1e-9)
