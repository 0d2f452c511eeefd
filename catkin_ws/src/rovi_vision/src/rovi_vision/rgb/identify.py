"""LineMod identification of several objects in one top-camera image: every library model's templates, non-maximum
suppression, and "unknown" for what no model explains.

The scene's foreground (background difference, as the single-object detector computes it) is split into blobs.
Each blob of at least min_blob_px is shown to every model's detector alone: the other blobs are painted over with
the background, so that the detector's own foreground step (its largest blob) sees just this one. The best model
whose score (LineMod similarity x silhouette IoU x colour NCC) reaches min_score labels the blob; its silhouette at
the found pose is then removed from the blob, and what is left (touching objects seen from above form one blob) is
identified in turn while it keeps min_blob_px. A blob no model explains is one "unknown" detection at its centroid
on the pad. Detections of all blobs then pass a non-maximum suppression: of two closer than nms_distance_m on the
pad, the lower-scoring one is dropped.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Dict, List, Optional, Sequence

import cv2
import numpy as np

from ros_utils import transforms as tf

from .exceptions import LinemodParamError
from .silhouette import SilhouetteScorer

UNKNOWN = "unknown"


@dataclasses.dataclass
class MultiLinemodParams:
    """min_score: the label threshold in [0, 1]; nms_distance_m: detections closer on the pad are one object;
    min_blob_px: the smallest foreground blob (or blob remainder) that is an object; pad_z_m: the pad's top."""

    min_score: float = 0.35
    nms_distance_m: float = 0.05
    min_blob_px: int = 400
    max_objects: int = 12
    pad_z_m: float = 0.75

    def validate(self) -> "MultiLinemodParams":
        if not (0.0 <= self.min_score <= 1.0):
            raise LinemodParamError(f"MultiLinemodParams.min_score must be in [0, 1], got {self.min_score!r}")
        if not (0.0 <= self.nms_distance_m <= 1.0):
            raise LinemodParamError(f"MultiLinemodParams.nms_distance_m must be in [0, 1] m, got "
                                    f"{self.nms_distance_m!r}")
        if not (1 <= self.min_blob_px <= 10 ** 6 and 1 <= self.max_objects <= 64):
            raise LinemodParamError(f"MultiLinemodParams: min_blob_px in [1, 1e6] and max_objects in [1, 64] "
                                    f"required, got {self.min_blob_px}, {self.max_objects}")
        return self


@dataclasses.dataclass(frozen=True)
class Detection:
    """One object in the image: label (a model or UNKNOWN), world_T_obj (UNKNOWN: the blob's centroid on the pad,
    unrotated), score, cluster_size (the blob's pixels), scores_by_model."""

    label: str
    world_T_obj: np.ndarray
    score: float
    cluster_size: int
    scores_by_model: Dict[str, float]

    @property
    def known(self) -> bool:
        return self.label != UNKNOWN


class MultiLinemod:
    """Multi-object LineMod over a LinemodEstimator's detectors (templates built or loaded once per model)."""

    def __init__(self, estimator, library: Optional[Sequence[str]] = None, params: Optional[MultiLinemodParams] = None,
                 background_bgr: Optional[np.ndarray] = None):
        from .objects import KNOWN_OBJECTS

        self.estimator = estimator
        self.library = tuple(library) if library else tuple(KNOWN_OBJECTS)
        unknown = [m for m in self.library if m not in KNOWN_OBJECTS]
        if unknown:
            from rovi_vision.exceptions import UnknownModelError
            raise UnknownModelError(unknown[0], sorted(KNOWN_OBJECTS))
        self.params = (params if params is not None else MultiLinemodParams()).validate()
        self.background_bgr = background_bgr
        self._detectors: Dict[str, object] = {}

    def prepare(self) -> None:
        for name in self.library:
            self.detector(name)

    def detector(self, name: str):
        if name not in self._detectors:
            self._detectors[name] = self.estimator.detector(name, background_bgr=self.background_bgr)
        return self._detectors[name]

    def _blobs(self, image_bgr: np.ndarray):
        """(the empty scene, [(blob mask uint8 of the full image, area px)] largest first, each >= min_blob_px)."""
        detector = self.detector(self.library[0])
        extractor = detector._foreground
        if extractor is None:
            raise LinemodParamError("MultiLinemod: the detectors have no background image to split the scene with")
        detector._check_image(image_bgr)
        u0, v0, u1, v1 = detector.roi_px
        n, labels, stats = extractor.blobs(image_bgr, detector.roi_px)
        blobs = []
        for i in sorted(range(1, n), key=lambda j: -stats[j, cv2.CC_STAT_AREA]):
            area = int(stats[i, cv2.CC_STAT_AREA])
            if area < self.params.min_blob_px:
                break
            mask = np.zeros(image_bgr.shape[:2], np.uint8)
            mask[v0:v1, u0:u1] = np.where(labels == i, 255, 0)
            blobs.append((mask, area))
        return extractor.background_bgr, blobs

    def identify(self, image_bgr: np.ndarray) -> List[Detection]:
        """The detections in a (H,W,3) uint8 BGR top-camera image, best score first."""
        self.prepare()
        background, blobs = self._blobs(image_bgr)
        out: List[Detection] = []
        for mask, _ in blobs:
            remaining = mask.copy()
            for _ in range(self.params.max_objects):
                area = int(np.count_nonzero(remaining))
                if area < self.params.min_blob_px or len(out) >= self.params.max_objects:
                    break
                alone = np.where(remaining[..., None] > 0, image_bgr, background)
                best, scores = None, {}
                for name in self.library:
                    est = self.detector(name).estimate_pose(np.ascontiguousarray(alone))
                    scores[name] = float(est.score) if est.found else 0.0
                    if est.found and (best is None or est.score > best[1].score):
                        best = (name, est)
                if best is None or best[1].score < self.params.min_score:
                    out.append(self._unknown(remaining, area, scores))
                    break
                name, est = best
                out.append(Detection(name, np.asarray(est.world_T_obj, float), float(est.score), area, scores))
                remaining = self._without_silhouette(remaining, name, est.world_T_obj)
        return self._nms(out)

    def _without_silhouette(self, mask: np.ndarray, name: str, world_T_obj: np.ndarray) -> np.ndarray:
        """The blob minus the model's silhouette at world_T_obj (grown by 3 px), opened to drop slivers."""
        det = self.detector(name)
        h, w = mask.shape
        scorer = SilhouetteScorer(det.model.camera, det.obj, mask, (0, 0, w, h))
        T = np.asarray(world_T_obj, float)
        silhouette, _ = scorer.silhouette_xy_yaw(T[0, 3], T[1, 3], tf.yaw_of(T), T[2, 3])
        grown = cv2.dilate(silhouette, np.ones((7, 7), np.uint8))
        rest = np.where(grown > 0, 0, mask).astype(np.uint8)
        return cv2.morphologyEx(rest, cv2.MORPH_OPEN, np.ones((9, 9), np.uint8))

    def _unknown(self, mask: np.ndarray, area: int, scores: Dict[str, float]) -> Detection:
        ys, xs = np.nonzero(mask)
        camera = self.detector(self.library[0]).model.camera
        p = camera.pixel_to_plane(np.array([[xs.mean() + 0.5, ys.mean() + 0.5]]), self.params.pad_z_m)[0]
        T = np.eye(4)
        T[:3, 3] = p
        return Detection(UNKNOWN, T, max(scores.values()) if scores else 0.0, area, scores)

    def _nms(self, detections: List[Detection]) -> List[Detection]:
        kept: List[Detection] = []
        for d in sorted(detections, key=lambda d: (not d.known, -d.score)):
            if all(math.hypot(*(d.world_T_obj[:2, 3] - k.world_T_obj[:2, 3])) >= self.params.nms_distance_m
                   for k in kept):
                kept.append(d)
        return kept
