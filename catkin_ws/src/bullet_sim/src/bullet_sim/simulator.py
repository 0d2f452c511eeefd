"""The Simulator: one pybullet client with the workcell world, the robot, its hardware interface and controllers.

No ROS here. Only the owner of a Simulator steps it (the ROS node does so from its physics thread); pybullet is not
thread-safe, so every call on one Simulator must come from one thread.

Model frames: a model's pose is its URDF root-link frame (for the robot: ``robot_base_link``, i.e. link0). pybullet
keeps a body's base in its centre-of-mass frame; the conversion is done here, so callers never see it.
"""
import numpy as np
import pybullet

from ros_utils import transforms as tf
from ros_utils.params import load_config

from .config import SimConfig
from rovi_control.controller_manager import ControllerManager
from .exceptions import BulletSimError, ModelError
from .loading import ModelLoading, fixed_frames, resolve_package_uris  # noqa: F401 (re-exported)
from .queries import Queries
from .sensors.render import c_output_silenced, forget_client, load_egl_renderer  # noqa: F401 (re-exported)
from .state import ContactAndState


def _twist_of_point(v_com, w, com_p_point_world):
    return np.concatenate([np.asarray(v_com) + np.cross(w, com_p_point_world), w])


class Simulator(ModelLoading, Queries, ContactAndState):
    """The workcell in pybullet, stepped at a fixed time step with in-loop controllers.

    Args:
        config: SimConfig (or a dict for SimConfig.from_dict).
        robot_description: the robot's URDF as a string (e.g. ``ur5_description.urdf_xml()``); None for no robot.
        controllers: ``{name: namespace dict with 'type'}``; all are loaded and started.
        world: a ``rovi_models.World`` to use instead of loading ``config.world`` (None: load it; False: empty).
    """

    def __init__(self, config=None, robot_description=None, controllers=None, world=None):
        self.config = config if isinstance(config, SimConfig) else load_config(SimConfig, config, "bullet_sim")
        cfg = self.config
        self._client = pybullet.connect(pybullet.GUI if cfg.gui else pybullet.DIRECT)
        if self._client < 0:
            raise BulletSimError("cannot connect to pybullet (GUI requested without a display?)")
        c = self._client
        pybullet.resetSimulation(physicsClientId=c)
        # before any model is loaded: the EGL plugin only draws visual shapes created after it
        self.renderer = "gui" if cfg.gui else (load_egl_renderer(c) if cfg.renderer == "egl" else "tiny")
        pybullet.setPhysicsEngineParameter(fixedTimeStep=cfg.time_step_s, numSolverIterations=cfg.solver_iterations,
                                           numSubSteps=0, deterministicOverlappingPairs=1,
                                           contactBreakingThreshold=cfg.contact_breaking_threshold_m, physicsClientId=c)
        pybullet.setGravity(0.0, 0.0, -cfg.gravity_mps2, physicsClientId=c)
        if cfg.gui:
            pybullet.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 0, physicsClientId=c)
        self.dt_s = cfg.time_step_s
        self._steps = 0
        self._models = {}
        self._model_by_body = {}         # pybullet body id -> model name
        self._anchors_changed = {}       # model name -> {link index: anchor on} switched by set_friction_anchors
        self._saved_states = {}          # pybullet state id -> the hardware's command/effort arrays then
        self.robot = None
        self.hardware = None
        self.controller_manager = None
        self._world = None
        if world is None:
            import rovi_models
            world = rovi_models.load_world(cfg.world or None)
        if world:
            self._world = world
            self._load_world(world)
        if robot_description is not None:
            self._load_robot(robot_description)
            self.controller_manager = ControllerManager(self.hardware)
            self.controller_manager.load_all(controllers or {})
            self.controller_manager.start(self.controller_manager.names, self.time_s)
        elif controllers:
            raise BulletSimError("controllers need a robot (robot_description is None)")

    # --- time -------------------------------------------------------------------------------------------------
    @property
    def time_s(self):
        """Sim time [s] (step count × time step, so it never drifts)."""
        return self._steps * self.dt_s

    @property
    def step_count(self):
        return self._steps

    @property
    def client_id(self):
        return self._client

    def step(self, n=1):
        """Advance ``n`` physics steps; each updates the controllers, writes the efforts, steps the physics and
        reads the joints (so the hardware state is always that of the current time, and is read once per step)."""
        c, dt = self._client, self.dt_s
        hw, cm = self.hardware, self.controller_manager
        step_simulation = pybullet.stepSimulation
        if hw is None:
            for _ in range(int(n)):
                step_simulation(physicsClientId=c)
                self._steps += 1
            return
        for _ in range(int(n)):
            cm.update(self._steps * dt, dt)
            hw.write()
            step_simulation(physicsClientId=c)
            self._steps += 1
            hw.read()

    # --- models -----------------------------------------------------------------------------------------------
    def _model(self, name):
        try:
            return self._models[name]
        except (KeyError, TypeError):
            raise ModelError(f"no model named '{name}' (models: {sorted(self._models)})") from None

    def model_names(self):
        return list(self._models)

    def model_type(self, name):
        return self._model(name).type

    def delete_model(self, name):
        m = self._model(name)
        if m is self.robot:
            raise ModelError(f"the robot '{name}' cannot be deleted")
        pybullet.removeBody(m.body, physicsClientId=self._client)
        del self._models[name]
        del self._model_by_body[m.body]
        self._anchors_changed.pop(name, None)

    def get_model_state(self, name):
        """Return ``(world_T_model (4,4), twist (6,))``: the model frame's pose and its [v, ω] in the world frame."""
        m = self._model(name)
        c = self._client
        if m is self.robot:
            return self.get_link_state(name, self.config.robot_base_link)
        pos, quat = pybullet.getBasePositionAndOrientation(m.body, physicsClientId=c)
        world_T_model = tf.make_transform(pos, quat_xyzw=quat) @ m.com_T_model
        v, w = pybullet.getBaseVelocity(m.body, physicsClientId=c)
        return world_T_model, _twist_of_point(v, w, world_T_model[:3, 3] - np.asarray(pos))

    def set_model_state(self, name, world_T_model, twist=None):
        """Teleport a model to ``world_T_model`` with ``twist`` = [v, ω] of its frame (default zero)."""
        m = self._model(name)
        if m is self.robot:
            raise ModelError(f"the robot '{name}' is fixed by robot_description; its pose cannot be set")
        T = tf.check_rigid(world_T_model, f"pose of '{name}'")
        tw = np.zeros(6) if twist is None else np.asarray(twist, dtype=float).reshape(-1)
        if tw.shape != (6,) or not np.all(np.isfinite(tw)):
            raise ValueError(f"twist of '{name}': expected 6 finite numbers, got {tw.tolist()}")
        world_T_com = T @ tf.invert(m.com_T_model)
        pos, quat = tf.to_xyz_quat(world_T_com)
        c = self._client
        pybullet.resetBasePositionAndOrientation(m.body, pos, quat, physicsClientId=c)
        v_com = tw[:3] + np.cross(tw[3:], world_T_com[:3, 3] - T[:3, 3])
        pybullet.resetBaseVelocity(m.body, v_com.tolist(), tw[3:].tolist(), physicsClientId=c)

    def get_link_state(self, model_name, link_name):
        """Return ``(world_T_link (4,4), twist (6,))`` of a link's URDF frame (merged links included)."""
        m = self._model(model_name)
        if link_name not in m.frames:
            raise ModelError(f"model '{model_name}' has no link '{link_name}' (links: {sorted(m.frames)})")
        idx, carrier_T_link = m.frames[link_name]
        if idx == -1 and m is not self.robot:
            world_T_model, twist = self.get_model_state(model_name)
            if link_name in m.links:
                return world_T_model, twist
            return self._frame_state(world_T_model, twist, carrier_T_link)
        if idx == -1:      # the robot's fixed root link
            pos, quat = pybullet.getBasePositionAndOrientation(m.body, physicsClientId=self._client)
            return tf.make_transform(pos, quat_xyzw=quat) @ m.com_T_model @ carrier_T_link, np.zeros(6)
        s = pybullet.getLinkState(m.body, idx, computeLinkVelocity=1, computeForwardKinematics=1,
                                  physicsClientId=self._client)
        world_T_carrier = tf.make_transform(s[4], quat_xyzw=s[5])
        world_T_link = world_T_carrier @ carrier_T_link
        return world_T_link, _twist_of_point(s[6], s[7], world_T_link[:3, 3] - np.asarray(s[0]))

    def set_link_state(self, model_name, link_name, world_T_link, twist=None):
        """Teleport a model by its root link (or a link merged into it): the link's frame goes to
        ``world_T_link`` with ``twist`` = [v, ω] of that frame (default zero). pybullet cannot place any other link
        of an articulated model on its own (Gazebo breaks the joints for a moment), so that is a ModelError."""
        m = self._model(model_name)
        if link_name not in m.frames:
            raise ModelError(f"model '{model_name}' has no link '{link_name}' (links: {sorted(m.frames)})")
        idx, model_T_link = m.frames[link_name]
        if idx != -1:
            raise ModelError(f"'{model_name}::{link_name}' is not the model's root link: only a model's root link "
                             f"can be set (set the model state, or the joints, instead)")
        T = tf.check_rigid(world_T_link, f"pose of '{model_name}::{link_name}'")
        tw = np.zeros(6) if twist is None else np.asarray(twist, dtype=float).reshape(-1)
        if tw.shape != (6,) or not np.all(np.isfinite(tw)):
            raise ValueError(f"twist of '{model_name}::{link_name}': expected 6 finite numbers, got {tw.tolist()}")
        world_T_model = T @ tf.invert(model_T_link)
        v_model = tw[:3] + np.cross(tw[3:], world_T_model[:3, 3] - T[:3, 3])    # the same rigid motion
        self.set_model_state(model_name, world_T_model, np.concatenate([v_model, tw[3:]]))

    def link_properties(self, model_name, link_name):
        """``(mass_kg, link_T_inertial (4,4), principal_inertia_kgm2 (3,))`` of a simulated link: the inertial
        frame (centre of mass, principal axes) in the link frame, as Gazebo's GetLinkProperties gives them. A link
        merged into its parent by a fixed joint has no inertia of its own (ModelError naming the carrier)."""
        m = self._model(model_name)
        if link_name not in m.links:
            if link_name in m.frames:
                carrier = m.link_of_index.get(m.frames[link_name][0], "the root link")
                raise ModelError(f"'{model_name}::{link_name}' is merged into '{carrier}' by a fixed joint; "
                                 f"ask for '{model_name}::{carrier}'")
            raise ModelError(f"model '{model_name}' has no link '{link_name}' (links: {sorted(m.frames)})")
        dyn = pybullet.getDynamicsInfo(m.body, m.links[link_name], physicsClientId=self._client)
        return float(dyn[0]), tf.make_transform(dyn[3], quat_xyzw=dyn[4]), np.array(dyn[2], dtype=float)

    def link_states(self):
        """Return ``(names 'model::link', world_T_links (N,4,4), twists (N,6))`` of every simulated link of every
        model (links merged by fixed joints are part of their carriers, as in Gazebo)."""
        names, Ts, tws = [], [], []
        for m in self._models.values():
            for link in m.links:
                T, tw = self.get_link_state(m.name, link)
                names.append(f"{m.name}::{link}")
                Ts.append(T)
                tws.append(tw)
        return names, np.array(Ts).reshape(-1, 4, 4), np.array(tws).reshape(-1, 6)

    @staticmethod
    def _frame_state(world_T_model, twist, model_T_link):
        world_T_link = world_T_model @ model_T_link
        return world_T_link, _twist_of_point(twist[:3], twist[3:], world_T_link[:3, 3] - world_T_model[:3, 3])

    def model_states(self):
        """Return ``(names, world_T_models (N,4,4), twists (N,6))`` of every model."""
        names = list(self._models)
        Ts = np.empty((len(names), 4, 4))
        tws = np.empty((len(names), 6))
        for i, n in enumerate(names):
            Ts[i], tws[i] = self.get_model_state(n)
        return names, Ts, tws

    def link_names(self, model_name):
        """Every URDF link of a model, the ones merged into their parents included."""
        return list(self._model(model_name).frames)

    def body_id(self, model_name):
        """The pybullet body id of a model (for sensors that render the scene in this client)."""
        return self._model(model_name).body

    def reset_world(self):
        """Put every model back at its spawn pose at rest, the robot at its initial joints, and restart controllers.

        Sim time keeps running (it must stay monotonic for ROS nodes on /clock), as in Gazebo's reset_world.
        """
        for m in self._models.values():
            if m is not self.robot:
                self.set_model_state(m.name, m.initial_world_T_model)
        if self.hardware is not None:
            self.hardware.reset(self._initial_q())
            self.controller_manager.restart_all(self.time_s)

    # --- controllers ------------------------------------------------------------------------------------------
    def controller(self, name):
        if self.controller_manager is None:
            raise BulletSimError("no robot, so no controllers")
        return self.controller_manager.get(name)

    def close(self):
        if self._client is not None and self._client >= 0:
            if self.renderer == "egl":
                with c_output_silenced():      # the plugin says goodbye on stdout
                    pybullet.disconnect(physicsClientId=self._client)
            else:
                pybullet.disconnect(physicsClientId=self._client)
            forget_client(self._client)
        self._client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def config_dir():
    """bullet_sim's config/ folder (source or install space)."""
    from pathlib import Path
    here = Path(__file__).resolve().parents[2] / "config"
    if (here / "controllers.yaml").is_file():
        return here
    import rospkg
    return Path(rospkg.RosPack().get_path("bullet_sim")) / "config"


def load_workcell(physics=None, controllers=None, robot_description=None, world=None):
    """The standard workcell Simulator: config/physics.yaml (updated by ``physics``), config/controllers.yaml (or
    ``controllers``), the UR5 + WSG50 from ``ur5_description.urdf_xml()`` (or ``robot_description``), and the
    default world (or ``world``, see Simulator)."""
    from ros_utils.params import load_yaml_file
    data = load_yaml_file(config_dir() / "physics.yaml") or {}
    data.update(physics or {})
    if controllers is None:
        controllers = load_yaml_file(config_dir() / "controllers.yaml")
    if robot_description is None:
        import ur5_description
        robot_description = ur5_description.urdf_xml()
    return Simulator(data, robot_description, controllers, world=world)
