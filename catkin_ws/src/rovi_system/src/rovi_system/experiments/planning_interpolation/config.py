"""planning_interpolation's configuration: the dataclass behind config/experiments/planning_interpolation.yaml."""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Dict, List, Tuple

import ur5_description
import wsg50
from ros_utils.params import load_yaml_config
from ros_utils.transforms import check_rigid, make_transform

METHODS = ("lin", "par")
VARIANT_LABEL = "joint_move_to_orient"
STARTS = ("home", "original")
NUM_WAYPOINTS = 7
CONFIG_PATH = Path(__file__).resolve().parents[4] / "config" / "experiments" / "planning_interpolation.yaml"


@dataclasses.dataclass
class StartPose:
    xyz: Tuple[float, float, float]
    R: List[List[float]]


@dataclasses.dataclass
class Reference:
    duration_lin_s: List[float]
    duration_par_s: List[float]
    path_length_lin_m: List[float]
    path_length_par_m: List[float]
    duration_rel_tolerance: float = 0.005


@dataclasses.dataclass
class PlanningInterpolationConfig:
    repetitions: int
    v_max_m_s: float
    a_max_m_s2: float
    corner_radius_m: float
    eq_radius_m: float
    export_dt_s: float
    joint_dt_s: float
    robot_base_xyz_m: Tuple[float, float, float]
    robot_base_yaw_rad: float
    pick_locations_m: List[Tuple[float, float, float]]
    pick_offset_m: Tuple[float, float, float]
    pre_pick_offset_m: Tuple[float, float, float]
    via_points_tcp_m: List[Tuple[float, float, float]]
    starts: List[str]
    original_start_base_T_ee: List[StartPose]
    reference: Reference
    # The robot's own constants (ur5_description, wsg50); a YAML may override them.
    home_q_rad: List[float] = dataclasses.field(default_factory=lambda: list(ur5_description.HOME_Q_RAD))
    ee_T_tcp_xyz_m: Tuple[float, float, float] = dataclasses.field(
        default_factory=lambda: tuple(float(v) for v in wsg50.EE_T_TCP[:3, 3]))
    execute: bool = True                  # run the home-start joint trajectories in bullet_sim
    # Before a trajectory is sent to the controller it is swept through the scene's collision model (table and
    # obstacles, scene.sweep); one that touches anything is not executed, as on a real cell. execute_colliding
    # runs them anyway, to show that the simulator agrees (diagnosis; such runs are labelled).
    execute_colliding: bool = False
    # Sim scenes, each with the table and a static object at the pick location. "original_no_obstacles" is the
    # original's own scene for this test (test_planning_interpolation.launch: workcell.launch with obstacles false,
    # spec §7; spawn_obstacles() is used only by planning_moveit and pick_and_place, spec §1.4); "with_obstacles" adds
    # the world's obstacles, which the original's interpolation test never had (its via points lie in the crate).
    sim_scenes: Dict[str, List[str]] = dataclasses.field(default_factory=lambda: {
        "original_no_obstacles": [], "with_obstacles": ["coffecan1", "mug1", "crate1"]})
    sim_object_model: str = "bottle"
    # Kinematic feasibility (no dynamics): every IK branch of the start pose as q0 of the nearest-solution rule,
    # each joint trajectory swept through the sim's collision scene (Simulator.closest_points) every
    # feasibility_stride-th sample; the robot base link (fixed on the table top) is not counted.
    feasibility_check: bool = True
    feasibility_stride: int = 5
    feasibility_obstacles: List[str] = dataclasses.field(default_factory=lambda: ["coffecan1", "mug1", "crate1"])
    # Variant "joint_move_to_orient" (labelled as such everywhere, never mixed with the spec's trajectories): a
    # joint-space rest-to-rest move from the home joints to an IK solution of waypoint `variant_from_row` (the orient
    # via point), then the spec's Cartesian trajectory from that waypoint on. Among the solutions (joints at +-pi in
    # both representations) it takes the one whose whole motion has no kinematic table contact, nearest the home
    # joints. The spec's home -> orient line cannot be followed on the wrist-up branch within the +-pi joint limits.
    variant: bool = True
    variant_from_row: int = 1
    variant_qd_max_rad_s: float = 1.0
    variant_qdd_max_rad_s2: float = 1.0

    def validate(self):
        if self.feasibility_stride < 1:
            raise ValueError(f"'feasibility_stride' must be >= 1, got {self.feasibility_stride}")
        if self.repetitions < 1:
            raise ValueError(f"'repetitions' must be >= 1, got {self.repetitions}")
        for name in ("v_max_m_s", "a_max_m_s2", "corner_radius_m", "eq_radius_m", "export_dt_s", "joint_dt_s"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"'{name}' must be positive, got {getattr(self, name)}")
        if len(self.home_q_rad) != 6:
            raise ValueError(f"'home_q_rad' needs 6 joint angles, got {len(self.home_q_rad)}")
        if len(self.via_points_tcp_m) != NUM_WAYPOINTS - 3:
            raise ValueError(f"'via_points_tcp_m' needs {NUM_WAYPOINTS - 3} points, got {len(self.via_points_tcp_m)}")
        unknown = sorted(set(self.starts) - set(STARTS))
        if unknown or not self.starts:
            raise ValueError(f"'starts' must be a non-empty subset of {list(STARTS)}, got {self.starts}")
        n = len(self.pick_locations_m)
        if len(self.original_start_base_T_ee) != n:
            raise ValueError(f"'original_start_base_T_ee' needs one pose per pick location ({n})")
        for i, start in enumerate(self.original_start_base_T_ee):
            check_rigid(make_transform(start.xyz, R=start.R), f"'original_start_base_T_ee[{i}]'", tol=1e-5)
        ref = self.reference
        for name in ("duration_lin_s", "duration_par_s", "path_length_lin_m", "path_length_par_m"):
            if len(getattr(ref, name)) != n:
                raise ValueError(f"'reference/{name}' needs {n} values, one per pick location")

    def reference_of(self, method: str, pick_index: int) -> Tuple[float, float]:
        """(Table 3 duration [s], the original's EE path length [m]) of one method at one pick location."""
        ref = self.reference
        if method == "lin":
            return ref.duration_lin_s[pick_index], ref.path_length_lin_m[pick_index]
        return ref.duration_par_s[pick_index], ref.path_length_par_m[pick_index]


def default_config_path() -> Path:
    """config/experiments/planning_interpolation.yaml of the rovi_system package (source or install space)."""
    try:
        import rospkg  # pylint: disable=import-outside-toplevel

        return Path(rospkg.RosPack().get_path("rovi_system")) / "config" / "experiments" / CONFIG_PATH.name
    except Exception:  # pylint: disable=broad-except  (rospkg missing or package not found: the source tree)
        return CONFIG_PATH


def load_config(path=None) -> PlanningInterpolationConfig:
    return load_yaml_config(PlanningInterpolationConfig, path or default_config_path())
