"""planning_sampling's configuration (config/experiments/planning_sampling.yaml) and its trials.csv columns."""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Dict, List

import ur5_description
from ros_utils.params import load_yaml_config

CONFIG_PATH = Path(__file__).resolve().parents[4] / "config" / "experiments" / "planning_sampling.yaml"

FIELDS = ["trial", "location", "planner", "reuse", "iteration", "status", "success", "planning_time_s",
          "goal_time_s", "query_time_s", "simplify_time_s", "attempts", "roadmap_reused", "roadmap_vertices",
          "path_length_rad", "replanned", "tcp_path_length_m",
          "goal_position_error_m", "lower_bound_s_a0", "lower_bound_s_a1"] + [
              f"{k}_a{i}" for i in range(2) for k in
              ("duration_s", "within_limits", "collision_free", "max_torque_ratio", "method", "postprocess_time_s",
               "max_velocity_ratio", "max_acceleration_ratio", "executed", "exec_ok", "tracking_error_rad",
               "effort_ratio", "saturated_cycles", "obstacle_contacts", "table_contacts", "object_contacts",
               "contact_links")]


@dataclasses.dataclass
class PlanningSamplingConfig:
    iterations: int
    planners: List[str]
    roadmap_reuse: List[bool]
    max_planning_time_s: float
    planning_attempts: int
    motion_resolution_rad: float
    padding_m: float
    simplify_time_s: float
    robot_base_xyz_m: List[float]
    object_model: str
    pick_locations_m: List[List[float]]
    grasp_offset_m: List[float]
    position_tolerance_m: List[float]
    orientation_tolerance_rad: List[float]
    obstacles: List[str]
    max_velocity_rad_s: float
    acceleration_limits_rad_s2: List[float]
    dt_s: float
    home_q_rad: List[float] = dataclasses.field(default_factory=lambda: list(ur5_description.HOME_Q_RAD))
    goal_approach_m: float = 0.0
    goal_approach_states: int = 8
    execute_per_case: int = 10           # sim execution: the first N queries of every (planner, mode, location)
    execute_sample_dt_s: float = 0.01    # trajectory samples sent to the controller (it interpolates quintically)
    motion_check: str = "clearance"
    reference: Dict[str, Dict[str, float]] = dataclasses.field(default_factory=dict)
    targets: Dict[str, float] = dataclasses.field(default_factory=dict)

    def validate(self):
        if self.iterations < 1:
            raise ValueError(f"iterations must be >= 1, got {self.iterations}")
        if self.execute_per_case < 0 or not self.execute_sample_dt_s > 0:
            raise ValueError("execute_per_case must be >= 0 and execute_sample_dt_s > 0")
        if len(self.acceleration_limits_rad_s2) != 2:
            raise ValueError("acceleration_limits_rad_s2 must hold two values (the original's and ours)")
        import ur5_planner  # pylint: disable=import-outside-toplevel
        for planner in self.planners:
            ur5_planner.check_planner(planner)     # the planner registry's word; its error lists the valid names

    def reuse_modes(self, planner: str) -> List[bool]:
        """The roadmap modes a planner runs in (only the registry's roadmap planners can reuse a roadmap)."""
        import ur5_planner  # pylint: disable=import-outside-toplevel
        return list(self.roadmap_reuse) if ur5_planner.is_roadmap_planner(planner) else [False]


def default_config_path() -> Path:
    return CONFIG_PATH


def load_config(path=None) -> PlanningSamplingConfig:
    return load_yaml_config(PlanningSamplingConfig, path or default_config_path())
