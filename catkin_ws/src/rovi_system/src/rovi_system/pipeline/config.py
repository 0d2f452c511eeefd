"""Configuration of the pick-and-place pipeline (config/pick_and_place.yaml), one dataclass per concern.

Every length is in metres, every angle in radians, every duration in seconds (sim time unless the name says wall).
Loaded with ``ros_utils.params.load_config``: unknown keys and wrong types raise ConfigError naming the key.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import ur5_description
from ros_utils.params import load_yaml_config

ESTIMATORS = ("ransac", "linemod", "ground_truth")


@dataclasses.dataclass
class GraspSpec:
    """A side grasp of one object type (the report's suggested lookup table).

    The TCP goes to ``tcp_offset_m`` in the object frame (z up from the bottom centre), its approach axis (TCP +y)
    horizontal and its jaws closing across the object. ``symmetry_order`` says which approach yaws are equivalent
    (4: the four faces of a square box; 0: any yaw, a cylinder); of those, the one nearest the direction from the
    robot base to the object is used. ``width_m`` is the jaw gap expected on the object, verified after the grasp
    within ``width_tolerance_m``. With ``square_tolerance_m`` > 0 (a box of square section, ``symmetry_order`` 4), a
    gap more than that above ``width_m`` after the close means the jaws hold the box on two opposite vertical edges,
    a few degrees off square (the estimate's yaw error): the grasp is made again turned by the yaw the gap implies
    (``budget.squaring_attempts``), because a box held on its edges turns about the jaw axis in the carry. The
    tolerances are those of the pre-pick pose goal (position box side lengths
    and XYZ Euler angles of goal_R^T tcp_R).
    """
    tcp_offset_m: Tuple[float, float, float] = (0.0, 0.0, 0.10)
    symmetry_order: int = 4
    width_m: float = 0.071
    width_tolerance_m: float = 0.010
    square_tolerance_m: float = 0.0      # 0: no squaring
    position_tolerance_m: Tuple[float, float, float] = (0.001, 0.001, 0.001)
    orientation_tolerance_rad: Tuple[float, float, float] = (0.005, 0.005, 0.005)
    pre_pick_distance_m: float = 0.12
    pre_pick_alternatives_m: List[float] = dataclasses.field(default_factory=list)   # shorter slide-ins tried next

    def validate(self):
        if self.symmetry_order < 0:
            raise ValueError(f"symmetry_order must be >= 0 (0: any yaw), got {self.symmetry_order}")
        if not 0.0 < self.width_m < 0.102:
            raise ValueError(f"width_m must be within the WSG50's 0..0.102 m stroke, got {self.width_m}")
        if self.square_tolerance_m < 0 or (self.square_tolerance_m > 0 and self.symmetry_order != 4):
            raise ValueError("square_tolerance_m must be >= 0, and > 0 only for a box of square section "
                             f"(symmetry_order 4), got {self.square_tolerance_m} with order {self.symmetry_order}")
        if self.width_tolerance_m <= 0 or self.pre_pick_distance_m <= 0 or any(
                d <= 0 for d in self.pre_pick_alternatives_m):
            raise ValueError("width_tolerance_m and pre_pick_distance_m must be > 0")
        for name in ("position_tolerance_m", "orientation_tolerance_rad"):
            if any(v < 0 for v in getattr(self, name)):
                raise ValueError(f"{name} must be >= 0")


@dataclasses.dataclass
class GraspSynthesisConfig:
    """Grasps generated from the model's shape (``ur5_planner.grasp_synthesis``) for a movable object that the grasp
    table does not name (the table is the override). The synthesis keeps the pairs the grip of
    ``motion.grasp_effort_n`` holds; the pipeline tries the best grasp of each approach bin, the best quality tier
    first and within a tier the approach nearest the direction from the robot base. Each candidate's jaw gap is
    verified within ``width_tolerance_m``; the pre-pick distances and pose tolerances are ``GraspSpec``'s."""
    samples: int = 400
    seed: int = 0
    approach_bin_rad: float = 0.2617993877991494     # 15 deg: at most 24 approaches (as a cylinder's table entry)
    quality_tier: float = 0.05
    width_tolerance_m: float = 0.010
    pre_pick_distance_m: float = 0.12
    pre_pick_alternatives_m: List[float] = dataclasses.field(default_factory=lambda: [0.08])

    def validate(self):
        if self.samples < 1 or not 0 <= self.seed < 2 ** 32:
            raise ValueError(f"grasp_synthesis: samples must be >= 1 and seed in [0, 2**32), got {self.samples}, "
                             f"{self.seed}")
        if not 0 < self.approach_bin_rad <= 3.14159 or self.quality_tier <= 0 or self.width_tolerance_m <= 0:
            raise ValueError("grasp_synthesis: approach_bin_rad must be in (0, pi], quality_tier and "
                             "width_tolerance_m > 0")
        if self.pre_pick_distance_m <= 0 or any(d <= 0 for d in self.pre_pick_alternatives_m):
            raise ValueError("grasp_synthesis: pre_pick_distance_m and pre_pick_alternatives_m must be > 0")


@dataclasses.dataclass
class BudgetConfig:
    """Bounded retries: how often a phase may be tried before the trial fails in that phase."""
    estimate_attempts: int = 3      # each with a fresh cloud and the next vision_retry parameters
    plan_attempts: int = 3          # per planning phase (pick, place, home)
    execute_attempts: int = 2       # a failed execution re-plans from where the arm stopped
    grasp_attempts: int = 2         # re-open, re-approach is not tried: re-close in place
    squaring_attempts: int = 3      # re-grasps turned by the yaw the jaw gap implies (GraspSpec.square_tolerance_m)
    release_attempts: int = 3       # a stuck release backs the TCP off a little and opens again

    def validate(self):
        for f in dataclasses.fields(self):
            if getattr(self, f.name) < 1:
                raise ValueError(f"budget/{f.name} must be >= 1, got {getattr(self, f.name)}")


@dataclasses.dataclass
class MotionConfig:
    """Straight-line (Cartesian) moves, executed trajectories and the gripper."""
    cartesian_speed_m_s: float = 0.25
    cartesian_acceleration_m_s2: float = 1.0
    cartesian_dt_s: float = 0.01
    trajectory_dt_s: float = 0.01        # resampling of the planner's 1 kHz trajectories before execution
    lift_m: float = 0.10
    lift_alternatives_m: List[float] = dataclasses.field(default_factory=lambda: [0.20])   # when lift_m has no
    #                                    upright carry (a held object below the crate's top cannot pass over it)
    place_height_m: float = 0.001        # object bottom above the place pad when it is released
    pre_place_height_m: float = 0.10     # above the place pose, where the placing plan ends
    retreat_distance_m: float = 0.10     # back along the approach axis after the release
    grasp_effort_n: float = -20.0
    grasp_effort_roll_over_n: float = -35.0    # any carry but the straight upright one (it swings or turns the object)
    release_effort_n: float = 10.0
    grasp_settle_s: float = 0.6          # 0.4 s effort ramp plus settling
    release_settle_s: float = 0.5
    home_q_rad: Tuple[float, float, float, float, float, float] = tuple(ur5_description.HOME_Q_RAD)  # robot.yaml
    place_surface_z_m: float = 0.75      # the place pad's top (spec §1.2)
    contact_check_period_s: float = 0.01
    holding_goal_tolerance_rad: float = 0.04   # goal tolerance while holding the object (an unmodelled payload)
    holding_max_velocity_rad_s: float = 1.2    # joint limits of the carry, so the held object does not slip
    holding_max_acceleration_rad_s2: float = 1.5
    place_sag_compensation: bool = True        # add the measured steady-state joint error to the descent
    place_sag_settle_s: float = 0.1            # wait at the pre-place before measuring it
    place_sag_ramp_fraction: float = 0.5       # phased in over this share of the descent
    place_sag_max_rad: float = 0.08            # larger errors are not a payload sag: no compensation
    release_dwell_s: float = 0.2               # after the jaws are open, before the retreat (the object settles)
    retreat_goal_tolerance_rad: float = 0.04   # the retreat only has to clear the object
    direct_first: bool = True                  # try the straight joint-space line before OMPL (nothing held)
    carry_max_velocity_rad_s: float = 2.0      # joint limits of the carry (it never turns the object about
    carry_max_acceleration_rad_s2: float = 3.0 # the jaw axis, the one rotation only friction resists)
    upright_carry: bool = True                 # carry the object upright (MotionGenerator.upright_carry)
    carry_max_jaw_rotation_rad: float = 0.05   # the carry's total turn of the TCP about its jaw axis
    carry_max_tilt_rad: float = 0.05           # an upright carry's largest tilt of the TCP from upright
    line_limit_margin_rad: float = 0.002       # a carry's place and retreat lines keep this far from the limits
    place_roll_margin_rad: float = 0.003       # place rolls tried besides 0 (moves q6 off its limit at pi)
    carry_allow_roll_over: bool = True         # when nothing upright exists: roll the object over (a full turn)
    grasp_by_upright_carry: bool = True        # of the reachable grasps, take one with an upright carry
    carry_family_tolerance_rad: float = 0.1    # q2 + q3 + q4 and q6 of the carry's goal vs its start
    carry_via_offsets_rad: List[Tuple[float, float]] = dataclasses.field(default_factory=lambda: [
        (-0.4, 0.0), (-0.8, 0.0), (-0.4, -0.4), (-0.8, -0.8), (0.0, -0.6), (-1.2, 0.0)])   # (dq2, dq3) of via states
    carry_fallback_max_jaw_rotation_rad: float = 0.2   # an OMPL carry (when no other exists) may turn this much
    release_open_gap_m: float = 0.090          # the retreat starts once the jaws are this far open
    release_timeout_s: float = 1.5
    release_poll_s: float = 0.02
    release_unstick_m: float = 0.004            # nudge along the approach axis of a stuck release

    def validate(self):
        for name in ("cartesian_speed_m_s", "cartesian_acceleration_m_s2", "cartesian_dt_s", "trajectory_dt_s",
                     "lift_m", "pre_place_height_m", "retreat_distance_m", "contact_check_period_s",
                     "carry_max_velocity_rad_s",
                     "carry_max_acceleration_rad_s2", "carry_max_jaw_rotation_rad", "carry_max_tilt_rad",
                     "line_limit_margin_rad", "carry_family_tolerance_rad",
                     "carry_fallback_max_jaw_rotation_rad",
                     "release_open_gap_m", "release_timeout_s", "release_poll_s", "release_unstick_m"):
            if not getattr(self, name) > 0:
                raise ValueError(f"motion/{name} must be > 0, got {getattr(self, name)}")
        if not 0.0 < self.place_sag_ramp_fraction <= 1.0:
            raise ValueError(f"motion/place_sag_ramp_fraction must be within (0, 1], got {self.place_sag_ramp_fraction}")
        for name in ("place_sag_settle_s", "place_sag_max_rad", "release_dwell_s", "retreat_goal_tolerance_rad"):
            if getattr(self, name) < 0:
                raise ValueError(f"motion/{name} must be >= 0, got {getattr(self, name)}")
        if not 0.0 <= self.place_roll_margin_rad <= 0.1:
            raise ValueError(f"motion/place_roll_margin_rad must be within 0..0.1 rad, got {self.place_roll_margin_rad}")
        if self.grasp_effort_n >= 0 or self.grasp_effort_roll_over_n >= 0 or self.release_effort_n <= 0:
            raise ValueError("motion: grasp_effort_n must be < 0 (closing) and release_effort_n > 0 (opening)")


@dataclasses.dataclass
class TaskPlanConfig:
    """The task plan's search (pipeline.task_plan): the strategies in the order tried, the lift's margin and the
    regrasp's set-down targets."""
    strategies: List[str] = dataclasses.field(default_factory=lambda: ["upright", "regrasp", "roll_over", "ompl"])
    # the lift is also checked from starts this far off the planned grasp state (joint offsets, rad): the arm
    # ends the grasp where the controller and the gripper's forces leave it, and a lift that only grazes an arm
    # link in the plan collides from there
    lift_start_offsets_rad: List[Tuple[float, float, float, float, float, float]] = dataclasses.field(
        default_factory=list)
    reason_max_chars: int = 600          # an infeasible plan's reason (every rejection), shortened
    # regrasp: set-down positions on the pick pad (object xy; the report's locations 0 and 1 and two nearer the
    # robot), each approached at the grasp's yaw, a quarter turn either way and a half turn
    regrasp_targets_xy_m: List[Tuple[float, float]] = dataclasses.field(default_factory=lambda: [
        (0.40, 1.05), (0.25, 1.05), (0.40, 0.98), (0.15, 1.05)])
    regrasp_min_move_m: float = 0.05     # a set-down nearer than this to where the object stands is no move
    regrasp_lift_m: float = 0.05         # the regrasp's lift and set-down height: it only moves along the pad
    regrasp_max_second_plans: int = 2    # second picks planned per task plan, all faces (each a task plan at the
    #                                      configured lift; measured: a failing one costs ~1-3 s)
    # the set-down's approach yaw: the grasp's plus each of these, in turn (the object turns with it)
    regrasp_yaw_offsets_rad: List[float] = dataclasses.field(default_factory=lambda: [
        0.0, 0.5235988, -0.5235988, 1.0471976, -1.0471976, 1.5707963, -1.5707963, 3.1415927])

    def validate(self):
        from .task_plan import STRATEGIES
        s = self.strategies
        if not s or len(set(s)) != len(s) or any(k not in STRATEGIES for k in s):
            raise ValueError(f"task_plan/strategies must be distinct names of {list(STRATEGIES)}, got {s}")
        if self.regrasp_min_move_m < 0 or self.regrasp_max_second_plans < 1 or self.regrasp_lift_m <= 0:
            raise ValueError("task_plan: regrasp_min_move_m must be >= 0, regrasp_max_second_plans >= 1 and "
                             "regrasp_lift_m > 0")
        if any(len(o) != 6 for o in self.lift_start_offsets_rad):
            raise ValueError("task_plan/lift_start_offsets_rad: each offset needs 6 joint values")
        if self.reason_max_chars < 40:
            raise ValueError(f"task_plan/reason_max_chars must be >= 40, got {self.reason_max_chars}")


@dataclasses.dataclass
class SuccessConfig:
    """The experiment's success criterion (issue: upright, xy error <= 0.05 m)."""
    xy_tolerance_m: float = 0.05
    max_tilt_rad: float = 0.175          # 10 deg from vertical counts as upright
    settle_s: float = 0.5                # wait after the release before measuring (as the original)
    max_disturbance_m: float = 0.002     # how far each other object on the pad may move (issue 16)


@dataclasses.dataclass
class IdentifyConfig:
    """Scenes of several objects (issue 16; pipeline.identification): which models identification knows, its
    rovi_vision IdentifyParams overrides, and how an unknown detection becomes a collision object (a vertical
    cylinder about the cloud points above the pad nearest to it, within ``unknown_gather_m``, grown by
    ``unknown_margin_m``)."""
    library: List[str] = dataclasses.field(default_factory=list)     # [] : rovi_vision's graspable models
    params: Dict[str, object] = dataclasses.field(default_factory=dict)
    # rovi_vision DepthPoseParams overrides of identification's per-cluster estimates (not ``vision``'s: the
    # identification benchmark measured rovi_vision's defaults)
    depth: Dict[str, object] = dataclasses.field(default_factory=dict)
    unknown_margin_m: float = 0.02
    unknown_gather_m: float = 0.15
    pad_top_z_m: float = 0.75
    min_height_m: float = 0.005

    def validate(self):
        import math
        for key in ("unknown_margin_m", "unknown_gather_m", "min_height_m"):
            value = getattr(self, key)
            if not (math.isfinite(value) and 0.0 <= value <= 0.5):
                raise ValueError(f"identify.{key} must be in [0, 0.5] m, got {value}")


@dataclasses.dataclass
class PipelineConfig:
    estimator: str = "ransac"
    planner: Dict[str, object] = dataclasses.field(default_factory=dict)   # ur5_planner.PlannerConfig keys
    vision: Dict[str, object] = dataclasses.field(default_factory=dict)    # rovi_vision.DepthPoseParams overrides
    vision_retry: List[Dict[str, object]] = dataclasses.field(default_factory=list)   # overrides of retry k
    grasps: Dict[str, GraspSpec] = dataclasses.field(default_factory=lambda: {"milk": GraspSpec()})
    grasp_synthesis: GraspSynthesisConfig = dataclasses.field(default_factory=GraspSynthesisConfig)
    budget: BudgetConfig = dataclasses.field(default_factory=BudgetConfig)
    motion: MotionConfig = dataclasses.field(default_factory=MotionConfig)
    success: SuccessConfig = dataclasses.field(default_factory=SuccessConfig)
    task_plan: TaskPlanConfig = dataclasses.field(default_factory=TaskPlanConfig)
    place_yaw_tolerance_rad: float = 3.14   # the object's yaw at the place is free (the original's tolerance)
    # issue 16: the pad holds several objects: identify them (ransac: pipeline.identification), pick the one
    # labelled with the target's model and plan around the others; off, the estimator assumes one object (as before)
    several_objects: bool = False
    identify: IdentifyConfig = dataclasses.field(default_factory=IdentifyConfig)

    def validate(self):
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {list(ESTIMATORS)}, got {self.estimator!r}")
        from ros_utils.params import load_config
        self.grasps = {name: spec if isinstance(spec, GraspSpec) else load_config(GraspSpec, spec, f"grasps/{name}")
                       for name, spec in self.grasps.items()}
        if not self.grasps:
            raise ValueError("grasps: need at least one object")

    def grasp(self, model: str) -> GraspSpec:
        """The grasp table's entry for ``model``, else the grasps generated from its shape (a
        ``generated_grasps.SynthesizedGraspSpec``); ValueError naming why neither exists."""
        if model in self.grasps:
            return self.grasps[model]
        from .generated_grasps import synthesized_spec
        spec, why = synthesized_spec(model, self.grasp_synthesis, abs(self.motion.grasp_effort_n))
        if spec is None:
            raise ValueError(f"no grasp for object {model!r}: not in the grasp table (known: {sorted(self.grasps)}) "
                             f"and none generated from its shape: {why}")
        return spec


def package_dir() -> Path:
    """The rovi_system package folder (source tree or ROS package path)."""
    here = Path(__file__).resolve().parents[3]
    if (here / "package.xml").is_file():
        return here
    import rospkg
    return Path(rospkg.RosPack().get_path("rovi_system"))


def default_config_path() -> Path:
    return package_dir() / "config" / "pick_and_place.yaml"


def load_pipeline_config(path=None, overrides: Optional[dict] = None) -> PipelineConfig:
    """config/pick_and_place.yaml (or ``path``), then the keys of ``overrides`` replaced at the top level."""
    config = load_yaml_config(PipelineConfig, path or default_config_path())
    if overrides:
        from ros_utils.params import load_config, to_dict
        merged = to_dict(config)
        merged.update(overrides)
        config = load_config(PipelineConfig, merged, str(path or default_config_path()))
    return config


__all__ = ["ESTIMATORS", "GraspSpec", "GraspSynthesisConfig", "BudgetConfig", "MotionConfig", "SuccessConfig",
           "TaskPlanConfig", "IdentifyConfig", "PipelineConfig",
           "default_config_path", "load_pipeline_config", "package_dir"]
