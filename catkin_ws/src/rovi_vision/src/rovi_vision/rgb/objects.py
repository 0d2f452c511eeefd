"""Geometry of the graspable objects as LineMod needs it: a convex hull (for silhouettes) and the symmetry."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from .exceptions import LinemodParamError

MILK_HALF_WIDTH_M = 0.0355
MILK_WALL_HEIGHT_M = 0.1895
MILK_HEIGHT_M = 0.2205


@dataclasses.dataclass(frozen=True)
class ObjectModel:
    """A rigid object standing upright on the table (object frame: origin at the bottom centre, z up).

    ``hull_obj`` are vertices (N,3) [m] whose convex hull is the object (so its silhouette in any image is the
    convex hull of their projections). ``yaw_period_rad`` is the rotational symmetry about z (pi: 180 deg).
    ``urdf`` is the model file to render, or None for the built-in textured box of the hull's extent.
    ``continuous_yaw``: the object looks the same at every yaw (the bottle): its yaw is not observable, templates
    need one in-plane rotation only and ``reduce_yaw`` gives 0.
    """

    name: str
    hull_obj: np.ndarray
    yaw_period_rad: float = 2.0 * math.pi
    urdf: Path | None = None
    continuous_yaw: bool = False

    def __post_init__(self):
        hull = np.asarray(self.hull_obj, float)
        if hull.ndim != 2 or hull.shape[1] != 3 or len(hull) < 4 or not np.all(np.isfinite(hull)):
            raise LinemodParamError(f"ObjectModel {self.name!r}: hull_obj must be finite (N>=4, 3), got {hull.shape}")
        if not 0.0 < self.yaw_period_rad <= 2.0 * math.pi:
            raise LinemodParamError(f"ObjectModel {self.name!r}: yaw_period_rad must be in (0, 2 pi], "
                                    f"got {self.yaw_period_rad}")
        object.__setattr__(self, "hull_obj", hull)

    @property
    def height_m(self) -> float:
        return float(self.hull_obj[:, 2].max() - self.hull_obj[:, 2].min())

    @property
    def extent_m(self) -> np.ndarray:
        return self.hull_obj.max(axis=0) - self.hull_obj.min(axis=0)

    def hull_world(self, world_T_obj) -> np.ndarray:
        T = np.asarray(world_T_obj, float)
        return self.hull_obj @ T[:3, :3].T + T[:3, 3]

    def reduce_yaw(self, yaw_rad):
        """Yaw reduced by the symmetry into [-period/2, period/2) (0 for a continuous symmetry)."""
        if self.continuous_yaw:
            return np.zeros_like(np.asarray(yaw_rad, float))
        p = self.yaw_period_rad
        return (np.asarray(yaw_rad, float) + p / 2.0) % p - p / 2.0


def _box_hull(hx, hy, h):
    return np.array([[sx * hx, sy * hy, z] for z in (0.0, h) for sx in (-1, 1) for sy in (-1, 1)])


def _models_root() -> Path:
    # catkin_ws/src/rovi_vision/src/rovi_vision/rgb/objects.py -> repository root is parents[6]
    return Path(__file__).resolve().parents[6] / "models"


def milk_model(models_root: Path | None = None) -> ObjectModel:
    """The milk carton: 71 x 71 mm body to 189.5 mm, gable ridge along y at 220.5 mm, 180 deg symmetric about z.

    Uses ``models/milk/model.urdf`` when that file exists, else the built-in textured box of 71 x 71 x 220.5 mm.
    """
    root = Path(models_root) if models_root is not None else _models_root()
    urdf = root / "milk" / "model.urdf"
    a = MILK_HALF_WIDTH_M
    if urdf.is_file():
        body = _box_hull(a, a, MILK_WALL_HEIGHT_M)
        ridge = np.array([[0.0, -a, MILK_HEIGHT_M], [0.0, a, MILK_HEIGHT_M]])
        return ObjectModel("milk", np.vstack([body, ridge]), math.pi, urdf)
    return ObjectModel("milk", _box_hull(a, a, MILK_HEIGHT_M), math.pi, None)


# The bottle's profile (radius at height, m) from models/bottle/meshes: body, shoulder, neck, cap top.
BOTTLE_PROFILE_M = ((0.040, 0.0), (0.040, 0.128), (0.034, 0.144), (0.022, 0.160), (0.0165, 0.176), (0.0165, 0.198))
BOTTLE_HULL_SIDES = 24       # polygon of the round profile: the silhouette within 0.4 % of the radius


def bottle_model(models_root: Path | None = None) -> ObjectModel:
    """The bottle: 80 mm cylinder with a shoulder and a cap to 198 mm, the same at every yaw (no print).

    Uses ``models/bottle/model.urdf`` when that file exists, else the built-in box of the hull's extent.
    """
    root = Path(models_root) if models_root is not None else _models_root()
    urdf = root / "bottle" / "model.urdf"
    angles = 2.0 * math.pi * np.arange(BOTTLE_HULL_SIDES) / BOTTLE_HULL_SIDES
    hull = np.array([[r * math.cos(a), r * math.sin(a), z] for r, z in BOTTLE_PROFILE_M for a in angles])
    return ObjectModel("bottle", hull, 2.0 * math.pi, urdf if urdf.is_file() else None, continuous_yaw=True)


KNOWN_OBJECTS = {"milk": milk_model, "bottle": bottle_model}


def object_model(name: str) -> ObjectModel:
    """The ObjectModel of a known object name (raises LinemodParamError listing the known names)."""
    try:
        return KNOWN_OBJECTS[name]()
    except KeyError:
        raise LinemodParamError(f"unknown object {name!r}; known objects: {sorted(KNOWN_OBJECTS)}") from None
