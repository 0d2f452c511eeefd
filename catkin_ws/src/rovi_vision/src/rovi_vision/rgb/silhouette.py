"""Silhouette checks for LineMod hypotheses: a background-difference mask of the scene and the exact silhouette
of the object (the convex hull of its projected hull vertices) at a hypothesised pose."""
from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np

from ros_utils import transforms as tf

from .camera import PinholeCamera
from .exceptions import LinemodParamError
from .objects import ObjectModel

_SUBPIXEL_BITS = 4


@dataclasses.dataclass
class ForegroundParams:
    """Background subtraction that survives strong image noise: blur both images, then threshold the difference."""

    blur_sigma_px: float = 2.5
    diff_threshold: float = 28.0      # max over channels of |blur(image) - blur(background)| [intensity]
    open_px: int = 1
    min_area_px: int = 400            # smaller foreground blobs are no object

    def validate(self):
        if not (self.blur_sigma_px >= 0 and self.diff_threshold > 0 and self.open_px >= 0 and self.min_area_px >= 1):
            raise LinemodParamError(f"ForegroundParams: need blur_sigma_px >= 0, diff_threshold > 0, open_px >= 0, "
                                    f"min_area_px >= 1; got {self}")


def _blur(image, sigma):
    return image if sigma <= 0 else cv2.GaussianBlur(image, (0, 0), sigma)


class ForegroundExtractor:
    """Mask (uint8, 255 = foreground) of what differs from the empty scene, largest blob only."""

    def __init__(self, background_bgr: np.ndarray, params: ForegroundParams | None = None):
        self.params = params or ForegroundParams()
        self.params.validate()
        if background_bgr is None or background_bgr.ndim != 3 or background_bgr.shape[2] != 3:
            raise LinemodParamError("ForegroundExtractor: background_bgr must be an (H, W, 3) image")
        self._raw = background_bgr.astype(np.float32)
        self._background = _blur(self._raw, self.params.blur_sigma_px)
        self._noisy_backgrounds = {}  # noise-sigma bucket -> blurred expected background under clipped noise

    def noise_sigma(self, image_bgr: np.ndarray, roi) -> float:
        """Robust estimate of the image noise: 1.4826 MAD of image - background over the unsaturated pixels."""
        u0, v0, u1, v1 = roi
        bg = self._raw[v0:v1:2, u0:u1:2]
        d = image_bgr[v0:v1:2, u0:u1:2].astype(np.float32) - bg
        d = d[(bg > 40) & (bg < 215)]
        return float(1.4826 * np.median(np.abs(d - np.median(d)))) if d.size else 0.0

    def expected_background(self, sigma: float) -> np.ndarray:
        """The blurred background as a noisy image of it looks on average: Gaussian noise of sigma clipped to
        [0, 255] has a non-zero mean near black and white (about +0.4 sigma at 0), which plain differencing
        reports as change (the robot's dark links under strong noise)."""
        bucket = int(round(sigma / 4.0))
        if bucket < 3:  # sigma < 10: the clipping bias is below the threshold
            return self._background
        cached = self._noisy_backgrounds.get(bucket)
        if cached is None:
            from scipy.special import ndtr
            s = 4.0 * bucket
            b = self._raw
            lo, hi = (0.0 - b) / s, (255.0 - b) / s
            pdf = lambda z: np.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)  # noqa: E731
            mean = 255.0 * (1.0 - ndtr(hi)) + b * (ndtr(hi) - ndtr(lo)) + s * (pdf(lo) - pdf(hi))
            cached = _blur(mean.astype(np.float32), self.params.blur_sigma_px)
            self._noisy_backgrounds[bucket] = cached
        return cached

    @property
    def background_bgr(self) -> np.ndarray:
        """The empty scene (uint8 BGR)."""
        return np.clip(self._raw, 0, 255).astype(np.uint8)

    def blobs(self, image_bgr: np.ndarray, roi=None):
        """(n, labels, stats) of cv2.connectedComponentsWithStats on the changed pixels inside ``roi`` (u0, v0, u1,
        v1; labels and stats relative to it): label 0 is the unchanged background."""
        if image_bgr.shape != self._background.shape:
            raise LinemodParamError(f"ForegroundExtractor: image {image_bgr.shape} != background "
                                    f"{self._background.shape}")
        p = self.params
        u0, v0, u1, v1 = roi if roi is not None else (0, 0, image_bgr.shape[1], image_bgr.shape[0])
        background = self.expected_background(self.noise_sigma(image_bgr, (u0, v0, u1, v1)))
        img = _blur(image_bgr[v0:v1, u0:u1].astype(np.float32), p.blur_sigma_px)
        diff = np.abs(img - background[v0:v1, u0:u1]).max(axis=2)
        m = np.where(diff > p.diff_threshold, 255, 0).astype(np.uint8)
        if p.open_px:
            k = np.ones((3, 3), np.uint8)
            m = cv2.dilate(cv2.erode(m, k, iterations=p.open_px), k, iterations=p.open_px)
        return cv2.connectedComponentsWithStats(m, connectivity=8)[:3]

    def mask(self, image_bgr: np.ndarray, roi=None) -> tuple[np.ndarray, int]:
        """(mask of the largest changed blob, its area in px); ``roi`` (u0, v0, u1, v1) limits the search."""
        u0, v0, u1, v1 = roi if roi is not None else (0, 0, image_bgr.shape[1], image_bgr.shape[0])
        n, labels, stats = self.blobs(image_bgr, (u0, v0, u1, v1))
        full = np.zeros(image_bgr.shape[:2], np.uint8)
        if n <= 1:
            return full, 0
        best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        area = int(stats[best, cv2.CC_STAT_AREA])
        full[v0:v1, u0:u1] = np.where(labels == best, 255, 0).astype(np.uint8)
        return full, area


def pose_from_xy_yaw(x_m: float, y_m: float, yaw_rad: float, z_m: float) -> np.ndarray:
    return tf.make_transform((x_m, y_m, z_m), rpy=(0.0, 0.0, yaw_rad))


class SilhouetteScorer:
    """Soft IoU between the object's projected silhouette at a pose and a fixed foreground mask (one window)."""

    def __init__(self, camera: PinholeCamera, obj: ObjectModel, foreground: np.ndarray, window,
                 valid: np.ndarray | None = None):
        """``valid`` (uint8 mask of the full image, 255 = comparable): silhouettes are clipped to it, where the
        foreground can be told from its background (the pad: pad_foreground.PadForeground.valid)."""
        self.camera, self.obj = camera, obj
        u0, v0, u1, v1 = window
        self.valid = None if valid is None else np.where(valid[v0:v1, u0:u1] > 0, 255, 0).astype(np.uint8)
        # camera.project gives continuous coordinates with pixel edges at integers (OpenGL, the renderers);
        # OpenCV rasterises with pixel centres at integers
        self.origin = np.array([u0, v0], float) + 0.5
        self.fg = np.where(foreground[v0:v1, u0:u1] > 0, 255, 0).astype(np.uint8)
        self.fg_area = float(np.count_nonzero(foreground))
        self._canvas = np.zeros(self.fg.shape, np.uint8)
        self._P = camera.K @ camera.optical_T_world[:3, :]   # world -> homogeneous pixels
        self._hull = obj.hull_obj

    def _project_xy_yaw(self, x_m, y_m, yaw_rad, z_m):
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
        h = self._hull
        pw = np.empty((len(h), 4))
        pw[:, 0] = c * h[:, 0] - s * h[:, 1] + x_m
        pw[:, 1] = s * h[:, 0] + c * h[:, 1] + y_m
        pw[:, 2] = h[:, 2] + z_m
        pw[:, 3] = 1.0
        q = pw @ self._P.T
        if np.any(q[:, 2] <= 0):
            return None
        return q[:, :2] / q[:, 2:3]

    def silhouette_xy_yaw(self, x_m, y_m, yaw_rad, z_m) -> tuple[np.ndarray, float]:
        """(anti-aliased uint8 silhouette in the window, its full polygon area in px) of an upright pose."""
        self._canvas[:] = 0
        uv = self._project_xy_yaw(x_m, y_m, yaw_rad, z_m)
        if uv is None:
            return self._canvas, 0.0
        hull = cv2.convexHull(uv.astype(np.float32))
        area = float(cv2.contourArea(hull))
        pts = np.round((hull.reshape(-1, 2) - self.origin) * (1 << _SUBPIXEL_BITS)).astype(np.int32)
        cv2.fillConvexPoly(self._canvas, pts, 255, lineType=cv2.LINE_AA, shift=_SUBPIXEL_BITS)
        return self._canvas, area

    def iou_xy_yaw(self, x_m, y_m, yaw_rad, z_m) -> float:
        """Soft intersection over union; silhouette parts outside the window count as misses."""
        s, area = self.silhouette_xy_yaw(x_m, y_m, yaw_rad, z_m)
        if self.valid is not None:
            s = cv2.min(s, self.valid)
            area = float(cv2.sumElems(s)[0]) / 255.0
        inter = float(cv2.sumElems(cv2.min(s, self.fg))[0]) / 255.0
        union = self.fg_area + area - inter
        return inter / union if union > 0 else 0.0

    def iou(self, world_T_obj) -> float:
        """IoU at an upright pose given as a 4x4 transform (its yaw and translation are used)."""
        T = np.asarray(world_T_obj, float)
        return self.iou_xy_yaw(T[0, 3], T[1, 3], math.atan2(T[1, 0], T[0, 0]), T[2, 3])


@dataclasses.dataclass
class RefineParams:
    """Pattern search on (x, y, yaw) that maximises the silhouette IoU around a LineMod hypothesis."""

    enabled: bool = True
    step_xy_m: float = 0.004
    step_yaw_rad: float = math.radians(3.0)
    min_step_xy_m: float = 0.0005
    min_step_yaw_rad: float = math.radians(0.5)
    max_shift_m: float = 0.03             # from the hypothesis
    max_yaw_change_rad: float = math.radians(12.0)
    max_evaluations: int = 300

    def validate(self):
        if not (0 < self.min_step_xy_m <= self.step_xy_m and 0 < self.min_step_yaw_rad <= self.step_yaw_rad):
            raise LinemodParamError(f"RefineParams: need 0 < min_step <= step for xy and yaw; got {self}")
        if not (self.max_shift_m >= 0 and self.max_yaw_change_rad >= 0 and self.max_evaluations >= 1):
            raise LinemodParamError(f"RefineParams: max_shift_m, max_yaw_change_rad >= 0 and max_evaluations >= 1 "
                                    f"required; got {self}")


def refine_pose(scorer: SilhouetteScorer, x_m, y_m, yaw_rad, z_m, params: RefineParams):
    """(x, y, yaw, iou, evaluations) after a compass search from the hypothesis, within the allowed box."""
    start = np.array([x_m, y_m, yaw_rad], float)
    best = start.copy()
    best_iou = scorer.iou_xy_yaw(*best, z_m)
    steps = np.array([params.step_xy_m, params.step_xy_m, params.step_yaw_rad])
    min_steps = np.array([params.min_step_xy_m, params.min_step_xy_m, params.min_step_yaw_rad])
    limits = np.array([params.max_shift_m, params.max_shift_m, params.max_yaw_change_rad])
    evals = 1
    while np.any(steps >= min_steps) and evals < params.max_evaluations:
        improved = False
        for axis in range(3):
            if steps[axis] < min_steps[axis]:
                continue
            for sign in (1.0, -1.0):
                cand = best.copy()
                cand[axis] += sign * steps[axis]
                if abs(cand[axis] - start[axis]) > limits[axis] + 1e-12:
                    continue
                iou = scorer.iou_xy_yaw(*cand, z_m)
                evals += 1
                if iou > best_iou + 1e-6:
                    best, best_iou, improved = cand, iou, True
                    break
        if not improved:
            steps = steps / 2.0
    return best[0], best[1], best[2], best_iou, evals
