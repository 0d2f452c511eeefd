"""RViz markers of the workcell and of a trial (visualization_msgs/MarkerArray; no rospy, no roscore needed).

``world_markers(scene)`` draws a trial's scene from the models' own collision geometry (models/<type>/model.urdf,
read by ur5_planner.urdf.parse_model_shapes): the table, the pick and place pads, the obstacles and the object, each
primitive as its marker type (box CUBE, cylinder CYLINDER, sphere SPHERE, mesh hull TRIANGLE_LIST), one namespace
per model instance (``MARKER_NS``), all in the world frame. ``TrialMarkers`` collects what one trial shows: the
planned TCP path of every executed leg, the TCP path as executed, the grasp candidates (an arrow from each pre-pick
to its grasp) and the estimated object pose beside the true one (axes plus the model's shapes in two colours).

Frames: every pose is world_T_* (4, 4) [m]; points are world xyz [m].
"""
from __future__ import annotations

import dataclasses
import functools
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from geometry_msgs.msg import Point, Pose, Vector3
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from ros_utils import transforms as tf

RGBA = Tuple[float, float, float, float]

# namespace prefix of each kind of world marker; a marker's ns is "<prefix>/<instance name>"
MARKER_NS = {"table": "table", "pad": "pads", "obstacle": "obstacles", "object": "objects"}
PAD_NAMES = ("pick_pad", "place_pad")
TRIAL_NS = ("planned_path", "executed_path", "grasp_candidates", "estimate", "ground_truth")


@dataclasses.dataclass
class MarkerConfig:
    """Looks of the markers (YAML keys of config/markers.yaml)."""
    frame_id: str = "world"
    table_rgba: RGBA = (0.78, 0.77, 0.74, 1.0)
    pick_pad_rgba: RGBA = (0.77, 0.76, 0.58, 1.0)
    place_pad_rgba: RGBA = (0.13, 0.54, 0.13, 1.0)
    obstacle_rgba: RGBA = (0.85, 0.35, 0.2, 0.9)
    object_rgba: RGBA = (0.95, 0.95, 0.95, 0.9)
    planned_rgba: RGBA = (0.2, 0.5, 1.0, 1.0)
    executed_rgba: RGBA = (1.0, 0.6, 0.0, 1.0)
    grasp_rgba: RGBA = (1.0, 0.9, 0.1, 0.9)
    first_grasp_rgba: RGBA = (0.1, 1.0, 0.3, 1.0)     # the candidate the task planner tries first
    estimate_rgba: RGBA = (0.1, 0.9, 0.2, 0.5)
    truth_rgba: RGBA = (0.9, 0.9, 0.9, 0.5)
    path_width_m: float = 0.004
    axis_length_m: float = 0.08
    axis_width_m: float = 0.006
    grasp_shaft_m: float = 0.006
    executed_min_step_m: float = 0.002    # the executed path takes a point only after the TCP moved this far
    max_path_points: int = 20000          # per LINE_STRIP (rviz draws each point; a leg at 1 mm has ~1000)
    pad_tolerance_m: float = 0.001        # a table primitive whose footprint matches a pad area this well is that pad

    def validate(self):
        for field in dataclasses.fields(self):
            if field.name.endswith("_rgba"):
                rgba = getattr(self, field.name)
                if len(rgba) != 4 or not all(0.0 <= v <= 1.0 for v in rgba):
                    raise ValueError(f"{field.name} must be 4 values in [0, 1], got {list(rgba)}")
        for name in ("path_width_m", "axis_length_m", "axis_width_m", "grasp_shaft_m", "pad_tolerance_m"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.executed_min_step_m < 0.0 or self.max_path_points < 2:
            raise ValueError("executed_min_step_m must be >= 0 and max_path_points >= 2")


@functools.lru_cache(maxsize=None)
def model_shapes(model_type: str) -> tuple:
    """The collision primitives of a model type in its model frame (ur5_planner.urdf.Shape, cached)."""
    import rovi_models
    from ur5_planner.urdf import parse_model_shapes
    return tuple(parse_model_shapes(rovi_models.model_urdf(model_type)))


def _colour(rgba: Sequence[float]) -> ColorRGBA:
    return ColorRGBA(*(float(v) for v in rgba))


def _marker(ns: str, marker_id: int, marker_type: int, frame_id: str, rgba, pose: Optional[np.ndarray] = None,
            scale=(1.0, 1.0, 1.0)) -> Marker:
    m = Marker(header=Header(frame_id=frame_id), ns=ns, id=int(marker_id), type=marker_type, action=Marker.ADD)
    m.pose = tf.to_pose_msg(pose) if pose is not None else Pose()
    if pose is None:
        m.pose.orientation.w = 1.0
    m.scale = Vector3(*(float(v) for v in scale))
    m.color = _colour(rgba)
    m.frame_locked = False
    return m


def _hull_triangles(vertices: np.ndarray) -> List[Point]:
    """The convex hull of (N, 3) vertices as a TRIANGLE_LIST's points (outward winding)."""
    from scipy.spatial import ConvexHull
    hull = ConvexHull(vertices)
    centre = vertices.mean(axis=0)
    points = []
    for tri in hull.simplices:
        a, b, c = vertices[tri]
        if np.dot(np.cross(b - a, c - a), a - centre) < 0.0:
            b, c = c, b
        points += [Point(*map(float, p)) for p in (a, b, c)]
    return points


def shape_marker(shape, world_T_owner: np.ndarray, ns: str, marker_id: int, rgba, frame_id: str) -> Marker:
    """One collision primitive (ur5_planner.urdf.Shape, origin = owner_T_shape) as a marker at world_T_owner."""
    world_T_shape = np.asarray(world_T_owner, dtype=float) @ np.asarray(shape.origin, dtype=float)
    if shape.kind == "box":
        return _marker(ns, marker_id, Marker.CUBE, frame_id, rgba, world_T_shape, shape.size)
    if shape.kind == "cylinder":
        radius_m, length_m = shape.size[:2]
        return _marker(ns, marker_id, Marker.CYLINDER, frame_id, rgba, world_T_shape,
                       (2 * radius_m, 2 * radius_m, length_m))
    if shape.kind == "sphere":
        return _marker(ns, marker_id, Marker.SPHERE, frame_id, rgba, world_T_shape, (2 * shape.size[0],) * 3)
    if shape.kind == "convex" and shape.vertices is not None:
        m = _marker(ns, marker_id, Marker.TRIANGLE_LIST, frame_id, rgba, world_T_shape)
        m.points = _hull_triangles(np.asarray(shape.vertices, dtype=float).reshape(-1, 3))
        return m
    raise ValueError(f"shape_marker {ns!r} {marker_id}: no marker for a {shape.kind!r} shape")


def model_markers(model_type: str, world_T_model: np.ndarray, ns: str, rgba, frame_id: str) -> List[Marker]:
    """Every collision primitive of ``model_type`` at ``world_T_model``, ids 0.. in the URDF's order."""
    return [shape_marker(s, world_T_model, ns, i, rgba, frame_id) for i, s in enumerate(model_shapes(model_type))]


def _footprint_xy(world_T_shape: np.ndarray, size) -> Tuple[float, float, float, float]:
    """(x_min, x_max, y_min, y_max) [m] of an upright box's footprint."""
    half = np.abs(world_T_shape[:2, :2]) @ (0.5 * np.asarray(size[:2], dtype=float))
    x, y = world_T_shape[:2, 3]
    return (x - half[0], x + half[0], y - half[1], y + half[1])


def table_markers(world_T_table: np.ndarray, pad_areas_xy: Dict[str, Sequence[float]], config: MarkerConfig,
                  model_type: str = "table") -> List[Marker]:
    """The table's primitives: those whose footprint is a pad area (``pad_areas_xy``: name -> x_min, x_max, y_min,
    y_max in the world) in ns "pads/<name>", the others in ns "table/table"."""
    out, table_id = [], 0
    pad_rgba = {"pick_pad": config.pick_pad_rgba, "place_pad": config.place_pad_rgba}
    for shape in model_shapes(model_type):
        world_T_shape = world_T_table @ shape.origin
        pad = None
        if shape.kind == "box":
            footprint = _footprint_xy(world_T_shape, shape.size)
            pad = next((name for name, area in pad_areas_xy.items()
                        if np.max(np.abs(np.subtract(footprint, area))) <= config.pad_tolerance_m), None)
        if pad is not None:
            out.append(shape_marker(shape, world_T_table, f"{MARKER_NS['pad']}/{pad}", 0,
                                    pad_rgba.get(pad, config.table_rgba), config.frame_id))
        else:
            out.append(shape_marker(shape, world_T_table, f"{MARKER_NS['table']}/table", table_id,
                                    config.table_rgba, config.frame_id))
            table_id += 1
    return out


def world_markers(scene, world=None, config: Optional[MarkerConfig] = None) -> MarkerArray:
    """The scene of a trial (rovi_system.pipeline.scene.SceneSetup) as markers in the world frame: the table and
    its pads (at the world file's table pose), ``scene.obstacles`` and the object at ``scene.world_T_obj`` (none
    when it is absent on purpose). ``world``: a rovi_models World (default models/worlds/workcell.world)."""
    from rovi_system.scenario import PICK_AREA_XY, PLACE_AREA_XY
    config = config or MarkerConfig()
    config.validate()
    if world is None:
        import rovi_models
        world = rovi_models.load_world()
    tables = [m for m in world.models if m.type == "table"]
    if len(tables) != 1:
        raise ValueError(f"world_markers: the world {world.name!r} has {len(tables)} tables, expected one")
    markers = table_markers(np.asarray(tables[0].world_T_model, dtype=float),
                            dict(zip(PAD_NAMES, (PICK_AREA_XY, PLACE_AREA_XY))), config, tables[0].type)
    found = {m.ns for m in markers}
    missing = [p for p in PAD_NAMES if f"{MARKER_NS['pad']}/{p}" not in found]
    if missing:
        raise ValueError(f"world_markers: no table primitive matches the pad areas {missing}")
    for obstacle in scene.obstacles:
        markers += model_markers(obstacle.model, obstacle.world_T_model, f"{MARKER_NS['obstacle']}/{obstacle.name}",
                                 config.obstacle_rgba, config.frame_id)
    if scene.world_T_obj is not None:
        markers += model_markers(scene.object_model, scene.world_T_obj, f"{MARKER_NS['object']}/{scene.object_name}",
                                 config.object_rgba, config.frame_id)
    return MarkerArray(markers=markers)


# --- the trial's markers ------------------------------------------------------------------------------------------
def line_strip(points_xyz: np.ndarray, ns: str, marker_id: int, rgba, config: MarkerConfig) -> Marker:
    m = _marker(ns, marker_id, Marker.LINE_STRIP, config.frame_id, rgba, scale=(config.path_width_m, 0.0, 0.0))
    m.points = [Point(*map(float, p)) for p in np.asarray(points_xyz, dtype=float).reshape(-1, 3)]
    return m


def arrow(start_xyz, end_xyz, ns: str, marker_id: int, rgba, shaft_m: float, frame_id: str) -> Marker:
    """An ARROW from start to end (points form: scale x shaft, y head diameter, z head length)."""
    m = _marker(ns, marker_id, Marker.ARROW, frame_id, rgba, scale=(shaft_m, 2.0 * shaft_m, 3.0 * shaft_m))
    m.points = [Point(*map(float, start_xyz)), Point(*map(float, end_xyz))]
    return m


def axes_markers(world_T_frame: np.ndarray, ns: str, first_id: int, config: MarkerConfig) -> List[Marker]:
    """The frame's x, y, z axes as red, green, blue arrows, ids first_id..first_id + 2."""
    origin = world_T_frame[:3, 3]
    return [arrow(origin, origin + config.axis_length_m * world_T_frame[:3, k], ns, first_id + k,
                  (float(k == 0), float(k == 1), float(k == 2), 1.0), config.axis_width_m, config.frame_id)
            for k in range(3)]


def text_marker(text: str, xyz, ns: str, marker_id: int, rgba, height_m: float, frame_id: str) -> Marker:
    m = _marker(ns, marker_id, Marker.TEXT_VIEW_FACING, frame_id, rgba, tf.make_transform(xyz), (0.0, 0.0, height_m))
    m.text = text
    return m


class TrialMarkers:
    """What one trial shows, gathered as it runs, and its MarkerArray (``marker_array``; the first marker is a
    DELETEALL, so a display of this topic keeps only the current trial)."""

    def __init__(self, config: Optional[MarkerConfig] = None,
                 shapes_of: Callable[[str], Sequence] = model_shapes):
        self.config = config or MarkerConfig()
        self.config.validate()
        self.shapes_of = shapes_of
        self.clear()

    def clear(self) -> None:
        self.planned: List[np.ndarray] = []
        self.executed: List[np.ndarray] = []
        self.grasps: List[Tuple[np.ndarray, np.ndarray]] = []
        self.estimate: Optional[Tuple[str, np.ndarray]] = None
        self.truth: Optional[Tuple[str, np.ndarray]] = None

    def add_planned_leg(self, world_p_tcp: np.ndarray) -> None:
        """A leg's planned TCP path, (K, 3) world points [m]."""
        points = np.asarray(world_p_tcp, dtype=float).reshape(-1, 3)
        if len(points) >= 2:
            self.planned.append(points)

    def add_executed_point(self, world_p_tcp) -> bool:
        """The TCP where it is now; True when it moved at least executed_min_step_m since the last point (kept)."""
        p = np.asarray(world_p_tcp, dtype=float).reshape(3)
        if self.executed and np.linalg.norm(p - self.executed[-1]) < self.config.executed_min_step_m:
            return False
        self.executed.append(p)
        return True

    def set_grasps(self, grasps) -> None:
        """The grasp candidates, first tried first: pipeline.grasp.GraspPlan (pre_pick, grasp world_T_tcp)."""
        self.grasps = [(np.asarray(g.pre_pick, dtype=float), np.asarray(g.grasp, dtype=float)) for g in grasps]

    def set_estimate(self, model_type: str, world_T_obj: np.ndarray) -> None:
        self.estimate = (model_type, np.asarray(world_T_obj, dtype=float))

    def set_truth(self, model_type: str, world_T_obj: np.ndarray) -> None:
        self.truth = (model_type, np.asarray(world_T_obj, dtype=float))

    def _pose_markers(self, ns: str, entry, rgba, label: str) -> List[Marker]:
        model_type, world_T_obj = entry
        c = self.config
        out = axes_markers(world_T_obj, ns, 0, c)
        out.append(text_marker(label, world_T_obj[:3, 3] + np.array([0.0, 0.0, 0.3]), ns, 3, rgba[:3] + (1.0,),
                               0.03, c.frame_id))
        out += [shape_marker(s, world_T_obj, ns, 4 + i, rgba, c.frame_id)
                for i, s in enumerate(self.shapes_of(model_type))]
        return out

    def markers(self) -> List[Marker]:
        c = self.config
        out = [line_strip(leg[-c.max_path_points:], "planned_path", i, c.planned_rgba, c)
               for i, leg in enumerate(self.planned)]
        if len(self.executed) >= 2:
            out.append(line_strip(np.array(self.executed[-c.max_path_points:]), "executed_path", 0,
                                  c.executed_rgba, c))
        out += [arrow(pre[:3, 3], grasp[:3, 3], "grasp_candidates", i,
                      c.first_grasp_rgba if i == 0 else c.grasp_rgba, c.grasp_shaft_m, c.frame_id)
                for i, (pre, grasp) in enumerate(self.grasps)]
        if self.estimate is not None:
            out += self._pose_markers("estimate", self.estimate, tuple(c.estimate_rgba), "estimate")
        if self.truth is not None:
            out += self._pose_markers("ground_truth", self.truth, tuple(c.truth_rgba), "ground truth")
        return out

    def marker_array(self) -> MarkerArray:
        delete_all = Marker(header=Header(frame_id=self.config.frame_id), action=Marker.DELETEALL)
        return MarkerArray(markers=[delete_all] + self.markers())


def tcp_path(world_T_base: np.ndarray, base_T_tcp: Callable[[np.ndarray], np.ndarray], Q_rad) -> np.ndarray:
    """(K, 3) world TCP points of the joint path Q_rad (K, 6) through the forward kinematics ``base_T_tcp``."""
    return np.array([(world_T_base @ base_T_tcp(q))[:3, 3] for q in np.asarray(Q_rad, dtype=float).reshape(-1, 6)])
