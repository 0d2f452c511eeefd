"""Grasp synthesis from shape: a box gives its two face pairs with their widths, a cylinder any yaw, a model wider
than the stroke none (and says why), a grasp far off the centre of mass ranks low, the same seed the same grasps."""
import math

import numpy as np
import pytest

import wsg50
from ros_utils.transforms import make_transform
from ur5_planner import grasp_synthesis as gs
from ur5_planner.urdf import Shape


def box(size, z0=0.0):
    return Shape("box", tuple(size), make_transform((0.0, 0.0, z0 + size[2] / 2)))


def yaw_off(yaw_rad, target_rad, period_rad):
    """How far yaw_rad is from target_rad modulo period_rad [rad]."""
    return abs(math.remainder(yaw_rad - target_rad, period_rad))


def test_box_gives_its_two_face_pairs_with_their_widths():
    found = gs.synthesize_from_shapes("b", [box((0.055, 0.085, 0.15))], 0.3, (0, 0, 0.075), 1.0,
                                      gs.SynthesisConfig(samples=600, seed=1))
    assert found.grasps and not found.reason
    widths = sorted({round(g.width_m, 6) for g in found.grasps})
    assert widths == [0.055, 0.085]
    for g in found.grasps:
        axis = np.asarray(g.axis)
        assert axis[2] == 0.0 and np.linalg.norm(axis) == pytest.approx(1.0)
        across_x = abs(axis[0]) == pytest.approx(1.0)
        assert g.width_m == pytest.approx(0.055 if across_x else 0.085)
        # the approach is horizontal, perpendicular to the jaws: along y for the pair across x and vice versa
        assert yaw_off(g.approach_yaw_rad, math.pi / 2 if across_x else 0.0, math.pi) < 1e-9
        assert g.cone_angle_rad == pytest.approx(0.0, abs=1e-9) and g.cone_margin == pytest.approx(1.0)
        # the hand clears the table, the pads lie on the box over their height
        assert g.center_m[2] - wsg50.HOUSING_HALF_HEIGHT_M >= 0.005 - 1e-12
        assert g.center_m[2] + wsg50.PAD_HEIGHT_M / 2 <= 0.15 + 1e-12
    # all four approaches (two per pair), the best nearest the centre of mass
    for k in range(4):
        assert any(yaw_off(g.approach_yaw_rad, k * math.pi / 2, 2 * math.pi) < 1e-9 for g in found.grasps)
    best = found.grasps[0]
    assert best.com_distance_m < 0.01
    assert all(a.quality >= b.quality for a, b in zip(found.grasps, found.grasps[1:]))


def test_required_force_and_quality_fall_with_the_distance_from_the_com():
    found = gs.synthesize_from_shapes("b", [box((0.055, 0.085, 0.15))], 0.3, (0, 0, 0.075), 1.0,
                                      gs.SynthesisConfig(samples=600, seed=1))
    load = 0.3 * (gs.GRAVITY_MPS2 + 5.0) / 2.0
    for g in found.grasps:
        assert g.required_force_n >= load - 1e-9
    near = min(found.grasps, key=lambda g: g.com_distance_m)
    far = max(found.grasps, key=lambda g: g.com_distance_m)
    assert far.com_distance_m > near.com_distance_m + 0.02
    assert far.required_force_n > near.required_force_n and far.quality < near.quality


def test_cylinder_gives_any_yaw_across_its_diameter():
    cylinder = Shape("cylinder", (0.033, 0.12), make_transform((0.0, 0.0, 0.06)))
    found = gs.synthesize_from_shapes("c", [cylinder], 0.35, (0, 0, 0.06), 0.8, gs.SynthesisConfig(samples=800))
    assert all(g.width_m == pytest.approx(0.066, abs=1e-9) for g in found.grasps)
    for g in found.grasps:       # the jaw axis passes through the cylinder's axis
        assert math.hypot(*g.center_m[:2]) == pytest.approx(0.0, abs=1e-9)
    yaws = np.sort([g.approach_yaw_rad % (2 * math.pi) for g in found.grasps])
    gaps = np.diff(np.concatenate([yaws, [yaws[0] + 2 * math.pi]]))
    assert len(yaws) > 100 and gaps.max() < math.radians(15)        # every 15 deg bin has a grasp
    assert len(gs.best_per_approach(found.grasps, math.radians(15))) == 24


def test_a_model_wider_than_the_stroke_gives_none_with_a_clear_reason():
    wide = Shape("cylinder", (0.0646, 0.2351), make_transform((0.0, 0.0, 0.2351 / 2)))     # the coffee can
    found = gs.synthesize_from_shapes("coffecan", [wide], 1.424, (0, 0, 0.08), 1.35)
    assert found.grasps == [] and set(found.rejected) <= {"too_wide", "not_horizontal"}
    assert "no antipodal pair fits the WSG50" in found.reason and "0.129" in found.reason
    assert f"{wsg50.MAX_GAP_M:.3f}" in found.reason
    # and the generated coffee can model says the same
    assert "no antipodal pair fits" in gs.synthesize_grasps("coffecan").reason


def test_a_grip_too_weak_gives_none_and_says_so():
    found = gs.synthesize_from_shapes("heavy", [box((0.055, 0.085, 0.15))], 20.0, (0, 0, 0.075), 0.5,
                                      gs.SynthesisConfig(grip_force_n=20.0))
    assert found.grasps == [] and found.rejected["grip_force"] > 0 and "grip_force" in found.reason


def test_a_pad_turned_against_a_face_is_rejected_and_a_low_object_clears_no_table():
    # a flat box 20 mm high: the housing (25 mm half height) would hit the table at any grasp height
    low = gs.synthesize_from_shapes("flat", [box((0.05, 0.05, 0.02))], 0.1, (0, 0, 0.01), 1.0)
    assert low.grasps == [] and set(low.rejected) <= {"table", "not_horizontal"}
    # a box turned 30 deg about z: only the pairs across its faces, none across its edges
    turned = Shape("box", (0.05, 0.07, 0.15), make_transform((0.0, 0.0, 0.075), rpy=(0.0, 0.0, math.radians(30))))
    found = gs.synthesize_from_shapes("turned", [turned], 0.3, (0, 0, 0.075), 1.0)
    assert found.grasps and found.rejected["pads_off_contacts"] > 0
    for g in found.grasps:
        assert yaw_off(g.approach_yaw_rad, math.radians(30), math.pi / 2) < 1e-6


def test_synthesis_is_seeded_and_deterministic():
    config = gs.SynthesisConfig(samples=300, seed=7)
    a = gs.synthesize_grasps("package", config)
    b = gs.synthesize_grasps("package", config)
    c = gs.synthesize_grasps("package", gs.SynthesisConfig(samples=300, seed=8))
    assert a.grasps == b.grasps and a.rejected == b.rejected
    assert a.grasps != c.grasps


@pytest.mark.parametrize("model, widths", [("package", {0.055, 0.085}), ("can", {0.066}), ("milk", {0.071}),
                                           ("bottle", {0.08})])
def test_the_graspable_models_have_grasps_of_their_widths(model, widths):
    found = gs.synthesize_grasps(model, gs.SynthesisConfig(grip_force_n=20.0))
    assert found.grasps, found.reason
    assert {round(g.width_m, 4) for g in found.grasps} == {round(w, 4) for w in widths}


def test_bad_settings_fail_cleanly():
    with pytest.raises(ValueError, match="samples"):
        gs.synthesize_from_shapes("b", [box((0.05, 0.05, 0.1))], 0.1, (0, 0, 0.05), 1.0, gs.SynthesisConfig(samples=0))
    with pytest.raises(ValueError, match="no collision shapes"):
        gs.synthesize_from_shapes("b", [], 0.1, (0, 0, 0.05), 1.0)
    with pytest.raises(ValueError, match="mass and friction"):
        gs.synthesize_from_shapes("b", [box((0.05, 0.05, 0.1))], 0.0, (0, 0, 0.05), 1.0)
    with pytest.raises(ValueError, match="unknown model"):
        gs.synthesize_grasps("spoon")
