"""The planning scene: the robot's URDF collision model, the workcell objects and the allowed-collision rules.

    scene = PlanningScene.from_world()            # table + obstacles of models/worlds/workcell.world
    scene.add_model("bottle1", "bottle", world_T_obj)
    scene.is_valid(q_rad); scene.contacts(q_rad); scene.check_batch(Q_rad)

Frames: objects are placed in ``world``; the robot base (link0) sits at ``world_T_base``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
import ur5_description
import wsg50
from ros_utils.transforms import check_rigid

from . import _core
from .exceptions import InvalidInputError
from .urdf import RobotDescription, Shape, parse_model_shapes, parse_robot

HOME_Q_RAD = np.array(ur5_description.HOME_Q_RAD, dtype=float)      # robot.yaml, the one source
GRIPPER_LINKS = ("wsg50_base", "wsg50_slider_l", "wsg50_slider_r", "wsg50_finger_l", "wsg50_finger_r",
                 "wsg50_tip_l", "wsg50_tip_r")
FINGER_JOINTS = wsg50.FINGER_JOINT_NAMES                              # wsg50.yaml: joint_r, joint_l
# Models that are not collision objects (sensors) and the robot itself.
NON_COLLISION_MODELS = ("camera", "kinect", "stereo_camera", "projector", "ur5")


@dataclass
class SceneConfig:
    """Planning-scene parameters (YAML keys of config/planner.yaml, section ``scene``)."""
    padding_m: float = 0.005            # robot/attached vs world; self-collision unpadded
    finger_opening_m: float = wsg50.STROKE_M   # each finger joint (0 closed .. the stroke, wsg50.jaw_gap_m)
    never_colliding_samples: int = 0    # > 0: skip link pairs without contact in that many random states
    self_collision_seed: int = 0
    base_support: str = "table"         # object the base (link0) stands on: link0 may touch it
    attach_lift_m: float = 0.005        # attached objects are lifted this much off their support (as the original)

    def validate(self):
        if self.padding_m < 0:
            raise ValueError(f"padding_m must be >= 0, got {self.padding_m}")
        if not 0.0 <= self.finger_opening_m <= wsg50.STROKE_M:
            raise ValueError(f"finger_opening_m must be in [0, {wsg50.STROKE_M:g}], got {self.finger_opening_m}")
        if self.never_colliding_samples < 0:
            raise ValueError("never_colliding_samples must be >= 0")


@dataclass(frozen=True)
class Attachment:
    """How an object is attached: to ``link`` at the arm configuration ``q_rad``, touchable by ``touch_links``."""
    link: str
    touch_links: Tuple[str, ...]
    q_rad: np.ndarray


def _call(function, *args):
    """function(*args) of the C++ core, its ValueError (pybind11's std::invalid_argument) as InvalidInputError."""
    try:
        return function(*args)
    except ValueError as error:
        raise InvalidInputError(str(error)) from error


def _q(q_rad, what: str = "q_rad") -> np.ndarray:
    q = np.asarray(q_rad, dtype=float)
    if q.shape != (6,):
        raise InvalidInputError(f"{what}: expected 6 joint values, got shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise InvalidInputError(f"{what}: contains NaN or inf: {q.tolist()}")
    return q


def _pose(T, what: str) -> np.ndarray:
    try:
        return check_rigid(np.asarray(T, dtype=float), what)
    except ValueError as error:
        raise InvalidInputError(str(error)) from error


def model_type_of(name: str) -> str:
    """The model type of an instance name: 'mug1' -> 'mug' (the original's naming rule)."""
    return re.sub(r"\d+$", "", name)


class PlanningScene:
    """Robot + workcell collision scene. Queries are thread-safe; do not modify it while a plan runs."""

    def __init__(self, urdf_xml: Optional[str] = None, config: Optional[SceneConfig] = None,
                 world_T_base=None):
        if urdf_xml is None:
            import ur5_description  # pylint: disable=import-outside-toplevel
            urdf_xml = ur5_description.URDF_PATH.read_text()
        self.config = config or SceneConfig()
        self.config.validate()
        self.robot: RobotDescription = parse_robot(urdf_xml)
        self.core = _core.CollisionScene(self.robot.kinematic_model(), self.robot.core_shapes())
        self.core.set_world_T_base(self.robot.world_T_base if world_T_base is None
                                   else _pose(world_T_base, "world_T_base"))
        self.core.set_padding(self.config.padding_m)
        self.set_finger_opening(self.config.finger_opening_m)
        self.core.compute_self_collision_rules(HOME_Q_RAD, self.config.never_colliding_samples,
                                               self.config.self_collision_seed, self.robot.q_min_rad,
                                               self.robot.q_max_rad)
        # What the core does not keep but a copy of the scene needs (scene_state.snapshot): each object's model
        # type (None: added as shapes) and each attachment (link, touch links, the q it was attached at).
        self._model_types: Dict[str, Optional[str]] = {}
        self._attachments: Dict[str, Attachment] = {}

    # ---- construction from the workcell ----
    @classmethod
    def from_world(cls, world=None, config: Optional[SceneConfig] = None, urdf_xml: Optional[str] = None,
                   exclude: Sequence[str] = ()) -> "PlanningScene":
        """The table and obstacles of a rovi_models World (default: models/worlds/workcell.world), the robot
        base at the world's robot pose."""
        import rovi_models  # pylint: disable=import-outside-toplevel
        world = world if world is not None else rovi_models.load_world()
        world_T_base = world.robot.world_T_base if world.robot is not None else None
        scene = cls(urdf_xml, config, world_T_base)
        scene.add_models(((m.name, m.type, m.world_T_model) for m in world.models), exclude)
        return scene

    def add_models(self, models: Iterable[Tuple[str, str, np.ndarray]], exclude: Sequence[str] = ()) -> List[str]:
        """Add (name, model_type, world_T_model) entries, e.g. from the simulator's world state; sensors and
        the robot are skipped. Returns the names added."""
        added = []
        for name, model_type, world_T_model in models:
            if name in exclude or model_type in NON_COLLISION_MODELS or name in NON_COLLISION_MODELS:
                continue
            self.add_model(name, model_type, world_T_model)
            added.append(name)
        return added

    def add_model(self, name: str, model_type: str, world_T_obj) -> None:
        """Add a workcell model by its type (models/<type>/model.urdf collision primitives)."""
        import rovi_models  # pylint: disable=import-outside-toplevel
        try:
            urdf_path = rovi_models.model_urdf(model_type)
        except ValueError as error:
            raise InvalidInputError(f"add_model {name!r}: {error}") from error
        self.add_shapes(name, world_T_obj, parse_model_shapes(urdf_path))
        self._model_types[name] = model_type

    def add_shapes(self, name: str, world_T_obj, shapes: Sequence[Shape]) -> None:
        _call(self.core.add_object, name, _pose(world_T_obj, f"add {name!r}: world_T_obj"),
              [s.to_core() for s in shapes])
        self._model_types[name] = None
        if name == self.config.base_support:
            self.core.set_allowed_collision("link0", name, True)

    def add_box(self, name: str, world_T_obj, size_m: Sequence[float]) -> None:
        self.add_shapes(name, world_T_obj, [Shape("box", tuple(float(v) for v in size_m))])

    def add_cylinder(self, name: str, world_T_obj, radius_m: float, length_m: float) -> None:
        self.add_shapes(name, world_T_obj, [Shape("cylinder", (float(radius_m), float(length_m)))])

    def add_sphere(self, name: str, world_T_obj, radius_m: float) -> None:
        self.add_shapes(name, world_T_obj, [Shape("sphere", (float(radius_m),))])

    def move_object(self, name: str, world_T_obj) -> None:
        _call(self.core.move_object, name, _pose(world_T_obj, f"move {name!r}: world_T_obj"))

    def remove_object(self, name: str) -> None:
        _call(self.core.remove_object, name)
        self._model_types.pop(name, None)
        self._attachments.pop(name, None)

    def object_names(self) -> List[str]:
        return list(self.core.object_names())

    def object_pose(self, name: str, q_rad=None) -> np.ndarray:
        """world_T_obj (attached objects: at configuration q_rad)."""
        q = _q(HOME_Q_RAD if q_rad is None else q_rad)
        return np.asarray(_call(self.core.object_pose, name, q))

    # ---- grasping ----
    def attach(self, name: str, q_rad, link: str = "tcp", touch_links: Sequence[str] = GRIPPER_LINKS,
               lift_m: Optional[float] = None) -> None:
        """Attach a world object to ``link`` at configuration q_rad: it then moves with the TCP and may touch
        the gripper. It is first lifted by ``lift_m`` (config attach_lift_m) so it no longer rests on its support."""
        q = _q(q_rad)
        lift = self.config.attach_lift_m if lift_m is None else float(lift_m)
        if lift:
            pose = self.object_pose(name)
            pose[2, 3] += lift
            self.move_object(name, pose)
        _call(self.core.attach_object, name, link, q, list(touch_links))
        self._attachments[name] = Attachment(link, tuple(touch_links), q.copy())

    def detach(self, name: str, q_rad) -> np.ndarray:
        """Release an attached object at its pose for q_rad; returns that world_T_obj."""
        q = _q(q_rad)
        _call(self.core.detach_object, name, q)
        self._attachments.pop(name, None)
        return self.object_pose(name)

    def attached_objects(self) -> List[str]:
        return list(self.core.attached_object_names())

    def model_type(self, name: str) -> Optional[str]:
        """The model type an object was added with (add_model), None for one added as shapes."""
        if name not in self._model_types:
            raise InvalidInputError(f"model_type: unknown object {name!r}; objects: {self.object_names()}")
        return self._model_types[name]

    def attachment(self, name: str) -> Attachment:
        """How the attached object ``name`` was attached (link, touch links, q)."""
        if name not in self._attachments:
            raise InvalidInputError(f"attachment: {name!r} is not attached; attached: {self.attached_objects()}")
        return self._attachments[name]

    def allow_collision(self, first: str, second: str, allowed: bool = True) -> None:
        _call(self.core.set_allowed_collision, first, second, bool(allowed))

    def allowed_pairs(self) -> List[Tuple[str, str, str]]:
        return [(p.first, p.second, p.reason) for p in self.core.allowed_pairs()]

    # ---- robot state ----
    def set_finger_opening(self, opening_m: float) -> None:
        """Both finger joints (wsg50.FINGER_JOINT_NAMES) at opening_m (0 closed .. wsg50.STROKE_M open)."""
        for joint in FINGER_JOINTS:
            if joint in self.robot.passive_joints:
                _call(self.core.set_passive_joint, joint, float(opening_m))

    @property
    def finger_opening_m(self) -> float:
        """The finger joints' opening [m] (the config's when the URDF has no finger joints)."""
        for joint in FINGER_JOINTS:
            if joint in self.robot.passive_joints:
                return float(self.core.passive_joint(joint))
        return float(self.config.finger_opening_m)

    @property
    def padding_m(self) -> float:
        return float(self.core.padding())

    def set_padding(self, padding_m: float) -> None:
        """Robot (and attached objects) vs world padding [m]; self-collision stays unpadded."""
        _call(self.core.set_padding, float(padding_m))

    @property
    def world_T_base(self) -> np.ndarray:
        return np.asarray(self.core.world_T_base())

    @world_T_base.setter
    def world_T_base(self, T) -> None:
        self.core.set_world_T_base(_pose(T, "world_T_base"))

    @property
    def version(self) -> int:
        return self.core.version()

    # ---- queries ----
    def is_valid(self, q_rad) -> bool:
        """True when q_rad is collision-free (raises InvalidInputError on a malformed q)."""
        return bool(self.core.is_valid(_q(q_rad)))

    def check_batch(self, q_rad, num_threads: int = 1) -> np.ndarray:
        """Validity (bool array) of each row of an (N, 6) array; rows with NaN are invalid."""
        Q = np.asarray(q_rad, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != 6:
            raise InvalidInputError(f"check_batch: expected an (N, 6) array, got shape {Q.shape}")
        return np.asarray(self.core.is_valid_batch(np.ascontiguousarray(Q), int(num_threads)), dtype=bool)

    def contacts(self, q_rad, first_only: bool = False) -> List[Tuple[str, str, float]]:
        """Colliding (owner, owner, distance_m) pairs at q_rad."""
        return [(c.first, c.second, c.distance_m) for c in self.core.contacts(_q(q_rad), bool(first_only))]

    def link_poses(self, q_rad) -> dict:
        """world_T_link of every link."""
        poses = self.core.link_poses(_q(q_rad))
        return {name: np.asarray(T) for name, T in zip(self.robot.link_names, poses)}

