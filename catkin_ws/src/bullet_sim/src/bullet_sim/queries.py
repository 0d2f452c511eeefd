"""Geometric queries of the Simulator: contacts per model pair, closest points, AABBs and kinematic joint setting.

A mixin of :class:`bullet_sim.Simulator`; callers outside bullet_sim ask these instead of calling pybullet. Links are
named by their URDF link name; with ``merge_fixed_links`` a point on a merged link is reported on the simulated link
that carries it (e.g. a finger pad on the finger).
"""
from dataclasses import dataclass

import numpy as np
import pybullet

from .exceptions import BulletSimError, ControllerError, ModelError


@dataclass(frozen=True, eq=False)
class ContactPoint:
    """A point of a pybullet contact manifold (or closest-point query) between two models.

    ``distance_m`` is signed (< 0: penetration), ``normal_force_n`` the normal force of the last step (0 for a
    closest-point query), ``position_world`` (3,) the point on model_a's surface in the world frame [m].
    """
    model_a: str
    link_a: str
    model_b: str
    link_b: str
    distance_m: float
    normal_force_n: float
    position_world: np.ndarray


@dataclass(frozen=True, eq=False)
class TimedContact(ContactPoint):
    """A ContactPoint seen at sim time ``t_s`` [s] (what TrajectoryRunner records)."""
    t_s: float = 0.0


class Queries:
    """The query half of the Simulator: needs ``self._client``, ``self._model``, ``self._model_by_body`` and
    ``self.hardware``."""

    def _point(self, p, body_a):
        """A ContactPoint from a pybullet point tuple, with side A on ``body_a`` (pybullet may report either order)."""
        swap = p[1] != body_a
        body_a, link_a, body_b, link_b = (p[2], p[4], p[1], p[3]) if swap else (p[1], p[3], p[2], p[4])
        model_a, model_b = self._model_by_body.get(body_a), self._model_by_body.get(body_b)
        name_a = self._models[model_a].link_of_index.get(link_a, str(link_a)) if model_a else str(link_a)
        name_b = self._models[model_b].link_of_index.get(link_b, str(link_b)) if model_b else str(link_b)
        return ContactPoint(model_a or f"body{body_a}", name_a, model_b or f"body{body_b}", name_b, float(p[8]),
                            float(p[9]), np.asarray(p[6] if swap else p[5], dtype=float))

    def contacts(self, model_a, model_b=None):
        """Touching or penetrating points (distance <= 0) of the last step between ``model_a`` and ``model_b``
        (None: any other model), side A on model_a. The robot's base link on the table is reported like any other."""
        a = self._model(model_a).body
        if model_b is None:
            points = pybullet.getContactPoints(bodyA=a, physicsClientId=self._client)
        else:
            points = pybullet.getContactPoints(bodyA=a, bodyB=self._model(model_b).body, physicsClientId=self._client)
        return [self._point(p, a) for p in points if p[8] <= 0.0]

    def closest_points(self, model_a, model_b, max_distance_m):
        """Closest points between two models at their current poses, those within ``max_distance_m`` [m] (signed
        distances; no physics step needed), side A on model_a."""
        d = float(max_distance_m)
        if not np.isfinite(d) or d < 0.0:
            raise ValueError(f"closest_points: max_distance_m must be finite and >= 0, got {max_distance_m!r}")
        a, b = self._model(model_a).body, self._model(model_b).body
        return [self._point(p, a) for p in pybullet.getClosestPoints(a, b, d, physicsClientId=self._client)]

    def aabb(self, model):
        """World-frame axis-aligned bounding box ``(lo (3,), hi (3,))`` [m] of a model's collision shapes as pybullet
        sees them (its small collision margin included), over all its links."""
        m = self._model(model)
        boxes = [pybullet.getAABB(m.body, link, physicsClientId=self._client) for link in sorted(m.link_of_index)]
        lo = np.min([b[0] for b in boxes], axis=0)
        hi = np.max([b[1] for b in boxes], axis=0)
        return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)

    def root_link(self, model):
        """The name of a model's root (pybullet base) link, e.g. to skip the robot's base standing on the table."""
        return self._model(model).link_of_index[-1]

    def set_joint_positions(self, positions_rad):
        """Set robot joints kinematically (``{joint name: position [rad or m]}``) with zero velocity; the commands are
        cleared. Physics is not stepped (for sweeps of closest_points over a path)."""
        if self.hardware is None:
            raise BulletSimError("set_joint_positions: the simulator has no robot")
        try:
            self.hardware.reset(positions_rad)
        except (ControllerError, TypeError, ValueError) as e:
            raise ModelError(f"set_joint_positions: {e}") from e
