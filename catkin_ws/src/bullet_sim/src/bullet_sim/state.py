"""Switchable contact settings and in-memory state snapshots of the Simulator (a mixin of
:class:`bullet_sim.Simulator`).

Friction anchors: with an anchor Bullet keeps a manifold point, normal included, while its friction impulse lies
inside the Coulomb cone; the grasp needs that, a release does not (see config/physics.yaml), so a caller may switch
them off for a while and restore the configured settings afterwards.
"""
import pybullet

from .exceptions import BulletSimError, ModelError


class ContactAndState:
    """Needs ``self._client``, ``self.config``, ``self._model``, ``self.robot``, ``self.hardware``,
    ``self.controller_manager``, ``self._anchors_changed`` and ``self._saved_states``."""

    # --- friction anchors ---------------------------------------------------------------------------------------
    def _link_indices(self, m, links):
        if links is None:
            return sorted(m.link_of_index)
        out = []
        for link in links:
            if link not in m.frames:
                raise ModelError(f"model '{m.name}' has no link '{link}' (links: {sorted(m.frames)})")
            out.append(m.frames[link][0])
        return sorted(set(out))

    def _configured_anchor(self, m, index):
        """The friction anchor the config gives a simulated link (pybullet's default, off, where it says nothing)."""
        if m is self.robot:
            for link, contact in self.config.robot_links.items():
                if m.frames[link][0] == index and contact.friction_anchor is not None:
                    return bool(contact.friction_anchor)
            return False
        contact = self.config.model_contacts.get(m.type)
        return bool(contact.friction_anchor) if contact is not None and contact.friction_anchor is not None else False

    def set_friction_anchors(self, model, enabled, links=None):
        """Switch the friction anchors of a model's links (URDF names; None: every link) on or off until
        :meth:`restore_contact_settings`."""
        m = self._model(model)
        indices = self._link_indices(m, links)
        for index in indices:
            pybullet.changeDynamics(m.body, index, frictionAnchor=int(bool(enabled)), physicsClientId=self._client)
        self._anchors_changed.setdefault(model, {}).update({index: bool(enabled) for index in indices})

    def friction_anchor_overrides(self, model):
        """``{link name: enabled}`` of the links switched by :meth:`set_friction_anchors` and not yet restored."""
        m = self._model(model)
        return {m.link_of_index[index]: on for index, on in sorted(self._anchors_changed.get(model, {}).items())}

    def restore_contact_settings(self, model):
        """Put the links switched by :meth:`set_friction_anchors` back to their configured (~physics) settings."""
        m = self._model(model)
        for index in sorted(self._anchors_changed.pop(model, {})):
            pybullet.changeDynamics(m.body, index, frictionAnchor=int(self._configured_anchor(m, index)),
                                    physicsClientId=self._client)

    # --- snapshots ----------------------------------------------------------------------------------------------
    def save_state(self):
        """Snapshot the physics state (poses, velocities, joint states, contacts) in memory; returns its id."""
        state_id = pybullet.saveState(physicsClientId=self._client)
        hw = self.hardware
        self._saved_states[state_id] = None if hw is None else (hw.command.copy(), hw.effort.copy())
        return state_id

    def restore_state(self, state_id, restart_clock=False):
        """Return to a snapshot of :meth:`save_state`. The models must be those of the snapshot. Sim time keeps
        running (as in reset_world), or with ``restart_clock`` starts again at 0 (an in-process user without /clock
        listeners: what follows then sees the same float times whatever ran before); the running controllers are
        restarted, so they hold the restored joints."""
        if state_id not in self._saved_states:
            raise BulletSimError(f"restore_state: no saved state {state_id!r} (saved: {sorted(self._saved_states)})")
        try:
            pybullet.restoreState(stateId=state_id, physicsClientId=self._client)
        except pybullet.error as e:
            raise BulletSimError(f"restore_state {state_id}: {e} (were models added or removed since?)") from e
        saved = self._saved_states[state_id]
        if restart_clock:
            self._steps = 0
        if self.hardware is not None:
            self.hardware.read()
            self.controller_manager.restart_all(self.time_s)
            self.hardware.command[:], self.hardware.effort[:] = saved

    def remove_state(self, state_id):
        """Free a snapshot of :meth:`save_state`."""
        if state_id not in self._saved_states:
            raise BulletSimError(f"remove_state: no saved state {state_id!r}")
        del self._saved_states[state_id]
        pybullet.removeState(state_id, physicsClientId=self._client)
