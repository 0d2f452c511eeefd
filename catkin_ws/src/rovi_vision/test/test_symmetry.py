"""Symmetry-aware yaw: canonical range, errors modulo the period, canonical poses."""
import math

import numpy as np
import pytest

import rovi_vision as rv
from ros_utils import transforms


def test_milk_yaw_is_reduced_to_half_open_range():
    assert rv.canonical_yaw(0.3, 2) == pytest.approx(0.3)
    assert rv.canonical_yaw(0.3 + math.pi, 2) == pytest.approx(0.3)
    assert rv.canonical_yaw(-math.pi / 2, 2) == pytest.approx(-math.pi / 2)
    assert rv.canonical_yaw(math.pi / 2, 2) == pytest.approx(-math.pi / 2)
    yaws = np.linspace(-10, 10, 101)
    reduced = rv.canonical_yaw(yaws, 2)
    assert np.all(reduced >= -math.pi / 2) and np.all(reduced < math.pi / 2)
    np.testing.assert_allclose(np.cos(2 * reduced), np.cos(2 * yaws), atol=1e-12)


def test_yaw_error_modulo_symmetry():
    assert rv.yaw_error(math.pi + 0.01, 0.0, 2) == pytest.approx(0.01)
    assert rv.yaw_error(0.01, math.pi, 2) == pytest.approx(0.01)
    assert rv.yaw_error(math.pi + 0.01, 0.0, 1) == pytest.approx(-math.pi + 0.01)
    assert rv.yaw_error(math.pi / 2 + 0.1, 0.0, 4) == pytest.approx(0.1)
    assert rv.yaw_error(2.0, -1.0, 0) == 0.0  # continuous symmetry: any yaw is right
    assert rv.yaw_error(1.4, -1.4, 2) == pytest.approx(2.8 - math.pi)


def test_canonical_pose_is_the_same_physical_pose():
    T = transforms.make_transform((0.4, 1.05, 0.75), rpy=(0.0, 0.0, 2.5))
    C = rv.canonical_pose(T, 2)
    assert rv.yaw_of(C) == pytest.approx(2.5 - math.pi)
    np.testing.assert_allclose(C[:3, 3], T[:3, 3])
    np.testing.assert_allclose(C[:3, 2], T[:3, 2], atol=1e-12)  # same axis, turned by pi about it
    assert np.linalg.det(C[:3, :3]) == pytest.approx(1.0)


@pytest.mark.parametrize("order", [-1, 1.5, True])
def test_bad_order_raises(order):
    with pytest.raises(ValueError, match="symmetry_order"):
        rv.canonical_yaw(0.0, order)


def test_yaw_error_at_order_zero_is_zero_for_every_yaw():
    """Order 0 (rotationally symmetric about z): every yaw is right, floats and arrays alike."""
    estimates = np.linspace(-7.0, 7.0, 29)
    np.testing.assert_array_equal(rv.yaw_error(estimates, 0.3, 0), np.zeros_like(estimates))
    assert rv.yaw_error(math.pi, 0.0, 0) == 0.0
    with pytest.raises(ValueError, match="symmetry_order"):
        rv.yaw_error(0.1, 0.0, -1)
