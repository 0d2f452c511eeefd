"""Several objects on the pick pad (issue 16): identify them in the Kinect cloud, take the requested one as the
target and every other one as a collision object of the planning scene.

``IdentifyingEstimator`` is the pipeline's ``Estimator`` for scenes of several objects: it runs
``rovi_vision.depth.identify.Identifier`` (segmentation into clusters, a pose for each cluster against every model
of its library, a label with a score or ``unknown``) on a fresh world-frame cloud. The target's estimate is the
best-scoring detection labelled with the requested model (none: not found, retried like any estimate); an
``unknown`` detection is never the target. Every other detection, known or unknown, becomes a ``SeenObject``:
a known one is its model at its (upright) pose, an unknown one a vertical cylinder around the cloud points nearest
to it (the Kinect sees one side: the radius is grown by ``unknown_margin_m``).

``match_detections`` (evaluation only, from the ground truth) pairs each true object with the nearest detection
for the identification confusion matrix.
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ros_utils import transforms as tf
from rovi_system.scenario import PICK_AREA_XY

from .config import IdentifyConfig
from .perception import CloudEstimator, Estimate

UNKNOWN = "unknown"          # rovi_vision.depth.identify.UNKNOWN (checked when the identifier is built)
MISSED = "missed"            # a true object no detection lies near (confusion matrix)
SPURIOUS = "none"            # a detection no true object lies near


@dataclasses.dataclass
class SeenObject:
    """A detection that is not the target, as the planning scene gets it: ``label`` a model (its collision
    geometry at ``world_T_obj``) or ``unknown`` (a cylinder of ``radius_m`` and ``height_m`` standing at
    ``world_T_obj``, its origin on the pad)."""
    name: str
    label: str
    world_T_obj: np.ndarray
    score: float
    radius_m: float = 0.0
    height_m: float = 0.0

    @property
    def known(self) -> bool:
        return self.label != UNKNOWN


class IdentifyingEstimator(CloudEstimator):
    """The target among several objects, from identification on the Kinect cloud (RANSAC + ICP per cluster and
    model, then scoring). ``last_detections``: every detection of the last call (evaluation, the row);
    ``last_seen``: the detections but the target's, as ``SeenObject``s."""
    method = "ransac"

    def __init__(self, config: Optional[IdentifyConfig] = None):
        from rovi_vision.depth import identify as rv_identify
        from rovi_vision.depth import params as depth_params

        if rv_identify.UNKNOWN != UNKNOWN:
            raise RuntimeError(f"rovi_vision's unknown label is {rv_identify.UNKNOWN!r}, not {UNKNOWN!r}")
        self.config = config or IdentifyConfig()
        depth = depth_params.from_dict(depth_params.DepthPoseParams, dict(self.config.depth), "identify.depth")
        params = rv_identify.IdentifyParams(**dict(self.config.params))
        self._identify = rv_identify
        self._params = params
        self._depth = depth
        self._identifier = None
        self.last_cloud = None
        self.last_detections: List[object] = []
        self.last_seen: List[SeenObject] = []
        self.last_runtime_s = math.nan

    def identifier(self, seed: int):
        """The Identifier, its k-means pieces seeded from ``seed``: built once, its models prepared once (the
        seed only moves the split of touching objects)."""
        if self._identifier is None:
            library = list(self.config.library) or None
            self._identifier = self._identify.Identifier(library, self._params, self._depth)
        self._identifier.params = dataclasses.replace(self._params, seed=int(seed) % (2 ** 32))
        return self._identifier

    def prepare(self, model_name: str) -> None:
        self.identifier(0).prepare()

    def library(self) -> List[str]:
        """The models identification knows (a model outside it should be labelled unknown)."""
        return list(self.identifier(0).library)

    def estimate_cloud(self, cloud_world: np.ndarray, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        from rovi_vision.estimators import EstimateStatus
        t0 = time.perf_counter()
        detections = list(self.identifier(seed + attempt).identify(cloud_world))
        self.last_detections = detections
        runtime = self.last_runtime_s = time.perf_counter() - t0
        matching = [i for i, d in enumerate(detections) if d.label == model_name]
        if not matching:
            self.last_seen = self._seen(cloud_world, detections, None)
            labels = sorted(d.label for d in detections)
            return Estimate(self.method, model_name, False, np.full((4, 4), np.nan), 0.0,
                            f"no detection labelled {model_name} (labels: {labels})", runtime, int(len(cloud_world)),
                            EstimateStatus.not_found)
        best = max(matching, key=lambda i: detections[i].score)
        self.last_seen = self._seen(cloud_world, detections, best)
        target = detections[best]
        return Estimate(self.method, model_name, True, np.asarray(target.world_T_obj, dtype=float),
                        float(target.score), "", runtime, int(len(cloud_world)), EstimateStatus.found)

    def _seen(self, cloud_world: np.ndarray, detections, target_index: Optional[int]) -> List[SeenObject]:
        cfg = self.config
        cloud = np.asarray(cloud_world, dtype=float).reshape(-1, 3)
        cloud = cloud[np.all(np.isfinite(cloud), axis=1)]
        x0, x1, y0, y1 = PICK_AREA_XY
        above = cloud[(cloud[:, 2] > cfg.pad_top_z_m + cfg.min_height_m) & (cloud[:, 0] >= x0) & (cloud[:, 0] <= x1)
                      & (cloud[:, 1] >= y0) & (cloud[:, 1] <= y1)]
        centres = np.array([np.asarray(d.world_T_obj, dtype=float)[:2, 3] for d in detections]).reshape(-1, 2)
        seen = []
        for i, d in enumerate(detections):
            if i == target_index:
                continue
            T = np.asarray(d.world_T_obj, dtype=float)
            name = f"seen_{i}"
            if d.label != UNKNOWN:
                upright = tf.make_transform(T[:3, 3]) @ tf.rot_z(tf.yaw_of(T))
                seen.append(SeenObject(name, d.label, upright, float(d.score)))
                continue
            radius, height = _cylinder_around(above, centres, i, cfg)
            stand = tf.make_transform((T[0, 3], T[1, 3], cfg.pad_top_z_m))
            seen.append(SeenObject(name, UNKNOWN, stand, float(d.score), radius, height))
        return seen


def _cylinder_around(above: np.ndarray, centres: np.ndarray, index: int, cfg: IdentifyConfig) -> Tuple[float, float]:
    """(radius, height) [m] of the vertical cylinder about detection ``index``'s xy that holds the points above the
    pad nearer to it than to any other detection and within ``unknown_gather_m``, grown by ``unknown_margin_m``."""
    if len(above) == 0:
        return cfg.unknown_margin_m + 0.05, 0.25
    d = np.linalg.norm(above[:, None, :2] - centres[None, :, :], axis=2)
    own = (np.argmin(d, axis=1) == index) & (d[:, index] <= cfg.unknown_gather_m)
    if not own.any():
        return cfg.unknown_margin_m + 0.05, 0.25
    radius = float(d[own, index].max()) + cfg.unknown_margin_m
    height = float(above[own, 2].max() - cfg.pad_top_z_m) + cfg.unknown_margin_m
    return radius, height


def match_detections(truth: Sequence[Tuple[str, np.ndarray]], detections, library: Sequence[str],
                     max_distance_m: float = 0.05) -> List[Tuple[str, str]]:
    """EVALUATION ONLY: (true label, detected label) pairs for the confusion matrix. ``truth``: (model,
    world_T_obj) of every object on the pad; a true model outside ``library`` should be labelled ``unknown``, so
    its true label is ``unknown``. Greedy by xy distance, nearest pairs first, within ``max_distance_m``; a true
    object left over gives (label, ``missed``), a detection left over (``none``, label)."""
    known = set(library)
    pairs = []
    for i, (_, T) in enumerate(truth):
        for j, d in enumerate(detections):
            dist = float(np.hypot(*(np.asarray(d.world_T_obj)[:2, 3] - np.asarray(T)[:2, 3])))
            if dist <= max_distance_m:
                pairs.append((dist, i, j))
    used_t, used_d, out = set(), set(), []
    for _, i, j in sorted(pairs):
        if i in used_t or j in used_d:
            continue
        used_t.add(i), used_d.add(j)
        model = truth[i][0]
        out.append((model if model in known else UNKNOWN, detections[j].label))
    for i, (model, _) in enumerate(truth):
        if i not in used_t:
            out.append((model if model in known else UNKNOWN, MISSED))
    for j, d in enumerate(detections):
        if j not in used_d:
            out.append((SPURIOUS, d.label))
    return out
