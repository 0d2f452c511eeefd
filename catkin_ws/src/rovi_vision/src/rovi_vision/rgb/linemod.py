"""LineMod (OpenCV rgbd, ColorGradient modality) template matching with silhouette post-processing.

Trainer -> model -> detector, each with a parameter dataclass (the shape of the depth registration):

    templates = generate_online(scene, milk_model(), GridParams())        # or generate_offline / a cache
    model = LinemodTrainer(TrainerParams()).train(templates)
    detector = LinemodDetector(model, DetectorParams())
    estimate = detector.estimate_pose(image_bgr)                          # PoseEstimate (world frame)

Post-processing (the report's missing piece): the search is restricted to the background-difference blob,
the top-k LineMod matches are re-ranked by the IoU between the object's exact silhouette at the pose each
implies and that blob, and the best one is refined in (x, y, yaw) by a local search on the same IoU. Without an
image of the empty scene (offline templates, as the pipeline runs), the blob is what differs from the pick pad's
colour on the pad (pad_foreground.py), and silhouettes are compared on the pad only; where that blob does not
explain the best match (IoU below ``min_iou``: the object partly hidden by the robot's links at the pad's far
edge), LineMod's own pose is kept, unrefined. Measured on 20 random milk poses over the whole pad in the
simulated workcell: 19 found, median xy error 1.7 mm (LineMod alone: 3.7 mm); 16 refined, within 3.8 deg of the
true yaw (median 1.0); 3 near the robot's links kept LineMod's pose (up to 9 mm, 5.7 deg). At a template's yaw
(the report's three locations, yaw 0) the yaw stays exact (see ``_refine``).
"""
from __future__ import annotations

import dataclasses
import math
import time

import cv2
import numpy as np

from ros_utils import transforms as tf

from .camera import PinholeCamera
from .exceptions import LinemodError, LinemodParamError
from .objects import ObjectModel
from .pad_foreground import PadForeground, PadForegroundParams
from .silhouette import ForegroundExtractor, ForegroundParams, RefineParams, SilhouetteScorer, refine_pose
from .templates import TemplateSet

WORLD_FRAME = "world"


@dataclasses.dataclass
class TrainerParams:
    """LineMod detector settings. ``t_pyramid`` lists T per pyramid level, finest level first (OpenCV order).

    Default (4, 2), as the original code. The report's {8, 4, 2, 1} works too but measured worse on the full
    2240-template milk set: 10 % of the templates (about 50 x 55 px) have too few features on the 1/8 level,
    92 % of yaws within 10 deg instead of 100 %, and matching takes about 3x longer.
    """

    t_pyramid: tuple[int, ...] = (4, 2)
    num_features: int = 63            # at the finest level; OpenCV halves it on every coarser level
    weak_threshold: float = 10.0      # gradient magnitude for quantisation
    strong_threshold: float = 55.0    # gradient magnitude for template features

    def validate(self):
        t = tuple(self.t_pyramid)
        if not t or any((not isinstance(v, (int, np.integer))) or v < 1 or v > 16 for v in t):
            raise LinemodParamError(f"TrainerParams.t_pyramid must be 1..16 integers, got {self.t_pyramid}")
        if self.num_features >> (len(t) - 1) < 2:
            raise LinemodParamError(f"TrainerParams.num_features={self.num_features} leaves fewer than 2 features on "
                                    f"the coarsest of {len(t)} pyramid levels (need >= {2 << (len(t) - 1)})")
        if not 0 < self.weak_threshold <= self.strong_threshold:
            raise LinemodParamError(f"TrainerParams: need 0 < weak_threshold <= strong_threshold, got "
                                    f"{self.weak_threshold}, {self.strong_threshold}")

    def window_multiples_px(self) -> tuple[int, int]:
        """(width, height) multiples a search window must have.

        With base = lcm(2^(levels-1), T_l 2^l): the height must be a multiple of base (every level's size
        divisible by its T and halvable) and the width a multiple of 16 base: OpenCV 4.6's SIMD similarity
        reads out of bounds (segfault) for other widths; this rule was verified for eleven pyramids here.
        """
        base = 1 << (len(self.t_pyramid) - 1)
        for level, t in enumerate(self.t_pyramid):
            base = math.lcm(base, int(t) << level)
        return 16 * base, base

    def window_border_px(self) -> int:
        """OpenCV refines a match in a 16 x 16 cell patch: keep 8 cells (8 T_l 2^l px) around every template."""
        return max(8 * int(t) << level for level, t in enumerate(self.t_pyramid))


@dataclasses.dataclass
class LinemodModel:
    """A trained cv2.linemod.Detector plus what maps its templates back to poses."""

    detector: object
    class_id: str
    params: TrainerParams
    templates: TemplateSet
    template_index: np.ndarray    # linemod template_id -> index into templates
    top_left_px: np.ndarray       # (M,2) the feature box's top-left in the full camera image, per linemod template
    box_size_px: np.ndarray       # (M,2) feature box width, height
    train_time_s: float

    @property
    def camera(self) -> PinholeCamera:
        return self.templates.camera

    def __len__(self):
        return len(self.template_index)


class LinemodTrainer:
    """Builds a LineMod detector (one class per object) from a TemplateSet."""

    def __init__(self, params: TrainerParams | None = None):
        self.params = params or TrainerParams()
        self.params.validate()

    def train(self, templates: TemplateSet) -> LinemodModel:
        if len(templates) == 0:
            raise LinemodParamError("LinemodTrainer.train: the template set is empty")
        p = self.params
        t0 = time.perf_counter()
        modality = cv2.linemod.ColorGradient_create(p.weak_threshold, p.num_features, p.strong_threshold)
        detector = cv2.linemod.Detector([modality], [int(t) for t in p.t_pyramid])
        class_id = templates.object_name
        index, top_left, size = [], [], []
        for i, (crop, mask, origin) in enumerate(zip(templates.crops_bgr, templates.masks, templates.origins_px)):
            tid, box = detector.addTemplate([crop], class_id, mask)
            if tid < 0:
                continue  # too few features at some pyramid level (tiny or blank view)
            if tid != len(index):
                raise LinemodError(f"LinemodTrainer: OpenCV returned template id {tid}, expected {len(index)}")
            index.append(i)
            top_left.append((origin[0] + box[0], origin[1] + box[1]))
            size.append((box[2], box[3]))
        if not index:
            raise LinemodError(f"LinemodTrainer: none of the {len(templates)} templates has enough features for "
                               f"{p.num_features} features on {len(p.t_pyramid)} levels")
        return LinemodModel(detector, class_id, p, templates, np.array(index), np.array(top_left, float),
                            np.array(size, int), time.perf_counter() - t0)


@dataclasses.dataclass
class DetectorParams:
    match_threshold: float = 70.0            # LineMod similarity [%]
    top_k: int = 10                           # distinct templates checked by the silhouette
    roi_px: tuple[int, int, int, int] | None = None   # static search window (u0, v0, u1, v1); None: the templates'
    roi_margin_px: int = 16                   # margin around the union of the template boxes (roi_px None)
    use_foreground: bool = True               # search only around the background-difference blob (needs background)
    foreground: ForegroundParams = dataclasses.field(default_factory=ForegroundParams)
    foreground_margin_px: int = 12
    min_iou: float = 0.6                      # a best hypothesis below this silhouette IoU is no detection
    appearance_check: bool = True             # re-rank by colour NCC of each template against the image
    appearance_blur_sigma_px: float = 1.5     # both blurred first (noise)
    appearance_search_px: int = 2             # NCC maximised over shifts of +-this many px
    refine: RefineParams = dataclasses.field(default_factory=RefineParams)
    # without a background image: the silhouette from the pad's colour (ranking and refinement on the pad only)
    pad_foreground: PadForegroundParams = dataclasses.field(default_factory=PadForegroundParams)
    pad_window_margin_px: int = 40            # the scorer's window: the pad blob and the hypothesis, plus this
    pad_yaw_min_iou_gain: float = 0.005       # on the pad, the refined yaw must gain this much IoU (see _refine)
    reference_height_m: float | None = None   # height on the object that maps pixel offsets to metres (None: top)
    num_threads: int | None = None            # cv2.setNumThreads (process-wide) when set

    def validate(self):
        if not 0.0 < self.match_threshold <= 100.0:
            raise LinemodParamError(f"DetectorParams.match_threshold must be in (0, 100], got {self.match_threshold}")
        if self.top_k < 1:
            raise LinemodParamError(f"DetectorParams.top_k must be >= 1, got {self.top_k}")
        if self.roi_px is not None:
            u0, v0, u1, v1 = self.roi_px
            if not (0 <= u0 < u1 and 0 <= v0 < v1):
                raise LinemodParamError(f"DetectorParams.roi_px must be (u0, v0, u1, v1) with u0 < u1, v0 < v1, "
                                        f"got {self.roi_px}")
        if self.roi_margin_px < 0 or self.foreground_margin_px < 0:
            raise LinemodParamError("DetectorParams: roi_margin_px and foreground_margin_px must be >= 0")
        if not 0.0 <= self.min_iou <= 1.0:
            raise LinemodParamError(f"DetectorParams.min_iou must be in [0, 1], got {self.min_iou}")
        if self.appearance_blur_sigma_px < 0 or self.appearance_search_px < 0:
            raise LinemodParamError("DetectorParams: appearance_blur_sigma_px and appearance_search_px must be >= 0")
        if self.num_threads is not None and self.num_threads < 0:
            raise LinemodParamError(f"DetectorParams.num_threads must be >= 0 or None, got {self.num_threads}")
        if not self.pad_yaw_min_iou_gain >= 0.0:
            raise LinemodParamError(f"DetectorParams.pad_yaw_min_iou_gain must be >= 0, got "
                                    f"{self.pad_yaw_min_iou_gain}")
        if self.pad_window_margin_px < 0:
            raise LinemodParamError(f"DetectorParams.pad_window_margin_px must be >= 0, got "
                                    f"{self.pad_window_margin_px}")
        self.foreground.validate()
        self.refine.validate()
        self.pad_foreground.validate()


@dataclasses.dataclass
class Detection:
    """One LineMod hypothesis: template, where it matched, and the world pose it implies."""

    template_index: int
    similarity: float          # LineMod [%]
    u_px: int                  # matched feature box top-left in the full image
    v_px: int
    world_T_obj: np.ndarray    # the template's pose shifted by the pixel offset (world frame)
    iou: float = float("nan")  # silhouette IoU against the foreground (NaN: not checked)
    ncc: float = float("nan")  # colour NCC of the template against the image (NaN: not checked)
    score: float = 0.0         # ranking score: similarity/100, times IoU and max(NCC, 0) where checked


@dataclasses.dataclass
class PoseEstimate:
    """Estimated object pose in the world frame; ``found`` False comes with a reason and an identity pose."""

    found: bool
    reason: str
    world_T_obj: np.ndarray
    x_m: float
    y_m: float
    yaw_rad: float              # reduced by the object's symmetry (milk: into [-pi/2, pi/2))
    score: float
    similarity: float
    iou: float
    template_index: int
    runtime_s: float
    match_time_s: float
    detections: list
    frame_id: str = WORLD_FRAME


def _fit_window(u0, v0, u1, v1, width, height, multiples, min_size):
    """Grow (u0, v0, u1, v1) to at least ``min_size`` and to ``multiples`` (w, h) in size, shifted into the image.

    Returns None where the image is too small for such a window.
    """
    def fit(a0, a1, limit, multiple, minimum):
        size = max(a1 - a0, minimum)
        size = int(math.ceil(size / multiple)) * multiple
        if size > limit:
            return None
        start = int(round(0.5 * (a0 + a1) - size / 2.0))
        start = min(max(start, 0), limit - size)
        return start, start + size
    fu = fit(u0, u1, width, multiples[0], min_size[0])
    fv = fit(v0, v1, height, multiples[1], min_size[1])
    if fu is None or fv is None:
        return None
    return fu[0], fv[0], fu[1], fv[1]


class LinemodDetector:
    """Matches a LinemodModel in camera images and turns the best verified match into a PoseEstimate."""

    def __init__(self, model: LinemodModel, params: DetectorParams | None = None, obj: ObjectModel | None = None,
                 background_bgr: np.ndarray | None = None):
        """``obj`` gives the silhouette (default: the template set's object by name); ``background_bgr`` the empty
        scene (default: the template set's, from online generation; None disables the foreground steps)."""
        from .objects import object_model
        self.model = model
        self.params = params or DetectorParams()
        self.params.validate()
        self.obj = obj if obj is not None else object_model(model.templates.object_name)
        if self.params.num_threads is not None:
            cv2.setNumThreads(self.params.num_threads)
        cam = model.camera
        bg = background_bgr if background_bgr is not None else model.templates.background_bgr
        if bg is not None and bg.shape != (cam.height_px, cam.width_px, 3):
            raise LinemodParamError(f"LinemodDetector: background {bg.shape} does not fit the camera "
                                    f"{cam.width_px}x{cam.height_px}")
        self._foreground = (ForegroundExtractor(bg, self.params.foreground)
                            if bg is not None and self.params.use_foreground else None)
        self._pad = (PadForeground(cam, self.params.pad_foreground)
                     if self._foreground is None and self.params.pad_foreground.enabled else None)
        self._multiples = model.params.window_multiples_px()
        self._max_box = model.box_size_px.max(axis=0)
        self._min_window = tuple(int(b) + 2 * model.params.window_border_px() for b in self._max_box)
        if self.params.roi_px is not None:
            u0, v0, u1, v1 = self.params.roi_px
        else:
            m = self.params.roi_margin_px
            tl, br = model.top_left_px, model.top_left_px + model.box_size_px
            u0, v0 = tl.min(axis=0) - m
            u1, v1 = br.max(axis=0) + m
        roi = _fit_window(max(u0, 0), max(v0, 0), min(u1, cam.width_px), min(v1, cam.height_px),
                          cam.width_px, cam.height_px, self._multiples, self._min_window)
        if roi is None:
            raise LinemodParamError(f"LinemodDetector: no search window of width a multiple of {self._multiples[0]} "
                                    f"px and height of {self._multiples[1]} px, at least {self._min_window}, fits "
                                    f"the {cam.width_px}x{cam.height_px} image; use a smaller t_pyramid")
        self.roi_px = roi
        h_ref = self.params.reference_height_m
        self._colour_cache = {}
        self._ref_obj = np.array([0.0, 0.0, self.obj.hull_obj[:, 2].max() if h_ref is None else h_ref])

    # -- steps ---------------------------------------------------------------------------------------------------
    def _check_image(self, image_bgr):
        cam = self.model.camera
        if not isinstance(image_bgr, np.ndarray) or image_bgr.shape != (cam.height_px, cam.width_px, 3) \
                or image_bgr.dtype != np.uint8:
            got = (image_bgr.shape, image_bgr.dtype) if isinstance(image_bgr, np.ndarray) else type(image_bgr)
            raise LinemodParamError(f"LinemodDetector: image must be uint8 ({cam.height_px}, {cam.width_px}, 3) BGR, "
                                    f"got {got}")

    def hypothesis_pose(self, template_index: int, du_px: float, dv_px: float) -> np.ndarray:
        """The template's pose moved so that its image moves by (du, dv) px (at the reference height)."""
        T = self.model.templates.world_T_obj[template_index]
        ref_w = T[:3, :3] @ self._ref_obj + T[:3, 3]
        uv, _ = self.model.camera.project(ref_w)
        moved = self.model.camera.pixel_to_plane(uv + np.array([du_px, dv_px]), ref_w[2])[0]
        out = T.copy()
        out[:2, 3] += moved[:2] - ref_w[:2]
        return out

    def _search_window(self, fg_mask):
        """The window around the foreground blob: the blob plus a margin, clipped into the static ROI."""
        ys, xs = np.nonzero(fg_mask)
        m = self.params.foreground_margin_px
        cam = self.model.camera
        window = _fit_window(xs.min() - m, ys.min() - m, xs.max() + 1 + m, ys.max() + 1 + m, cam.width_px,
                             cam.height_px, self._multiples, self._min_window)
        return window if window is not None else self.roi_px

    def match(self, image_bgr: np.ndarray, window=None, mask=None):
        """Raw LineMod matches [(linemod template id, similarity, u, v)] in full-image pixels, best first."""
        u0, v0, u1, v1 = window if window is not None else self.roi_px
        src = np.ascontiguousarray(image_bgr[v0:v1, u0:u1])
        kwargs = {}
        if mask is not None:
            kwargs["masks"] = [np.ascontiguousarray(mask[v0:v1, u0:u1])]
        matches, _ = self.model.detector.match([src], float(self.params.match_threshold), **kwargs)
        return [(m.template_id, float(m.similarity), m.x + u0, m.y + v0) for m in matches]

    def detect(self, image_bgr: np.ndarray) -> tuple[list, dict]:
        """(post-processed detections best first, diagnostics with 'reason', 'match_time_s', 'foreground_px')."""
        self._check_image(image_bgr)
        diag = {"reason": "", "match_time_s": 0.0, "foreground_px": None}
        fg_mask = None
        window = self.roi_px
        if self._foreground is not None:
            fg_mask, area = self._foreground.mask(image_bgr, self.roi_px)
            diag["foreground_px"] = area
            if area < self.params.foreground.min_area_px:
                diag["reason"] = (f"no object: the largest background-difference blob has {area} px < "
                                  f"{self.params.foreground.min_area_px} px in the search window {self.roi_px}")
                return [], diag
            window = self._search_window(fg_mask)
        search_mask = None
        if fg_mask is not None:
            k = 2 * self.params.foreground_margin_px + 1
            search_mask = cv2.dilate(fg_mask, np.ones((k, k), np.uint8))
        t0 = time.perf_counter()
        raw = self.match(image_bgr, window, search_mask)
        diag["match_time_s"] = time.perf_counter() - t0
        if not raw:
            diag["reason"] = (f"no LineMod match above similarity {self.params.match_threshold} % "
                              f"in the window {window}")
            return [], diag
        detections, tids, seen = [], [], set()
        for tid, sim, u, v in raw:
            if tid in seen:
                continue
            seen.add(tid)
            index = int(self.model.template_index[tid])
            du, dv = u - self.model.top_left_px[tid, 0], v - self.model.top_left_px[tid, 1]
            detections.append(Detection(index, sim, int(u), int(v), self.hypothesis_pose(index, du, dv),
                                        score=sim / 100.0))
            tids.append((tid, u, v))
            if len(detections) >= self.params.top_k:
                break
        scorer = SilhouetteScorer(self.model.camera, self.obj, fg_mask, window) if fg_mask is not None else None
        if scorer is None and self._pad is not None:
            scorer = self._pad_scorer(image_bgr, detections[0].world_T_obj)
            diag["pad_scorer"] = scorer is not None
        blurred = None
        if self.params.appearance_check:
            sigma = self.params.appearance_blur_sigma_px
            u0, v0, u1, v1 = window  # blur only the search window
            patch = image_bgr[v0:v1, u0:u1].astype(np.float32)
            blurred = (cv2.GaussianBlur(patch, (0, 0), sigma) if sigma > 0 else patch, (u0, v0))
        for d, (tid, u, v) in zip(detections, tids):
            if scorer is not None:
                d.iou = scorer.iou(d.world_T_obj)
                d.score *= d.iou
            if blurred is not None:
                d.ncc = self._appearance(blurred, d.template_index, u - self.model.top_left_px[tid, 0],
                                         v - self.model.top_left_px[tid, 1])
                d.score *= max(d.ncc, 0.0)
        detections.sort(key=lambda d: -d.score)
        diag["scorer"] = scorer
        return detections, diag

    def _pad_scorer(self, image_bgr, world_T_hypothesis):
        """A silhouette scorer on the pad's foreground near the hypothesis (None: no blob there)."""
        cam = self.model.camera
        full = (0, 0, cam.width_px, cam.height_px)
        near, _ = SilhouetteScorer(cam, self.obj, self._pad.valid, full).silhouette_xy_yaw(
            *world_T_hypothesis[:2, 3], math.atan2(world_T_hypothesis[1, 0], world_T_hypothesis[0, 0]),
            world_T_hypothesis[2, 3])
        near = near.copy()
        fg, area = self._pad.mask(image_bgr, near)
        if area < self.params.pad_foreground.min_area_px:
            return None
        ys, xs = np.nonzero(np.maximum(fg, near))
        m = self.params.pad_window_margin_px
        window = (max(int(xs.min()) - m, 0), max(int(ys.min()) - m, 0), min(int(xs.max()) + m + 1, cam.width_px),
                  min(int(ys.max()) + m + 1, cam.height_px))
        return SilhouetteScorer(cam, self.obj, fg, window, valid=self._pad.valid)

    def _blurred_template(self, index):
        """The template crop (object and its background), blurred like the image, computed once."""
        cached = self._colour_cache.get(index)
        if cached is None:
            crop = self.model.templates.crops_bgr[index].astype(np.float32)
            sigma = self.params.appearance_blur_sigma_px
            cached = cv2.GaussianBlur(crop, (0, 0), sigma) if sigma > 0 else crop
            self._colour_cache[index] = cached
        return cached

    def _appearance(self, blurred_window, index, du, dv) -> float:
        """Best colour NCC (TM_CCOEFF_NORMED) of the template crop with the blurred image window, over shifts of
        +-appearance_search_px; 0 where the crop leaves the window."""
        blurred_image, (wu, wv) = blurred_window
        templ = self._blurred_template(index)
        h, w = templ.shape[:2]
        r = self.params.appearance_search_px
        origin = self.model.templates.origins_px[index]
        u0, v0 = int(origin[0] + du) - wu - r, int(origin[1] + dv) - wv - r
        H, W = blurred_image.shape[:2]
        if u0 < 0 or v0 < 0 or u0 + w + 2 * r > W or v0 + h + 2 * r > H:
            return 0.0
        result = cv2.matchTemplate(blurred_image[v0:v0 + h + 2 * r, u0:u0 + w + 2 * r], templ, cv2.TM_CCOEFF_NORMED)
        return float(result.max())

    def estimate_pose(self, image_bgr: np.ndarray) -> PoseEstimate:
        t0 = time.perf_counter()
        detections, diag = self.detect(image_bgr)
        if not detections:
            return self._not_found(diag["reason"], t0, diag["match_time_s"], [])
        best = detections[0]
        T = best.world_T_obj.copy()
        iou = best.iou
        scorer = diag.get("scorer")
        if scorer is not None and self.params.refine.enabled:
            x, y, yaw, iou = self._refine(scorer, T, bool(diag.get("pad_scorer")))
            T = tf.make_transform((x, y, T[2, 3]), rpy=(0.0, 0.0, yaw))
        if diag.get("pad_scorer") and not iou >= self.params.min_iou:
            # the pad's blob does not explain the hypothesis (the object partly off the pad or occluded): keep
            # LineMod's own pose, unrefined
            T, iou = best.world_T_obj.copy(), best.iou
        elif scorer is not None and not iou >= self.params.min_iou:
            return self._not_found(f"silhouette check failed: best IoU {iou:.2f} < {self.params.min_iou} "
                                   f"(template {best.template_index}, similarity {best.similarity:.1f} %)",
                                   t0, diag["match_time_s"], detections)
        yaw = float(self.obj.reduce_yaw(tf.yaw_of(T)))
        world_T_obj = tf.make_transform(T[:3, 3], rpy=(0.0, 0.0, yaw))
        score = best.score if scorer is None else best.score / best.iou * iou if best.iou > 0 else 0.0
        return PoseEstimate(True, "", world_T_obj, float(world_T_obj[0, 3]), float(world_T_obj[1, 3]), yaw, score,
                            best.similarity, float(iou), best.template_index, time.perf_counter() - t0,
                            diag["match_time_s"], detections)

    def _refine(self, scorer, T, on_pad: bool):
        """(x, y, yaw, iou) refined from the hypothesis ``T``. On the pad's silhouette the IoU hardly changes with
        the yaw (measured: 0.003 per degree, as much as its pixel noise), so there the template's yaw is kept
        unless turning it gains more than ``pad_yaw_min_iou_gain``: the position is refined first, the yaw
        alone, then both."""
        x, y, yaw, z = T[0, 3], T[1, 3], tf.yaw_of(T), T[2, 3]
        if not on_pad:
            return refine_pose(scorer, x, y, yaw, z, self.params.refine)[:4]
        fixed_yaw = dataclasses.replace(self.params.refine, max_yaw_change_rad=0.0)
        x1, y1, _, iou1, _ = refine_pose(scorer, x, y, yaw, z, fixed_yaw)
        x2, y2, yaw2, iou2, _ = refine_pose(scorer, x1, y1, yaw, z, self.params.refine)
        if iou2 > iou1 + self.params.pad_yaw_min_iou_gain:
            return x2, y2, yaw2, iou2
        return x1, y1, yaw, iou1

    @staticmethod
    def _not_found(reason, t0, match_time_s, detections):
        return PoseEstimate(False, reason, np.eye(4), float("nan"), float("nan"), float("nan"), 0.0, 0.0,
                            float("nan"), -1, time.perf_counter() - t0, match_time_s, detections)
