"""The footprints of models on the table plane, from their metadata, and the 2-D tests a scene needs.

A model's footprint (model frame, origin at the model's origin) is a circle or an axis-aligned rectangle, read from
``models/<name>/model.yaml``'s ``dimensions``: ``diameter_m`` (a circle; a ``handle_reach_x_m`` beyond it widens the
circle to the handle), ``width_x_m`` and ``depth_y_m``, ``size_m`` [x, y, z] or ``length_x_m`` and ``width_y_m`` (a
rectangle). ``Placed`` puts one at (x, y, yaw) in the world frame; ``gap_m`` is the distance between two placed
footprints (negative: they overlap by that much), ``margin_inside_m`` how far one stays inside an area.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Tuple

import numpy as np

from ros_utils.params import short_repr

# link0's collision cylinder in ur5_description/urdf/ur5.xacro (radius 0.076 m); test_footprint checks the URDF
ROBOT_BASE_RADIUS_M = 0.076


class FootprintError(ValueError):
    """A model whose metadata give no footprint."""


@dataclasses.dataclass(frozen=True)
class Footprint:
    """A circle (``radius_m``) or a rectangle (``half_x_m`` x ``half_y_m``) centred on the model origin [m]."""
    radius_m: float = 0.0
    half_x_m: float = 0.0
    half_y_m: float = 0.0

    @property
    def is_circle(self) -> bool:
        return self.radius_m > 0.0

    @property
    def bounding_radius_m(self) -> float:
        """The radius of the smallest circle about the origin that holds the footprint, whatever its yaw."""
        return self.radius_m if self.is_circle else math.hypot(self.half_x_m, self.half_y_m)

    def describe(self) -> str:
        return (f"a circle of radius {self.radius_m:.4f} m" if self.is_circle
                else f"a {2 * self.half_x_m:.4f} m x {2 * self.half_y_m:.4f} m rectangle")


def _positive(value, key: str, model: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise FootprintError(f"model {model!r}: dimensions.{key} must be a positive number, got {short_repr(value)}")
    return float(value)


def footprint_from_info(model: str, info: dict) -> Footprint:
    """The footprint of ``model`` from its metadata dict (``rovi_models.model_info``); FootprintError if none."""
    dims = info.get("dimensions") if isinstance(info, dict) else None
    dims = dims if isinstance(dims, dict) else {}
    if "diameter_m" in dims:
        radius_m = _positive(dims["diameter_m"], "diameter_m", model) / 2.0
        if "handle_reach_x_m" in dims:     # the mug's handle reaches past its body
            radius_m = max(radius_m, _positive(dims["handle_reach_x_m"], "handle_reach_x_m", model))
        return Footprint(radius_m=radius_m)
    for x_key, y_key in (("width_x_m", "depth_y_m"), ("length_x_m", "width_y_m")):
        if x_key in dims and y_key in dims:
            return Footprint(half_x_m=_positive(dims[x_key], x_key, model) / 2.0,
                             half_y_m=_positive(dims[y_key], y_key, model) / 2.0)
    size = dims.get("size_m")
    if isinstance(size, list) and len(size) == 3:
        return Footprint(half_x_m=_positive(size[0], "size_m[0]", model) / 2.0,
                         half_y_m=_positive(size[1], "size_m[1]", model) / 2.0)
    raise FootprintError(f"model {model!r} has no footprint in its metadata (dimensions.diameter_m, width_x_m + "
                         f"depth_y_m, length_x_m + width_y_m or size_m)")


def footprint_of(model: str) -> Footprint:
    """The footprint of a model of rovi_models, from models/<model>/model.yaml."""
    import rovi_models

    try:
        info = rovi_models.model_info(model)
    except rovi_models.RoviModelsError as error:
        raise FootprintError(f"model {model!r}: {error}") from error
    return footprint_from_info(model, info)


@dataclasses.dataclass(frozen=True)
class Placed:
    """A footprint at (x, y) [m] turned by yaw [rad] about the world z axis."""
    footprint: Footprint
    x: float
    y: float
    yaw: float = 0.0

    @property
    def centre(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def corners(self) -> np.ndarray:
        """(4, 2) world corners of a rectangle."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        hx, hy = self.footprint.half_x_m, self.footprint.half_y_m
        local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        return local @ np.array([[c, s], [-s, c]]) + self.centre

    def axes(self) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, s], [-s, c]])

    def signed_distance_m(self, point) -> float:
        """Distance from a world point to the footprint (negative inside)."""
        offset = np.asarray(point, dtype=float) - self.centre
        if self.footprint.is_circle:
            return float(np.linalg.norm(offset) - self.footprint.radius_m)
        q = np.abs(self.axes() @ offset) - (self.footprint.half_x_m, self.footprint.half_y_m)
        return float(np.linalg.norm(np.maximum(q, 0.0)) + min(max(q[0], q[1]), 0.0))


def _box_gap_m(a: Placed, b: Placed) -> float:
    """Separating axes: the overlap along the best axis (negative) or, when apart, the vertex-edge distance."""
    ca, cb = a.corners(), b.corners()
    overlap = math.inf
    for axis in np.vstack([a.axes(), b.axes()]):
        pa, pb = ca @ axis, cb @ axis
        depth = min(pa.max(), pb.max()) - max(pa.min(), pb.min())
        if depth <= 0.0:        # a separating axis: apart; convex polygons are closest at a vertex
            return min(min(b.signed_distance_m(p) for p in ca), min(a.signed_distance_m(p) for p in cb))
        overlap = min(overlap, depth)
    return -overlap


def gap_m(a: Placed, b: Placed) -> float:
    """The distance between two placed footprints [m]; negative: they overlap (by about that much)."""
    if a.footprint.is_circle:
        return b.signed_distance_m(a.centre) - a.footprint.radius_m
    if b.footprint.is_circle:
        return a.signed_distance_m(b.centre) - b.footprint.radius_m
    return _box_gap_m(a, b)


def margin_inside_m(placed: Placed, area: Tuple[float, float, float, float]) -> float:
    """How far the footprint stays inside the axis-aligned area (x_min, x_max, y_min, y_max) [m]; negative: it
    sticks out by that much."""
    x_min, x_max, y_min, y_max = area
    if placed.footprint.is_circle:
        r = placed.footprint.radius_m
        xs, ys = np.array([placed.x - r, placed.x + r]), np.array([placed.y - r, placed.y + r])
    else:
        corners = placed.corners()
        xs, ys = corners[:, 0], corners[:, 1]
    return float(min(xs.min() - x_min, x_max - xs.max(), ys.min() - y_min, y_max - ys.max()))


def yaw_of(world_T_model: np.ndarray) -> float:
    """The heading of a 4x4 pose about the world z axis [rad] (its footprint's yaw)."""
    R = np.asarray(world_T_model, dtype=float)[:3, :3]
    return math.atan2(R[1, 0], R[0, 0])
