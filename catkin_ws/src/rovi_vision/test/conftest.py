"""Shared synthetic scenes (rendered once per test session: ray casting takes ~0.5 s)."""
import functools

import numpy as np
import pytest

from rovi_vision.depth import synthetic

MILK_TRUTH = dict(x_m=0.42, y_m=1.05, yaw_rad=0.7)


@functools.lru_cache(maxsize=None)
def _render(kind: str) -> np.ndarray:
    milk = synthetic.SceneObject(synthetic.MILK, synthetic.object_pose(**MILK_TRUTH))
    bottle = synthetic.SceneObject(synthetic.Cylinder(), synthetic.object_pose(0.2, 1.1, 0.0))
    objects = {"milk": [milk], "milk_clutter": [milk, bottle], "bottle": [bottle], "table": []}[kind]
    cloud = synthetic.render_depth_scene(objects)
    cloud.setflags(write=False)
    return cloud


@pytest.fixture
def milk_truth():
    """The milk pose in the rendered scenes: dict(x_m, y_m, yaw_rad)."""
    return dict(MILK_TRUTH)


@pytest.fixture
def scene():
    """scene(kind) -> read-only (307200, 3) world-frame Kinect-like cloud; kinds: milk, milk_clutter,
    bottle, table."""
    return _render
