"""Configuration dataclasses of the simulator, loaded with ``ros_utils.params.load_config`` (unknown keys fail)."""
import math
from dataclasses import dataclass, field
from typing import Optional

import ur5_description
import wsg50
from ros_utils.params import load_config

# The names of the standard controllers (the keys of config/controllers.yaml): the one place that names them.
ARM_CONTROLLER = "ur5_joint_position_controller"
GRIPPER_CONTROLLER = "wsg50_joint_effort_controller"
# The jaws start fully open (wsg50's stroke); the arm at home, robot.yaml's home_q_rad by the URDF's chain order.
GRIPPER_OPEN_Q = {name: wsg50.STROKE_M for name in wsg50.FINGER_JOINT_NAMES}

_PYBULLET_NAMES = {"lateral_friction": "lateralFriction", "spinning_friction": "spinningFriction",
                   "rolling_friction": "rollingFriction", "contact_stiffness": "contactStiffness",
                   "contact_damping": "contactDamping", "restitution": "restitution",
                   "friction_anchor": "frictionAnchor"}


@dataclass
class ContactConfig:
    """Contact parameters of one link or model (pybullet changeDynamics). None leaves pybullet's value.

    pybullet multiplies two bodies' lateral (and spinning/rolling) friction coefficients; stiffness and damping
    turn the contact soft (a spring-damper along the normal) instead of rigid with ERP error correction.
    """
    lateral_friction: Optional[float] = None
    spinning_friction: Optional[float] = None   # [m] torsional friction about the contact normal
    rolling_friction: Optional[float] = None    # [m]
    contact_stiffness: Optional[float] = None   # [N/m]
    contact_damping: Optional[float] = None     # [N·s/m]
    restitution: Optional[float] = None
    friction_anchor: Optional[bool] = None      # pin contact points between steps (less creep under load)

    def validate(self):
        for name in _PYBULLET_NAMES:
            if name == "friction_anchor":
                continue
            v = getattr(self, name)
            if v is not None and v < 0.0:
                raise ValueError(f"{name} must be >= 0, got {v}")
        if (self.contact_stiffness is None) != (self.contact_damping is None):
            raise ValueError("contact_stiffness and contact_damping must be given together")

    def as_pybullet_kwargs(self):
        out = {pb: float(getattr(self, k)) for k, pb in _PYBULLET_NAMES.items() if getattr(self, k) is not None}
        if "frictionAnchor" in out:
            out["frictionAnchor"] = int(out["frictionAnchor"])
        return out


@dataclass
class SimConfig:
    """The simulator: time step, world and robot loading, solver settings and contact parameters.

    ``robot_links`` maps a robot link name to a ContactConfig mapping; ``model_contacts`` maps a model type (e.g.
    "milk") to one. ``config/physics.yaml`` holds the tuned grasp physics and says why.
    """
    time_step_s: float = 0.001
    gravity_mps2: float = 9.80665
    gui: bool = False
    seed: int = 0
    world: str = ""                  # SDF world path; "" = rovi_models' default workcell world
    obstacles: bool = True           # load the world's obstacle_models
    obstacle_models: list = field(default_factory=lambda: ["coffecan1", "mug1", "crate1"])
    objects: bool = False            # spawn the default graspable objects on the pick pad
    robot_name: str = "ur5"
    robot_base_link: str = "link0"   # the link whose pose is the robot model's pose
    # The arm's initial joints, in the URDF's chain order from robot_base_link to robot_tip_link (whatever the
    # joints are called: ur5_description.arm_joint_names); [] = leave the arm at zero
    home_q_rad: list = field(default_factory=lambda: list(ur5_description.HOME_Q_RAD))
    robot_tip_link: str = ur5_description.TCP_LINK
    # by joint name, on top of home_q_rad and the open jaws
    initial_joint_positions: dict = field(default_factory=dict)
    solver_iterations: int = 150
    contact_breaking_threshold_m: float = 0.02   # pairs closer than this keep contact points (pybullet default)
    allow_sleeping: bool = True      # models at rest sleep (no collision/solver cost) until touched; static too
    # Fold the robot's fixed-joint links into their parents (bullet_sim.urdf_merge, exact inertias): 16 -> 8 links
    # in the articulated-body solver. Frames such as tcp stay available through get_link_state; merged links
    # share their carrier's contact material.
    merge_fixed_links: bool = True
    # Camera rendering: "egl" loads pybullet's EGL plugin (OpenGL through Mesa; software llvmpipe on a machine
    # without a GPU, multi-threaded: a 640x480 Kinect frame in ~60 ms instead of ~150 ms) and falls back to
    # "tiny" (pybullet's single-threaded TinyRenderer) when EGL cannot be loaded. Ignored with gui.
    renderer: str = "egl"
    robot_collision_disabled_links: list = field(default_factory=lambda: ["world", "link0"])  # fixed: no contacts
    default_objects: dict = field(default_factory=lambda: {
        "mug": [0.1, 1.05, 0.75], "milk": [0.3, 1.05, 0.75], "bottle": [0.5, 1.05, 0.75],
        "coffecan": [0.7, 1.05, 0.75]})
    robot_links: dict = field(default_factory=dict)
    model_contacts: dict = field(default_factory=dict)

    def validate(self):
        if not 1e-5 <= self.time_step_s <= 0.05:
            raise ValueError(f"time_step_s must be in [1e-5, 0.05] s, got {self.time_step_s}")
        if self.renderer not in ("egl", "tiny"):
            raise ValueError(f"renderer must be 'egl' or 'tiny', got {self.renderer!r}")
        if self.solver_iterations <= 0:
            raise ValueError(f"solver_iterations must be > 0, got {self.solver_iterations}")
        self.robot_links = {k: v if isinstance(v, ContactConfig) else load_config(ContactConfig, v, f"robot_links/{k}")
                            for k, v in self.robot_links.items()}
        self.model_contacts = {k: v if isinstance(v, ContactConfig)
                               else load_config(ContactConfig, v, f"model_contacts/{k}")
                               for k, v in self.model_contacts.items()}
        if self.home_q_rad and not (len(self.home_q_rad) == 6 and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in self.home_q_rad)):
            raise ValueError(f"home_q_rad must be 6 finite numbers (or empty), got {self.home_q_rad!r}")
        for k, v in self.initial_joint_positions.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"initial_joint_positions/{k} must be a finite number, got {v!r}")
        for k, v in self.default_objects.items():
            if not (isinstance(v, (list, tuple)) and len(v) == 3):
                raise ValueError(f"default_objects/{k} must be [x, y, z], got {v!r}")


def merge_config(base, override):
    """``base`` updated by ``override`` key by key (nested mappings merged, anything else replaced), as a launch
    file's second ``<rosparam command="load">`` does. Returns a new dict."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge_config(out[key], value)
        else:
            out[key] = value
    return out


def load_controller_configs(*overrides):
    """config/controllers.yaml merged with the given override files (names in config/ or paths), in order, each
    read by the safe loader (ros_utils.params.load_yaml_file: a missing or unsafe file is a ConfigError)."""
    from pathlib import Path
    from ros_utils.params import load_yaml_file
    from .simulator import config_dir       # here, not at the top: simulator imports this module
    here = config_dir()
    configs = load_yaml_file(here / "controllers.yaml")
    for name in overrides:
        path = Path(name) if Path(name).is_absolute() else here / name
        configs = merge_config(configs, load_yaml_file(path, what="controller override file") or {})
    return configs
