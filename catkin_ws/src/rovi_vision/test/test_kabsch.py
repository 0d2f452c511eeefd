"""Kabsch: exact on exact correspondences, a proper rotation on reflected-looking inputs, errors."""
import numpy as np
import pytest

import rovi_vision as rv
from ros_utils import transforms


def _random_transform(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return transforms.make_transform(rng.uniform(-1, 1, 3), quat_xyzw=q)


@pytest.mark.parametrize("seed", range(5))
def test_exact_correspondences_give_the_transform(seed):
    rng = np.random.default_rng(seed)
    T = _random_transform(rng)
    src = rng.uniform(-0.2, 0.2, (50, 3))
    dst = src @ T[:3, :3].T + T[:3, 3]
    est = rv.kabsch(src, dst)
    np.testing.assert_allclose(est, T, atol=1e-12)


def test_three_points_suffice():
    T = transforms.make_transform((0.1, -0.2, 0.3), rpy=(0.3, -0.2, 1.0))
    src = np.array([[0.0, 0, 0], [0.1, 0, 0], [0, 0.05, 0.02]])
    np.testing.assert_allclose(rv.kabsch(src, src @ T[:3, :3].T + T[:3, 3]), T, atol=1e-12)


def test_reflected_input_gives_a_rotation_not_a_reflection():
    # dst is a mirror image of src (the original's y<->z swap S, det -1): the least-squares
    # *rotation* must be returned, never the reflection that would fit exactly.
    rng = np.random.default_rng(3)
    src = rng.uniform(-0.1, 0.1, (30, 3))
    S = np.array([[1.0, 0, 0], [0, 0, 1], [0, 1, 0]])
    dst = src @ S.T
    T = rv.kabsch(src, dst)
    R = T[:3, :3]
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert not np.allclose(R, S)


def test_planar_points_are_fine():
    src = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])
    T = transforms.make_transform((1, 2, 3), rpy=(0.0, 0.0, 0.5))
    np.testing.assert_allclose(rv.kabsch(src, src @ T[:3, :3].T + T[:3, 3]), T, atol=1e-12)


@pytest.mark.parametrize("src, dst, match", [
    (np.zeros((2, 3)), np.zeros((2, 3)), "at least 3"),
    (np.zeros((4, 3)), np.zeros((5, 3)), "src has 4"),
    (np.zeros((4, 2)), np.zeros((4, 2)), r"\(N,3\)"),
    (np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), "collinear"),
    (np.array([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]]), np.eye(3), "finite"),
])
def test_bad_input_raises_value_error(src, dst, match):
    with pytest.raises(ValueError, match=match):
        rv.kabsch(src, dst)
