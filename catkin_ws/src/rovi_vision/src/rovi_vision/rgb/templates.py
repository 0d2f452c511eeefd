"""LineMod templates of one object: generation (online in the scene, offline on view spheres) and the disk cache.

A template is a small BGR crop of a camera image, its object mask, the crop's top-left pixel in the full
camera image and the object pose ``world_T_obj`` it shows. Every template is expressed for one camera
(the top camera): offline views are warped into that camera, so both generators give the same data.
"""
from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
import math
import time
from pathlib import Path
from typing import Callable

import cv2
import numpy as np

from ros_utils import transforms as tf

from .camera import PinholeCamera
from .exceptions import LinemodParamError, TemplateCacheError
from .objects import ObjectModel
from .render import PICK_PAD_RGB, PICK_PAD_XY_M, ObjectRenderer, SceneCamera

CACHE_VERSION = 1
MANIFEST = "manifest.json"


def _inclusive_range(start: float, stop: float, step: float, what: str) -> np.ndarray:
    if not (math.isfinite(start) and math.isfinite(stop) and math.isfinite(step)):
        raise LinemodParamError(f"{what}: start, stop and step must be finite, got {start}, {stop}, {step}")
    if step <= 0 or stop < start:
        raise LinemodParamError(f"{what}: need step > 0 and stop >= start, got start={start} stop={stop} step={step}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(n)


@dataclasses.dataclass
class GridParams:
    """Online generation: object poses on a grid in the pick area (defaults: the original's 28 x 5 x 16 = 2240)."""

    x_m: tuple[float, float, float] = (0.05, 0.725, 0.025)       # start, stop (inclusive), step
    y_m: tuple[float, float, float] = (1.00, 1.10, 0.025)
    yaw_rad: tuple[float, float, float] = (0.0, 15.0 * math.pi / 16.0, math.pi / 16.0)
    z_m: float = 0.75                                            # pick pad top
    diff_threshold: int = 2          # background subtraction: |img - bg| > threshold in any channel
    open_px: int = 1                 # morphological opening of the mask (3x3 erode/dilate iterations)
    margin_px: int = 4               # crop margin around the mask
    min_mask_px: int = 50            # a smaller mask (object out of view) is skipped

    @classmethod
    def full_circle(cls, **overrides) -> "GridParams":
        """The original's x, y grid with yaw 0:pi/8:15pi/8 (also 2240 poses). Needed when the print is not
        180 deg symmetric (the generated milk print is not): the original's [0, pi) grid then misses half the views."""
        return cls(**{"yaw_rad": (0.0, 15.0 * math.pi / 8.0, math.pi / 8.0), **overrides})

    def validate(self):
        xs, ys, yaws = self.poses_xy_yaw()
        if self.diff_threshold < 0 or self.open_px < 0 or self.margin_px < 1 or self.min_mask_px < 1:
            raise LinemodParamError(f"GridParams: diff_threshold, open_px >= 0 and margin_px, min_mask_px >= 1 "
                                    f"required, got {self.diff_threshold}, {self.open_px}, {self.margin_px}, "
                                    f"{self.min_mask_px}")

    def poses_xy_yaw(self):
        return (_inclusive_range(*self.x_m, "GridParams.x_m"), _inclusive_range(*self.y_m, "GridParams.y_m"),
                _inclusive_range(*self.yaw_rad, "GridParams.yaw_rad"))

    def poses(self) -> np.ndarray:
        """(N,4,4) world_T_obj in the original's order: x outer, then y, then yaw."""
        xs, ys, yaws = self.poses_xy_yaw()
        return np.array([tf.make_transform((x, y, self.z_m), rpy=(0.0, 0.0, a)) for x in xs for y in ys for a in yaws])


@dataclasses.dataclass
class ViewSphereParams:
    """Offline generation: virtual cameras on view spheres around the object, aimed at its centre.

    A view is (radius r, elevation e above the object's xy plane, azimuth a in the object frame, in-plane
    rotation). It is rendered with the object alone, then warped (a rotation about the camera centre is a
    homography) into a camera parallel to the top camera; that view implies the pose of the object under the
    top camera: upright, yaw = the in-plane rotation, centre at distance r from the camera along the view ray.
    ``radius_m = None`` takes, for each elevation, the radius that puts the object on the table (z = table_z_m).
    Views whose implied position is outside ``region_x_m`` x ``region_y_m`` are dropped.

    Defaults: the whole pick pad (render.PICK_PAD_XY_M: every position of an object standing on it), yaw every
    pi/32 over the half-turn (an object with a continuous symmetry takes the first only). A detection moves its
    template's pose by the pixel offset, so the positions need not be dense: 10 deg azimuth and 5 deg elevation
    steps leave every position on the pad within 4.3 cm of a view (median 2 cm; 3266 milk templates). Measured on
    20 random milk poses over the whole pad in the simulated workcell (noise-free, no background image, as the
    pipeline runs it): 19 found, median xy error 3.7 mm; the former defaults (x 0.05-0.725, y 1.00-1.10, yaw every
    pi/16, 2576 templates) found 18, median 6.6 mm, with errors of 80 mm at x > 0.725.
    """

    elevation_rad: tuple[float, float, float] = (math.radians(60.0), math.radians(90.0), math.radians(5.0))
    azimuth_step_rad: float = math.radians(10.0)
    inplane_rad: tuple[float, float, float] = (0.0, 31.0 * math.pi / 32.0, math.pi / 32.0)
    radius_m: tuple[float, ...] | None = None
    table_z_m: float = 0.75
    region_x_m: tuple[float, float] = (PICK_PAD_XY_M[0], PICK_PAD_XY_M[1])
    region_y_m: tuple[float, float] = (PICK_PAD_XY_M[2], PICK_PAD_XY_M[3])
    render_size_px: int = 320
    margin_px: int = 4
    min_mask_px: int = 50
    background_bgr: tuple[int, int, int] = (PICK_PAD_RGB[2], PICK_PAD_RGB[1], PICK_PAD_RGB[0])
    # an object with a continuous yaw symmetry needs one in-plane rotation instead of 32: its azimuth and
    # elevation steps are divided by this, for denser positions at fewer templates (bottle: 1788 instead of 104)
    continuous_yaw_density: int = 4

    def validate(self):
        if not isinstance(self.continuous_yaw_density, int) or self.continuous_yaw_density < 1:
            raise LinemodParamError(f"ViewSphereParams.continuous_yaw_density must be an integer >= 1, got "
                                    f"{self.continuous_yaw_density}")
        lo, hi, step = self.elevation_rad
        if not (0.0 < lo <= hi <= math.pi / 2 + 1e-9):
            raise LinemodParamError(f"ViewSphereParams.elevation_rad: need 0 < start <= stop <= pi/2, got {lo}, {hi}")
        _inclusive_range(lo, hi, step, "ViewSphereParams.elevation_rad")
        _inclusive_range(*self.inplane_rad, "ViewSphereParams.inplane_rad")
        if not 0.0 < self.azimuth_step_rad <= 2.0 * math.pi:
            raise LinemodParamError(f"ViewSphereParams.azimuth_step_rad must be in (0, 2 pi], got {self.azimuth_step_rad}")
        if self.radius_m is not None and (len(self.radius_m) == 0 or min(self.radius_m) <= 0):
            raise LinemodParamError(f"ViewSphereParams.radius_m must be None or positive radii, got {self.radius_m}")
        if self.region_x_m[0] > self.region_x_m[1] or self.region_y_m[0] > self.region_y_m[1]:
            raise LinemodParamError(f"ViewSphereParams: empty region {self.region_x_m} x {self.region_y_m}")
        if self.render_size_px < 32 or self.margin_px < 1 or self.min_mask_px < 1:
            raise LinemodParamError(f"ViewSphereParams: render_size_px >= 32, margin_px >= 1, min_mask_px >= 1 "
                                    f"required, got {self.render_size_px}, {self.margin_px}, {self.min_mask_px}")


@dataclasses.dataclass
class TemplateSet:
    """Templates of one object for one camera. Crops and masks have per-template sizes."""

    object_name: str
    camera: PinholeCamera
    crops_bgr: list
    masks: list
    origins_px: np.ndarray          # (N,2) int: crop top-left (u, v) in the full camera image
    world_T_obj: np.ndarray         # (N,4,4)
    background_bgr: np.ndarray | None = None   # the empty scene as the camera sees it (online generation)
    info: dict = dataclasses.field(default_factory=dict)

    def __len__(self):
        return len(self.crops_bgr)

    def __post_init__(self):
        n = len(self.crops_bgr)
        self.origins_px = np.asarray(self.origins_px, int).reshape(-1, 2)
        self.world_T_obj = np.asarray(self.world_T_obj, float).reshape(-1, 4, 4)
        if not (len(self.masks) == n == len(self.origins_px) == len(self.world_T_obj)):
            raise LinemodParamError(f"TemplateSet: {n} crops, {len(self.masks)} masks, {len(self.origins_px)} "
                                    f"origins and {len(self.world_T_obj)} poses must agree")
        for i, (c, m) in enumerate(zip(self.crops_bgr, self.masks)):
            if c.ndim != 3 or c.shape[2] != 3 or c.dtype != np.uint8 or m.shape != c.shape[:2]:
                raise LinemodParamError(f"TemplateSet: template {i} needs a uint8 (h,w,3) crop and an (h,w) mask, "
                                        f"got {c.shape} {c.dtype} and {m.shape}")


def _crop_template(image, mask, margin_px):
    ys, xs = np.nonzero(mask)
    h, w = mask.shape
    u0, v0 = max(int(xs.min()) - margin_px, 0), max(int(ys.min()) - margin_px, 0)
    u1, v1 = min(int(xs.max()) + margin_px + 1, w), min(int(ys.max()) + margin_px + 1, h)
    return image[v0:v1, u0:u1].copy(), mask[v0:v1, u0:u1].copy(), (u0, v0)


def hull_bbox_px(camera: PinholeCamera, obj: ObjectModel, world_T_obj, margin_px: int = 0):
    """Integer (u0, v0, u1, v1) bounding box of the object's projection, clipped to the image (u1, v1 exclusive)."""
    uv, _ = camera.project(obj.hull_world(world_T_obj))
    u0 = int(np.clip(np.floor(uv[:, 0].min()) - margin_px, 0, camera.width_px))
    v0 = int(np.clip(np.floor(uv[:, 1].min()) - margin_px, 0, camera.height_px))
    u1 = int(np.clip(np.ceil(uv[:, 0].max()) + margin_px + 1, 0, camera.width_px))
    v1 = int(np.clip(np.ceil(uv[:, 1].max()) + margin_px + 1, 0, camera.height_px))
    return u0, v0, u1, v1


def generate_online(scene: SceneCamera, obj: ObjectModel, params: GridParams | None = None,
                    progress: Callable[[int, int], None] | None = None) -> TemplateSet:
    """Move the object over the grid, capture the camera and cut out the object by background subtraction."""
    params = params or GridParams()
    params.validate()
    t0 = time.perf_counter()
    camera = scene.camera
    scene.set_object_pose(None)
    background = scene.capture_bgr()
    kernel = np.ones((3, 3), np.uint8)
    crops, masks, origins, poses, skipped = [], [], [], [], 0
    all_poses = params.poses()
    for i, world_T_obj in enumerate(all_poses):
        scene.set_object_pose(world_T_obj)
        image = scene.capture_bgr()
        diff = cv2.absdiff(image, background).max(axis=2)
        mask = np.where(diff > params.diff_threshold, 255, 0).astype(np.uint8)
        u0, v0, u1, v1 = hull_bbox_px(camera, obj, world_T_obj, margin_px=3)
        gate = np.zeros_like(mask)
        gate[v0:v1, u0:u1] = 255
        mask &= gate  # only the object's own neighbourhood (nothing else may change, but be safe)
        if params.open_px:
            mask = cv2.dilate(cv2.erode(mask, kernel, iterations=params.open_px), kernel, iterations=params.open_px)
        if np.count_nonzero(mask) < params.min_mask_px:
            skipped += 1
            continue
        crop, crop_mask, origin = _crop_template(image, mask, params.margin_px)
        crops.append(crop), masks.append(crop_mask), origins.append(origin), poses.append(world_T_obj)
        if progress is not None:
            progress(i + 1, len(all_poses))
    scene.set_object_pose(None)
    info = {"generator": "online", "requested": len(all_poses), "skipped": skipped,
            "generation_time_s": time.perf_counter() - t0}
    return TemplateSet(obj.name, camera, crops, masks, np.array(origins).reshape(-1, 2),
                       np.array(poses).reshape(-1, 4, 4), background, info)


def view_sphere_poses(camera: PinholeCamera, obj: ObjectModel, params: ViewSphereParams):
    """Views [(world_T_obj implied for ``camera``, obj_T_virtual camera, obj_T_parallel camera)] that pass the region."""
    params.validate()
    centre_obj = 0.5 * (obj.hull_obj.min(axis=0) + obj.hull_obj.max(axis=0))
    world_T_cam = camera.world_T_optical
    cam_z = world_T_cam[2, 3]
    inplane = _inclusive_range(*params.inplane_rad, "ViewSphereParams.inplane_rad")
    elevation_lo, elevation_hi, elevation_step = params.elevation_rad
    azimuth_step = params.azimuth_step_rad
    if obj.continuous_yaw:      # every in-plane rotation shows the same image
        inplane = inplane[:1]
        elevation_step, azimuth_step = (elevation_step / params.continuous_yaw_density,
                                        azimuth_step / params.continuous_yaw_density)
    views = []
    for e in _inclusive_range(elevation_lo, elevation_hi, elevation_step, "ViewSphereParams.elevation_rad"):
        if params.radius_m is None:
            radii = [(cam_z - params.table_z_m - centre_obj[2]) / math.sin(e)]
        else:
            radii = list(params.radius_m)
        n_az = 1 if e >= math.pi / 2 - 1e-9 else max(1, int(round(2.0 * math.pi / azimuth_step)))
        for r in radii:
            for a in 2.0 * math.pi * np.arange(n_az) / n_az:
                d = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
                eye_obj = centre_obj + r * d
                for psi in inplane:
                    # Parallel camera: the top camera's orientation turned by -psi about the vertical (object yaw psi).
                    obj_T_par = tf.make_transform(eye_obj, R=tf.rot_z(-psi)[:3, :3] @ world_T_cam[:3, :3])
                    world_T_obj = world_T_cam @ tf.invert(obj_T_par)
                    x, y = world_T_obj[0, 3], world_T_obj[1, 3]
                    if not (params.region_x_m[0] - 1e-9 <= x <= params.region_x_m[1] + 1e-9
                            and params.region_y_m[0] - 1e-9 <= y <= params.region_y_m[1] + 1e-9):
                        continue
                    # Virtual camera on the sphere aimed at the centre: the smallest rotation of the parallel one.
                    z_par = obj_T_par[:3, 2]
                    z_virt = -d
                    axis = np.cross(z_par, z_virt)
                    s, c = np.linalg.norm(axis), float(np.dot(z_par, z_virt))
                    if s < 1e-12:
                        R_min = np.eye(3)
                    else:
                        k = axis / s
                        Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
                        ang = math.atan2(s, c)
                        R_min = np.eye(3) + math.sin(ang) * Kx + (1 - math.cos(ang)) * Kx @ Kx
                    obj_T_virt = tf.make_transform(eye_obj, R=R_min @ obj_T_par[:3, :3])
                    views.append((world_T_obj, obj_T_virt, obj_T_par))
    return views


def generate_offline(renderer: ObjectRenderer, camera: PinholeCamera, obj: ObjectModel,
                     params: ViewSphereParams | None = None,
                     progress: Callable[[int, int], None] | None = None) -> TemplateSet:
    """Render the object alone from view-sphere cameras and warp each view into ``camera``'s image."""
    params = params or ViewSphereParams()
    t0 = time.perf_counter()
    views = view_sphere_poses(camera, obj, params)
    if not views:
        raise LinemodParamError("generate_offline: no view implies a pose inside the region; widen the elevations "
                                f"or the region {params.region_x_m} x {params.region_y_m}")
    S = params.render_size_px
    virt_cam = PinholeCamera(S, S, camera.fx_px, camera.fy_px, S / 2.0, S / 2.0, np.eye(4), camera.near_m, camera.far_m)
    K_v_inv = np.linalg.inv(virt_cam.K)
    bg = np.array(params.background_bgr, np.uint8)
    crops, masks, origins, poses, skipped = [], [], [], [], 0
    for i, (world_T_obj, obj_T_virt, obj_T_par) in enumerate(views):
        image_v, mask_v = renderer.render_object(virt_cam.with_pose(obj_T_virt), np.eye(4))
        u0, v0, u1, v1 = hull_bbox_px(camera, obj, world_T_obj, margin_px=params.margin_px)
        if u1 - u0 < 8 or v1 - v0 < 8:
            skipped += 1
            continue
        # pixel in the virtual image -> pixel in the (parallel = top) camera, shifted to the crop
        R_par_virt = obj_T_par[:3, :3].T @ obj_T_virt[:3, :3]
        H = np.array([[1, 0, -u0], [0, 1, -v0], [0, 0, 1]], float) @ camera.K @ R_par_virt @ K_v_inv
        size = (u1 - u0, v1 - v0)
        crop = cv2.warpPerspective(image_v, H, size, flags=cv2.INTER_LINEAR, borderValue=tuple(int(c) for c in bg))
        crop_mask = cv2.warpPerspective(mask_v, H, size, flags=cv2.INTER_NEAREST, borderValue=0)
        if np.count_nonzero(crop_mask) < params.min_mask_px:
            skipped += 1
            continue
        crop[crop_mask == 0] = bg
        crops.append(crop), masks.append(crop_mask), origins.append((u0, v0)), poses.append(world_T_obj)
        if progress is not None:
            progress(i + 1, len(views))
    info = {"generator": "offline", "requested": len(views), "skipped": skipped,
            "generation_time_s": time.perf_counter() - t0}
    return TemplateSet(obj.name, camera, crops, masks, np.array(origins).reshape(-1, 2),
                       np.array(poses).reshape(-1, 4, 4), None, info)


# --- cache ---------------------------------------------------------------------------------------------------------

def _jsonable(value):
    if dataclasses.is_dataclass(value):
        return {k: _jsonable(v) for k, v in dataclasses.asdict(value).items()}
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return round(float(value), 12)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, Path):
        return str(value)
    return value


def cache_key(generator: str, params, camera: PinholeCamera, obj: ObjectModel, extra: dict | None = None) -> dict:
    """Everything that determines a template set (the hash of it names a valid cache)."""
    urdf_stamp = None
    if obj.urdf is not None and Path(obj.urdf).is_file():
        urdf_stamp = [str(obj.urdf), Path(obj.urdf).stat().st_mtime_ns]
    return _jsonable({
        "version": CACHE_VERSION, "generator": generator, "params": params,
        "camera": {"K": camera.K, "size": [camera.width_px, camera.height_px], "world_T_optical": camera.world_T_optical},
        "object": {"name": obj.name, "hull_obj": obj.hull_obj, "urdf": urdf_stamp}, "extra": extra or {},
    })


def params_hash(key: dict) -> str:
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()


def save_template_set(folder, templates: TemplateSet, key: dict) -> Path:
    """Write templates to ``folder``: template_NNNN.png, mask_NNNN.png, poses.npz, background.png, manifest.json."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / MANIFEST).unlink(missing_ok=True)  # an interrupted write leaves no valid manifest
    for i, (crop, mask) in enumerate(zip(templates.crops_bgr, templates.masks)):
        cv2.imwrite(str(folder / f"template_{i:04d}.png"), crop)
        cv2.imwrite(str(folder / f"mask_{i:04d}.png"), mask)
    np.savez(folder / "poses.npz", world_T_obj=templates.world_T_obj, origins_px=templates.origins_px,
             world_T_optical=templates.camera.world_T_optical, K=templates.camera.K,
             size_px=np.array([templates.camera.width_px, templates.camera.height_px]),
             clip_m=np.array([templates.camera.near_m, templates.camera.far_m]))
    if templates.background_bgr is not None:
        cv2.imwrite(str(folder / "background.png"), templates.background_bgr)
    manifest = {"params_hash": params_hash(key), "key": key, "object": templates.object_name, "count": len(templates),
                "has_background": templates.background_bgr is not None, "info": _jsonable(templates.info),
                "created": datetime.datetime.now(datetime.timezone.utc).isoformat()}
    (folder / MANIFEST).write_text(json.dumps(manifest, indent=1))
    return folder


def load_template_set(folder, expected_hash: str | None = None) -> TemplateSet:
    """Read a cache folder (TemplateCacheError if it is missing, incomplete, or its hash differs)."""
    folder = Path(folder)
    try:
        manifest = json.loads((folder / MANIFEST).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise TemplateCacheError(f"template cache {folder}: no readable {MANIFEST} ({error})") from error
    if expected_hash is not None and manifest.get("params_hash") != expected_hash:
        raise TemplateCacheError(f"template cache {folder}: params hash {manifest.get('params_hash')} != {expected_hash}")
    try:
        data = np.load(folder / "poses.npz")
        K, (w, h), (near, far) = data["K"], data["size_px"], data["clip_m"]
        camera = PinholeCamera(int(w), int(h), float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2]),
                               data["world_T_optical"], float(near), float(far))
        crops, masks = [], []
        for i in range(int(manifest["count"])):
            crop = cv2.imread(str(folder / f"template_{i:04d}.png"), cv2.IMREAD_COLOR)
            mask = cv2.imread(str(folder / f"mask_{i:04d}.png"), cv2.IMREAD_GRAYSCALE)
            if crop is None or mask is None:
                raise TemplateCacheError(f"template cache {folder}: template {i} is missing")
            crops.append(crop), masks.append(mask)
        background = None
        if manifest.get("has_background"):
            background = cv2.imread(str(folder / "background.png"), cv2.IMREAD_COLOR)
            if background is None:
                raise TemplateCacheError(f"template cache {folder}: background.png is missing")
        info = dict(manifest.get("info", {}), cache=str(folder), params_hash=manifest["params_hash"])
        return TemplateSet(manifest["object"], camera, crops, masks, data["origins_px"], data["world_T_obj"],
                           background, info)
    except (OSError, KeyError, ValueError) as error:
        if isinstance(error, TemplateCacheError):
            raise
        raise TemplateCacheError(f"template cache {folder}: unreadable ({error})") from error


def cached_templates(folder, key: dict, generate: Callable[[], TemplateSet]) -> TemplateSet:
    """The templates in ``folder`` if their manifest's hash matches ``key``; else generate, save and return them."""
    digest = params_hash(key)
    folder = Path(folder)
    try:
        templates = load_template_set(folder, digest)
        templates.info["cache_hit"] = True
        return templates
    except TemplateCacheError:
        pass
    templates = generate()
    save_template_set(folder, templates, key)
    templates.info.update(cache=str(folder), params_hash=digest, cache_hit=False)
    return templates
