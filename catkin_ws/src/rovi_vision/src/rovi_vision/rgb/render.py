"""Renderers for LineMod templates and test images (pybullet ER_TINY_RENDERER in DIRECT mode).

The template generators only need the two small protocols below, so the simulator's camera
(bullet_sim.sensors) can replace these renderers later without touching the generators.
Images are OpenCV BGR, uint8, (H, W, 3).
"""
from __future__ import annotations

import dataclasses
import math
import tempfile
from pathlib import Path
from typing import Protocol

import cv2
import numpy as np

from ros_utils import transforms as tf

from .camera import PinholeCamera
from .exceptions import LinemodParamError
from .objects import ObjectModel

PICK_PAD_RGB = (197, 194, 148)
TABLE_RGB = (150, 150, 150)
GROUND_RGB = (178, 178, 178)
TABLE_TOP_Z_M = 0.740
PICK_PAD_TOP_Z_M = 0.750
PICK_PAD_XY_M = (0.0, 0.8, 0.9018, 1.2)     # x min, max, y min, max of the pick pad (rovi_system.scenario's)


class SceneCamera(Protocol):
    """A camera looking at a scene in which the object can be moved (online template generation)."""

    camera: PinholeCamera

    def set_object_pose(self, world_T_obj: np.ndarray | None) -> None:
        """Place the object (None: take it out of view)."""

    def capture_bgr(self) -> np.ndarray:
        """One image (H, W, 3) uint8 BGR of the current scene."""


class ObjectRenderer(Protocol):
    """Renders the object alone (offline template generation)."""

    def render_object(self, camera: PinholeCamera, world_T_obj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(BGR image, uint8 mask 255 = object) of the object alone seen by ``camera``."""


@dataclasses.dataclass
class RenderParams:
    light_direction: tuple[float, float, float] = (0.3, 0.4, 1.0)
    ambient: float = 0.6
    diffuse: float = 0.4
    specular: float = 0.0

    def validate(self):
        if np.linalg.norm(self.light_direction) < 1e-9:
            raise LinemodParamError("RenderParams.light_direction must be non-zero")
        for name in ("ambient", "diffuse", "specular"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise LinemodParamError(f"RenderParams.{name} must be in [0, 1], got {getattr(self, name)}")


def milk_print_atlas(size_px: int = 512) -> np.ndarray:
    """A deterministic carton print atlas (RGB uint8) for the built-in box mesh, in four quadrants:
    top face (a blue band along the object's y axis with a red bar at each end: 180 but not 90 deg symmetric),
    +-x side faces, +-y side faces and the bottom.
    """
    q = size_px // 2
    t = np.full((size_px, size_px, 3), 240, np.uint8)
    # top (u 0..q, v 0..q): image x ~ object x, image y ~ object y
    cv2.rectangle(t, (int(0.32 * q), 0), (int(0.68 * q), q - 1), (30, 70, 200), -1)
    for v in (int(0.05 * q), int(0.85 * q)):
        cv2.rectangle(t, (int(0.10 * q), v), (int(0.90 * q), v + int(0.10 * q)), (200, 30, 30), -1)
    # +-x sides (u q..2q, v 0..q): blue lower half, a green disc, dark text blocks
    cv2.rectangle(t, (q, int(0.55 * q)), (2 * q - 1, q - 1), (30, 70, 200), -1)
    cv2.circle(t, (q + int(0.3 * q), int(0.3 * q)), int(0.15 * q), (40, 140, 60), -1)
    for i in range(4):
        cv2.rectangle(t, (q + int((0.55 + 0.1 * i) * q), int(0.15 * q)), (q + int((0.6 + 0.1 * i) * q),
                      int((0.45 - 0.05 * i) * q)), (20, 20, 20), -1)
    # +-y sides (u 0..q, v q..2q): red upper third, blue stripe
    cv2.rectangle(t, (0, q), (q - 1, q + int(0.33 * q)), (200, 30, 30), -1)
    cv2.rectangle(t, (0, q + int(0.6 * q)), (q - 1, q + int(0.75 * q)), (30, 70, 200), -1)
    # bottom (u q..2q, v q..2q): plain grey
    t[q:, q:] = 180
    return t


def write_box_mesh(folder: Path, extent_lo, extent_hi, atlas_rgb: np.ndarray) -> Path:
    """An OBJ + MTL + PNG of a textured box (object frame) whose faces map to ``milk_print_atlas`` quadrants."""
    folder = Path(folder)
    cv2.imwrite(str(folder / "atlas.png"), cv2.cvtColor(atlas_rgb, cv2.COLOR_RGB2BGR))
    (folder / "box.mtl").write_text("newmtl print\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nmap_Kd atlas.png\n")
    (x0, y0, z0), (x1, y1, z1) = extent_lo, extent_hi
    # (corners counter-clockwise seen from outside, normal, atlas quadrant (u0, v0) in [0, 1] with v down)
    faces = [
        ([(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], (0, 0, 1), (0.0, 0.0)),
        ([(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (1, 0, 0), (0.5, 0.0)),
        ([(x0, y1, z0), (x0, y0, z0), (x0, y0, z1), (x0, y1, z1)], (-1, 0, 0), (0.5, 0.0)),
        ([(x1, y1, z0), (x0, y1, z0), (x0, y1, z1), (x1, y1, z1)], (0, 1, 0), (0.0, 0.5)),
        ([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], (0, -1, 0), (0.0, 0.5)),
        ([(x0, y1, z0), (x1, y1, z0), (x1, y0, z0), (x0, y0, z0)], (0, 0, -1), (0.5, 0.5)),
    ]
    lines = ["mtllib box.mtl", "usemtl print"]
    for corners, n, (qu, qv) in faces:
        for c in corners:
            lines.append("v %.6f %.6f %.6f" % c)
        # OBJ texture v points up; atlas rows point down
        for du, dv in ((0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)):
            lines.append("vt %.6f %.6f" % (qu + 0.5 * du, 1.0 - (qv + 0.5 * dv)))
        lines.append("vn %d %d %d" % n)
    for i in range(len(faces)):
        a = 4 * i
        lines.append("f " + " ".join(f"{a + k + 1}/{a + k + 1}/{i + 1}" for k in (0, 1, 2)))
        lines.append("f " + " ".join(f"{a + k + 1}/{a + k + 1}/{i + 1}" for k in (0, 2, 3)))
    path = folder / "box.obj"
    path.write_text("\n".join(lines) + "\n")
    return path


def pybullet_matrices(camera: PinholeCamera) -> tuple[list, list]:
    """pybullet (view, projection) matrices (column-major lists) of a centred pinhole camera."""
    if abs(camera.cx_px - camera.width_px / 2.0) > 0.5 or abs(camera.cy_px - camera.height_px / 2.0) > 0.5:
        raise LinemodParamError("pybullet_matrices: the principal point must be the image centre")
    world_T_gl = camera.world_T_optical @ np.diag([1.0, -1.0, -1.0, 1.0])
    view = tf.invert(world_T_gl)
    n, f = camera.near_m, camera.far_m
    w, h = camera.width_px, camera.height_px
    proj = np.array([
        [2.0 * camera.fx_px / w, 0.0, 0.0, 0.0],
        [0.0, 2.0 * camera.fy_px / h, 0.0, 0.0],
        [0.0, 0.0, -(f + n) / (f - n), -2.0 * f * n / (f - n)],
        [0.0, 0.0, -1.0, 0.0],
    ])
    return view.T.reshape(-1).tolist(), proj.T.reshape(-1).tolist()


class _PybulletClient:
    """Owns one pybullet DIRECT client (never the default one) and the object body."""

    def __init__(self, obj: ObjectModel, render: RenderParams | None):
        import pybullet
        self._p = pybullet
        self.render_params = render or RenderParams()
        self.render_params.validate()
        self.obj = obj
        self.client = pybullet.connect(pybullet.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix="rovi_linemod_")
        self.obj_T_body = np.eye(4)
        self.object_id = self._load_object(obj)

    def _load_object(self, obj: ObjectModel) -> int:
        p = self._p
        if obj.urdf is not None:
            body = p.loadURDF(str(obj.urdf), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                              physicsClientId=self.client)
            # pybullet poses a base by its inertial frame, not by the URDF link frame
            info = p.getDynamicsInfo(body, -1, physicsClientId=self.client)
            self.obj_T_body = tf.make_transform(info[3], quat_xyzw=info[4])
            return body
        lo, hi = obj.hull_obj.min(axis=0), obj.hull_obj.max(axis=0)
        mesh = write_box_mesh(Path(self._tmp.name), lo, hi, milk_print_atlas())
        vis = p.createVisualShape(p.GEOM_MESH, fileName=str(mesh), meshScale=[1, 1, 1], rgbaColor=(1, 1, 1, 1),
                                  physicsClientId=self.client)
        body = p.createMultiBody(0.0, -1, vis, physicsClientId=self.client)
        tex = p.loadTexture(str(Path(self._tmp.name) / "atlas.png"), physicsClientId=self.client)
        p.changeVisualShape(body, -1, textureUniqueId=tex, physicsClientId=self.client)
        return body

    def add_box(self, lo, hi, rgb):
        p = self._p
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=((hi - lo) / 2).tolist(),
                                  rgbaColor=[c / 255.0 for c in rgb] + [1.0], physicsClientId=self.client)
        return p.createMultiBody(0.0, -1, vis, basePosition=((hi + lo) / 2).tolist(), physicsClientId=self.client)

    def set_pose(self, body: int, world_T_body):
        xyz, quat = tf.to_xyz_quat(world_T_body)
        self._p.resetBasePositionAndOrientation(body, xyz.tolist(), quat.tolist(), physicsClientId=self.client)

    def set_object_pose(self, world_T_obj):
        """Poses the object by its URDF/object frame (pybullet poses the body by its inertial frame)."""
        self.set_pose(self.object_id, np.asarray(world_T_obj, float) @ self.obj_T_body)

    def render(self, camera: PinholeCamera, segmentation: bool = False):
        p, r = self._p, self.render_params
        view, proj = pybullet_matrices(camera)
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        _, _, rgba, _, seg = p.getCameraImage(
            camera.width_px, camera.height_px, view, proj, renderer=p.ER_TINY_RENDERER, shadow=0,
            lightDirection=list(r.light_direction), lightAmbientCoeff=r.ambient, lightDiffuseCoeff=r.diffuse,
            lightSpecularCoeff=r.specular, flags=flags, physicsClientId=self.client)
        rgba = np.asarray(rgba, np.uint8).reshape(camera.height_px, camera.width_px, 4)
        bgr = np.ascontiguousarray(rgba[:, :, 2::-1])
        if not segmentation:
            return bgr, None
        seg = np.asarray(seg).reshape(camera.height_px, camera.width_px)
        return bgr, seg

    def close(self):
        if self.client is not None and self._p.isConnected(self.client):
            self._p.disconnect(self.client)
        self.client = None
        self._tmp.cleanup()


class _PybulletScene:
    """Owns one _PybulletClient with the object loaded; ``close()`` (or a with-block) releases it."""

    def __init__(self, obj: ObjectModel, render: RenderParams | None = None):
        self._c = _PybulletClient(obj, render)

    def close(self):
        self._c.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class PybulletWorkcellCamera(_PybulletScene):
    """The top camera over a minimal workcell (ground, table top, beige pick pad) with one movable object.

    Implements SceneCamera. ``close()`` (or a with-block) releases the pybullet client.
    """

    def __init__(self, camera: PinholeCamera, obj: ObjectModel, render: RenderParams | None = None):
        self.camera = camera
        super().__init__(obj, render)
        self._c.add_box((-2.0, -2.0, -0.01), (3.0, 3.0, 0.0), GROUND_RGB)
        self._c.add_box((0.0, 0.0, TABLE_TOP_Z_M - 0.01), (0.8, 0.9018, TABLE_TOP_Z_M), TABLE_RGB)
        x0, x1, y0, y1 = PICK_PAD_XY_M
        self._c.add_box((x0, y0, PICK_PAD_TOP_Z_M - 0.01), (x1, y1, PICK_PAD_TOP_Z_M), PICK_PAD_RGB)
        self.set_object_pose(None)

    def set_object_pose(self, world_T_obj):
        if world_T_obj is None:  # far below the ground, out of every view
            world_T_obj = tf.translation(0.0, 0.0, -50.0)
        self._c.set_object_pose(world_T_obj)

    def capture_bgr(self) -> np.ndarray:
        return self._c.render(self.camera)[0]


class PybulletObjectRenderer(_PybulletScene):
    """Renders the object alone on an empty background (implements ObjectRenderer)."""

    def render_object(self, camera: PinholeCamera, world_T_obj):
        self._c.set_object_pose(world_T_obj)
        bgr, seg = self._c.render(camera, segmentation=True)
        mask = np.where(seg == self._c.object_id, 255, 0).astype(np.uint8)
        return bgr, mask


def add_gaussian_noise(image_bgr: np.ndarray, sigma: float, seed: int) -> np.ndarray:
    """Image plus zero-mean Gaussian noise of ``sigma`` intensity levels per channel, clipped to uint8."""
    if sigma < 0 or not math.isfinite(sigma):
        raise LinemodParamError(f"add_gaussian_noise: sigma must be >= 0, got {sigma}")
    if sigma == 0:
        return image_bgr.copy()
    rng = np.random.default_rng(seed)
    noisy = image_bgr.astype(np.float32) + rng.normal(0.0, sigma, image_bgr.shape).astype(np.float32)
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
