"""Background differencing under strong, clipped image noise (rovi_vision.rgb.silhouette)."""
import numpy as np
import pytest

from rovi_vision.rgb.silhouette import ForegroundExtractor


def _scene(rng, sigma):
    background = np.full((120, 160, 3), 128, np.uint8)
    background[:, :50] = 5                       # a dark link (the robot) in view
    image = background.copy()
    image[40:80, 90:120] = (40, 200, 230)        # the object
    noisy = np.clip(image + rng.normal(0.0, sigma, image.shape), 0, 255).astype(np.uint8)
    return background, noisy


@pytest.mark.parametrize("sigma", [0.0, 90.0, 150.0])
def test_the_object_and_not_the_dark_region_is_the_blob(sigma):
    background, noisy = _scene(np.random.default_rng(0), sigma)
    mask, area = ForegroundExtractor(background).mask(noisy)
    ys, xs = np.nonzero(mask)
    assert 0.7 * 1200 < area < 1.5 * 1200
    assert xs.min() > 80 and 30 < ys.mean() < 90


def test_noise_estimate_ignores_saturated_pixels():
    background, noisy = _scene(np.random.default_rng(1), 60.0)
    sigma = ForegroundExtractor(background).noise_sigma(noisy, (0, 0, 160, 120))
    assert sigma == pytest.approx(60.0, rel=0.15)
