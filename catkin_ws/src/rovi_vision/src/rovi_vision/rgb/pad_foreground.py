"""The object's silhouette where no image of the empty scene exists (the pipeline's offline templates): the pick
pad is one flat colour, so on the pad what differs from that colour is the object.

``PadForeground.mask`` measures the pad's colour in the image itself (the median over the pad's pixels, so the
lighting need not be known), marks the pad pixels that differ from it, and keeps the connected blob that overlaps
a hypothesis' silhouette most (not the largest: the robot's links can cover the pad's far edge). ``valid`` is the
pad's own mask: silhouettes are compared only there (``SilhouetteScorer(valid=...)``), since off the pad the
object's top stands over the table or the floor, where its colour is not known to differ.
"""
from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from .camera import PinholeCamera
from .exceptions import LinemodParamError


@dataclasses.dataclass
class PadForegroundParams:
    """Where the pad is (world frame, m) and how a pixel is told from it."""

    enabled: bool = True
    pad_xy_m: tuple[float, float, float, float] = (0.0, 0.8, 0.9018, 1.2)   # x min, max, y min, max
    pad_z_m: float = 0.75
    inset_px: int = 2                 # pad pixels this close to its edge are left out (mixed with the table)
    blur_sigma_px: float = 1.5        # image noise
    diff_threshold: float = 30.0      # max over channels of |blur(image) - pad colour| [intensity]
    open_px: int = 1
    min_area_px: int = 150            # a smaller blob is no object
    near_px: int = 30                 # the blob is cut this far around the hypothesis (the robot's links touch it)

    def validate(self):
        x0, x1, y0, y1 = self.pad_xy_m
        if not (x0 < x1 and y0 < y1):
            raise LinemodParamError(f"PadForegroundParams.pad_xy_m must be (x min < x max, y min < y max), got "
                                    f"{self.pad_xy_m}")
        if not (self.inset_px >= 0 and self.blur_sigma_px >= 0 and self.diff_threshold > 0 and self.open_px >= 0
                and self.min_area_px >= 1 and self.near_px >= 0):
            raise LinemodParamError(f"PadForegroundParams: need inset_px, blur_sigma_px, open_px, near_px >= 0, "
                                    f"diff_threshold > 0, min_area_px >= 1; got {self}")


class PadForeground:
    """Foreground masks (uint8, 255) of what stands on the pick pad, for one camera."""

    def __init__(self, camera: PinholeCamera, params: PadForegroundParams | None = None):
        self.params = params or PadForegroundParams()
        self.params.validate()
        p = self.params
        x0, x1, y0, y1 = p.pad_xy_m
        corners = np.array([[x0, y0, p.pad_z_m], [x1, y0, p.pad_z_m], [x1, y1, p.pad_z_m], [x0, y1, p.pad_z_m]])
        uv, _ = camera.project(corners)
        self.valid = np.zeros((camera.height_px, camera.width_px), np.uint8)
        cv2.fillConvexPoly(self.valid, np.round(uv - 0.5).astype(np.int32), 255)
        if p.inset_px:
            self.valid = cv2.erode(self.valid, np.ones((2 * p.inset_px + 1,) * 2, np.uint8))
        if not self.valid.any():
            raise LinemodParamError(f"PadForeground: the pad {p.pad_xy_m} is not in the camera's view")
        self._pad_pixels = self.valid > 0

    def pad_colour(self, image_bgr: np.ndarray) -> np.ndarray:
        """The pad's colour in this image (per-channel median over its pixels; the object covers few of them)."""
        return np.median(image_bgr[self._pad_pixels].reshape(-1, 3), axis=0).astype(np.float32)

    def mask(self, image_bgr: np.ndarray, near: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """(mask of the blob on the pad that overlaps ``near`` most, cut to ``near_px`` around ``near``, or the
        largest blob when ``near`` is None; its area in px)."""
        p = self.params
        if image_bgr.shape[:2] != self.valid.shape:
            raise LinemodParamError(f"PadForeground: image {image_bgr.shape} does not fit the camera "
                                    f"{self.valid.shape[::-1]}")
        img = image_bgr.astype(np.float32)
        if p.blur_sigma_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), p.blur_sigma_px)
        diff = np.abs(img - self.pad_colour(image_bgr)).max(axis=2)
        m = np.where((diff > p.diff_threshold) & self._pad_pixels, 255, 0).astype(np.uint8)
        if p.open_px:
            k = np.ones((3, 3), np.uint8)
            m = cv2.dilate(cv2.erode(m, k, iterations=p.open_px), k, iterations=p.open_px)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(m, connectivity=8)
        full = np.zeros_like(m)
        if n <= 1:
            return full, 0
        areas = stats[1:, cv2.CC_STAT_AREA]
        if near is not None and np.any(near):
            overlap = np.bincount(labels[near > 0].ravel(), minlength=n)[1:]
            best = 1 + int(np.argmax(overlap)) if overlap.max() > 0 else 1 + int(np.argmax(areas))
        else:
            best = 1 + int(np.argmax(areas))
        full[labels == best] = 255
        if near is not None and np.any(near) and p.near_px:
            full = cv2.min(full, cv2.dilate(np.where(near > 0, 255, 0).astype(np.uint8),
                                            np.ones((2 * p.near_px + 1,) * 2, np.uint8)))
        area = int(np.count_nonzero(full))
        if area < p.min_area_px:
            return np.zeros_like(m), area
        return full, area
