"""SpawnModel's model_xml (bullet_sim.model_xml, no master): our model types by name, short form or their own URDF;
any other URDF as it is; a one-link SDF converted to URDF with its poses folded in; clear errors otherwise."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from bullet_sim import ModelError
from bullet_sim.model_xml import MAX_MODEL_XML_BYTES, parse_model_xml, sdf_to_urdf
from ros_utils import transforms as tf

BOX_URDF = """<robot name="box7"><link name="box_link">
  <inertial><origin xyz="0 0 0.05"/><mass value="2.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  <collision><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.2 0.1"/></geometry></collision>
</link></robot>"""


def _spec(xml):
    s = parse_model_xml(xml)
    return s.name, s.static, s.kind


@pytest.mark.parametrize("xml, expected", [
    ("milk", ("milk", None, "type")),
    ('<?xml version="1.0"?>\n<robot name="mug"><link name="mug_link"/></robot>', ("mug", None, "type")),
    ('<robot name="mug"><link name="l"/><gazebo><static>true</static></gazebo></robot>', ("mug", True, "type")),
    ('<sdf version="1.6"><model name="crate"><static>false</static><link name="l"/></model></sdf>',
     ("crate", False, "type")),
    ('<sdf version="1.6"><model name="crate"><static>1</static></model></sdf>', ("crate", True, "type")),
    (BOX_URDF, ("box7", None, "urdf")),
])
def test_model_xml_names_a_model_type_or_brings_its_own_geometry(xml, expected):
    assert _spec(xml) == expected


def test_our_models_own_urdf_is_that_model_type_and_a_changed_one_is_its_own_geometry():
    import rovi_models
    for model in rovi_models.list_models():                 # every model, as rovi_system's pipeline sends it
        urdf = open(rovi_models.model_urdf(model), encoding="utf-8").read()
        static = urdf.replace("</robot>", "  <gazebo><static>true</static></gazebo>\n</robot>")
        assert _spec(urdf) == (model, None, "type") and _spec(static) == (model, True, "type"), model
    urdf = open(rovi_models.model_urdf("milk"), encoding="utf-8").read()
    heavier = urdf.replace('<mass value="1.011"/>', '<mass value="2.0"/>')
    assert heavier != urdf
    spec = parse_model_xml(heavier)
    assert (spec.kind, spec.model_type) == ("urdf", "urdf:milk") and 'value="2.0"' in spec.urdf


@pytest.mark.parametrize("xml, match", [
    ("", "empty"), ("  ", "empty"), ("<robot", "not valid XML"), ("<world/>", "no <robot name"),
    ("<robot/>", "no <robot name"), ('<robot name="m"><gazebo><static>maybe</static></gazebo></robot>', "static"),
])
def test_bad_model_xml_is_a_clear_error(xml, match):
    with pytest.raises(ModelError, match=match):
        parse_model_xml(xml, "spawn 'm1': model_xml")


def test_model_xml_over_the_size_limit_or_with_entities_is_refused_before_parsing():
    huge = "<robot name='m'>" + " " * MAX_MODEL_XML_BYTES + "</robot>"
    with pytest.raises(ModelError, match=f"more than the limit of {MAX_MODEL_XML_BYTES}"):
        parse_model_xml(huge, "spawn 'm1': model_xml")
    bomb = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]>'
            '<robot name="&b;"/>')
    with pytest.raises(ModelError, match="ENTITY"):
        parse_model_xml(bomb, "spawn 'm1': model_xml")


SDF = """<sdf version="1.6"><model name="can"><pose>0 0 0.5 0 0 1.5707963267948966</pose><static>false</static>
  <link name="body"><pose>0.1 0 0 0 0 0</pose>
    <inertial><pose>0 0 0.06 0 0 0</pose><mass>0.4</mass>
      <inertia><ixx>0.001</ixx><iyy>0.001</iyy><izz>0.0005</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
    </inertial>
    <collision name="c"><pose>0 0 0.06 0 0 0</pose><geometry><cylinder><radius>0.04</radius><length>0.12</length>
      </cylinder></geometry><surface><friction><ode><mu>0.7</mu></ode></friction></surface></collision>
    <visual name="v"><geometry><sphere><radius>0.02</radius></sphere></geometry></visual>
  </link></model></sdf>"""


def test_a_one_link_sdf_becomes_a_urdf_with_its_link_pose_folded_in_and_its_model_pose_kept():
    spec = parse_model_xml(SDF)
    assert (spec.name, spec.static, spec.kind, spec.model_type) == ("can", False, "sdf", "sdf:can")
    np.testing.assert_allclose(spec.spawn_T_model, tf.make_transform((0, 0, 0.5), rpy=(0, 0, np.pi / 2)), atol=1e-12)
    link = ET.fromstring(spec.urdf).find("link")
    assert link.get("name") == "body"
    assert link.find("inertial/origin").get("xyz") == "0.1 0 0.06"
    assert link.find("inertial/mass").get("value") == "0.4"
    assert link.find("inertial/inertia").get("izz") == "0.0005"
    cyl = link.find("collision/geometry/cylinder")
    assert (cyl.get("radius"), cyl.get("length")) == ("0.04", "0.12")
    assert link.find("collision/origin").get("xyz") == "0.1 0 0.06"
    assert link.find("visual/origin").get("xyz") == "0.1 0 0"
    assert link.find("contact/lateral_friction").get("value") == "0.7"


@pytest.mark.parametrize("body, match", [
    ('<link name="a"><visual/></link><link name="b"/>', "exactly one <link>"),
    ('<link name="a"><collision><geometry><mesh><uri>model://x/m.dae</uri></mesh></geometry></collision></link>',
     "model://"),
    ('<link name="a"><collision><geometry><plane/></geometry></collision></link>', "not supported"),
    ('<link name="a"><pose relative_to="x">0 0 0 0 0 0</pose><visual/></link>', "relative_to"),
    ('<link name="a"><inertial><mass>heavy</mass></inertial></link>', "numbers"),
])
def test_sdf_beyond_one_simple_link_is_a_clear_error(body, match):
    model = ET.fromstring(f'<model name="m">{body}</model>')
    with pytest.raises(ModelError, match=match):
        sdf_to_urdf(model, "spawn 'm1': model_xml")
