"""rovi_models' milk print shows in pybullet's TinyRenderer (DIRECT), the right way up and on the right faces.

A check of the model's texture coordinates and materials, with pybullet's renderer as the independent reference;
it lives in bullet_sim because bullet_sim is the only package that imports pybullet.
"""
import numpy as np
import pybullet
import pytest

import rovi_models
from rovi_models.texture import PRINT_COLOURS


@pytest.fixture
def client():
    cid = pybullet.connect(pybullet.DIRECT)
    yield cid
    pybullet.disconnect(cid)


def _render(cid, eye, target, up=(0.0, 0.0, 1.0), size=160):
    view = pybullet.computeViewMatrix(eye, target, up)
    projection = pybullet.computeProjectionMatrixFOV(40.0, 1.0, 0.01, 5.0)
    w, h, rgb, _, seg = pybullet.getCameraImage(size, size, view, projection, renderer=pybullet.ER_TINY_RENDERER,
                                                physicsClientId=cid)
    return np.reshape(rgb, (h, w, 4))[:, :, :3].astype(float) / 255.0, np.reshape(seg, (h, w))


def _hue_fraction(pixels, colour, tol=0.12):
    """Share of pixels whose chromaticity (rgb / sum) is that of the colour (shading changes only brightness)."""
    chroma = pixels / np.maximum(pixels.sum(axis=1, keepdims=True), 1e-6)
    target = np.array(colour) / sum(colour)
    return float(np.mean(np.linalg.norm(chroma - target, axis=1) < tol * 0.5))


def test_milk_print_is_rendered_on_the_front(client):
    body = pybullet.loadURDF(rovi_models.model_urdf("milk"), physicsClientId=client)
    image, seg = _render(client, (0.0, 0.45, 0.11), (0.0, 0.0, 0.11))
    rows = np.nonzero((seg == body).any(axis=1))[0]
    top, bottom = rows.min(), rows.max()
    carton = seg == body
    upper = image[:top + (bottom - top) // 2][carton[:top + (bottom - top) // 2]]
    lower = image[top + 3 * (bottom - top) // 4:][carton[top + 3 * (bottom - top) // 4:]]
    # Front face (+y): the red logo in the upper half, the blue band at the bottom (so v is not flipped).
    assert _hue_fraction(upper, PRINT_COLOURS["logo_red"]) > 0.03
    assert _hue_fraction(lower, PRINT_COLOURS["front_blue"]) > 0.5
    assert _hue_fraction(upper, PRINT_COLOURS["front_blue"]) < 0.3


def test_milk_print_differs_between_sides_and_roof_slopes(client):
    body = pybullet.loadURDF(rovi_models.model_urdf("milk"), physicsClientId=client)
    plus_x, seg = _render(client, (0.45, 0.0, 0.09), (0.0, 0.0, 0.09))
    assert _hue_fraction(plus_x[seg == body], PRINT_COLOURS["side_red"]) > 0.5
    minus_x, seg = _render(client, (-0.45, 0.0, 0.09), (0.0, 0.0, 0.09))
    assert _hue_fraction(minus_x[seg == body], PRINT_COLOURS["side_green"]) > 0.5
    # Seen from above with image up = world +y: the +x roof slope (dark blue) is on the right half.
    top, seg = _render(client, (0.0, 0.0, 0.6), (0.0, 0.0, 0.1), up=(0.0, 1.0, 0.0))
    half = top.shape[1] // 2
    right, left = top[:, half:][seg[:, half:] == body], top[:, :half][seg[:, :half] == body]
    assert _hue_fraction(right, PRINT_COLOURS["roof_blue"]) > 0.4
    assert _hue_fraction(left, PRINT_COLOURS["roof_orange"]) > 0.4
