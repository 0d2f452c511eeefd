"""A planning scene as plain data, to copy it into another process (the planner node).

    state = snapshot(scene)        # the objects, attachments, allowed collisions, fingers, padding, base pose
    apply(other_scene, state)      # other_scene now answers every validity query as scene does

Not carried: the robot model and the self-collision rules that ``SceneConfig`` derives from it; both sides build them
from the same URDF and config. No ROS here: ``ros_adapter`` converts a ``SceneState`` to and from
rovi_msgs/SetPlanningScene.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import wsg50

from .exceptions import InvalidInputError
from .scene import Attachment, PlanningScene, _pose, _q

# Allowed-collision reasons that follow from the robot model or from an attachment, so never copied.
IMPLIED_REASONS = ("adjacent", "same_rigid_body", "touch_link")


@dataclass(frozen=True)
class SceneObjectState:
    """One object: its model type and world pose (an attached one: at ``attachment.q_rad``)."""
    name: str
    model_type: str
    world_T_obj: np.ndarray
    attachment: Optional[Attachment] = None


@dataclass(frozen=True)
class SceneState:
    objects: Tuple[SceneObjectState, ...]
    allowed_pairs: Tuple[Tuple[str, str], ...]   # (first, second), first < second; the rules not implied
    finger_opening_m: float
    padding_m: float
    world_T_base: np.ndarray
    version: int = 0                             # the source scene's PlanningScene.version
    scene_id: str = ""                           # which scene this is a copy of (set by whoever sends it)


def _key(first: str, second: str) -> Tuple[str, str]:
    return (first, second) if first < second else (second, first)


def _copied_pairs(scene: PlanningScene) -> set:
    return {_key(a, b) for a, b, reason in scene.allowed_pairs() if reason not in IMPLIED_REASONS}


def snapshot(scene: PlanningScene) -> SceneState:
    """The state of ``scene`` that ``apply`` reproduces. Objects added as shapes (not by model type) cannot be
    copied: InvalidInputError names them."""
    attached = set(scene.attached_objects())
    objects = []
    for name in scene.object_names():
        model_type = scene.model_type(name)
        if model_type is None:
            raise InvalidInputError(f"snapshot: object {name!r} was added as shapes; only objects added by model "
                                    "type (PlanningScene.add_model) can be copied to another scene")
        attachment = scene.attachment(name) if name in attached else None
        pose = scene.object_pose(name, attachment.q_rad if attachment else None)
        objects.append(SceneObjectState(name, model_type, pose, attachment))
    return SceneState(tuple(objects), tuple(sorted(_copied_pairs(scene))), scene.finger_opening_m, scene.padding_m,
                      scene.world_T_base, int(scene.version))


def validate(scene: PlanningScene, state: SceneState) -> None:
    """InvalidInputError naming the first thing in ``state`` that ``scene`` cannot take (before any change)."""
    import rovi_models  # pylint: disable=import-outside-toplevel

    names = [o.name for o in state.objects]
    if len(set(names)) != len(names):
        raise InvalidInputError(f"scene state: duplicate object names in {names}")
    links = set(scene.robot.link_names)
    for o in state.objects:
        if not o.name or o.name in links:
            raise InvalidInputError(f"scene state: object name {o.name!r} is empty or a robot link")
        try:
            rovi_models.model_urdf(o.model_type)
        except ValueError as error:
            raise InvalidInputError(f"scene state: object {o.name!r}: {error}") from error
        _pose(o.world_T_obj, f"scene state: object {o.name!r} world_T_obj")
        if o.attachment is not None:
            _q(o.attachment.q_rad, f"scene state: object {o.name!r} attach q_rad")
            unknown = sorted({o.attachment.link, *o.attachment.touch_links} - links)
            if unknown:
                raise InvalidInputError(f"scene state: object {o.name!r} attached to unknown links {unknown}")
    owners = links | set(names)
    for first, second in state.allowed_pairs:
        if first not in owners or second not in owners or first == second:
            raise InvalidInputError(f"scene state: allowed pair ({first!r}, {second!r}) names no robot link or "
                                    "object of the scene, or one owner twice")
    if not 0.0 <= state.finger_opening_m <= wsg50.STROKE_M:
        raise InvalidInputError(f"scene state: finger_opening_m must be in [0, {wsg50.STROKE_M:g}], got "
                                f"{state.finger_opening_m}")
    if not (np.isfinite(state.padding_m) and state.padding_m >= 0):
        raise InvalidInputError(f"scene state: padding_m must be finite and >= 0, got {state.padding_m}")
    _pose(state.world_T_base, "scene state: world_T_base")


def apply(scene: PlanningScene, state: SceneState) -> None:
    """Make ``scene`` equal to ``state``: objects not in it are removed, free objects of the same model type are
    moved, the rest re-added, then the allowed pairs set exactly and the attachments made (without a lift: the
    poses are the attached ones). Validates first, so a bad state changes nothing."""
    validate(scene, state)
    scene.world_T_base = state.world_T_base
    scene.set_padding(state.padding_m)
    scene.set_finger_opening(state.finger_opening_m)
    wanted = {o.name: o for o in state.objects}
    current = set(scene.object_names())
    attached = set(scene.attached_objects())
    for name in sorted(current):
        o = wanted.get(name)
        if o is None or name in attached or o.attachment is not None or scene.model_type(name) != o.model_type:
            scene.remove_object(name)
        elif not np.array_equal(scene.object_pose(name), o.world_T_obj):
            scene.move_object(name, o.world_T_obj)
    for o in state.objects:
        if o.name not in scene.object_names():
            scene.add_model(o.name, o.model_type, o.world_T_obj)
    have, want = _copied_pairs(scene), set(state.allowed_pairs)
    for pair in sorted(have - want):
        scene.allow_collision(*pair, allowed=False)
    for pair in sorted(want - have):
        scene.allow_collision(*pair, allowed=True)
    for o in state.objects:
        if o.attachment is not None:
            scene.attach(o.name, o.attachment.q_rad, o.attachment.link, o.attachment.touch_links, lift_m=0.0)
