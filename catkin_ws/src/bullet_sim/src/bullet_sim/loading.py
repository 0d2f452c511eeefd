"""Loading the workcell into a Simulator's pybullet client: the world's models, the robot from its URDF, the
per-link contact settings from the config, and models spawned by type or from a URDF text (``bullet_sim.model_xml``
reads a SpawnModel request's). A mixin of :class:`bullet_sim.Simulator` (no public API of its own)."""
import os
import re
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np
import pybullet
import ur5_description

from ros_utils import transforms as tf

from .config import GRIPPER_OPEN_Q
from .exceptions import BulletSimError, ModelError
from .pybullet_hardware import RobotHardware
from .urdf_merge import carriers_of, merge_fixed_links

_NAME_RE = re.compile(r"[A-Za-z0-9_]{1,64}")       # a model's name (fullmatch): also a file-name-safe label


@dataclass
class _Model:
    name: str
    type: str
    body: int
    static: bool
    initial_world_T_model: np.ndarray
    com_T_model: np.ndarray          # inverse of the base inertial frame (model frame in the COM frame)
    links: dict                      # link name -> pybullet link index (-1 = base), the bodies pybullet simulates
    # every URDF link name -> (pybullet link index carrying it, carrier_T_link): a link merged into its parent by
    # URDF_MERGE_FIXED_LINKS is a fixed frame on that carrier
    frames: dict = field(default_factory=dict)
    link_of_index: dict = field(default_factory=dict)   # pybullet link index -> its (carrier) link name


def resolve_package_uris(urdf_xml, where="robot_description"):
    """Replace ``package://<pkg>/`` URIs with absolute paths (pybullet cannot resolve them)."""
    import rospkg                    # lazy: only robot descriptions with package URIs need it
    rospack = rospkg.RosPack()
    cache = {}

    def repl(m):
        pkg = m.group(1)
        if pkg not in cache:
            try:
                cache[pkg] = rospack.get_path(pkg)
            except rospkg.ResourceNotFound as e:
                raise BulletSimError(f"{where} refers to unknown package '{pkg}'") from e
        return cache[pkg] + "/"
    return re.sub(r"package://([^/]+)/", repl, urdf_xml)


def fixed_frames(urdf_xml, carriers):
    """Map every link of a URDF to ``(carrier index, carrier_T_link)``, where the carrier is the nearest link at or
    above it that pybullet kept (``carriers``: name -> index); only fixed joints may lie in between."""
    try:
        frames = carriers_of(ET.fromstring(urdf_xml), kept=set(carriers))
    except ValueError as e:
        raise BulletSimError(f"robot_description: {e}") from None
    return {name: (carriers[carrier], carrier_T_link) for name, (carrier, carrier_T_link) in frames.items()}


class ModelLoading:
    """The loading half of the Simulator: needs ``self._client``, ``self.config``, ``self._models``,
    ``self._model_by_body`` and ``self.get_model_state``."""

    def _load_world(self, world):
        if world.ground_plane:
            c = self._client
            # a 10 m x 10 m slab with its top at z = 0, not an infinite plane: a plane's AABB overlaps every link,
            # so each robot link would be tested against it in every step
            shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[5.0, 5.0, 0.05],
                                                  collisionFramePosition=[0.0, 0.0, -0.05], physicsClientId=c)
            body = pybullet.createMultiBody(0.0, shape, physicsClientId=c)
            if self.config.allow_sleeping:
                pybullet.changeDynamics(body, -1, activationState=pybullet.ACTIVATION_STATE_ENABLE_SLEEPING,
                                        physicsClientId=c)
            self._register("ground_plane", "ground_plane", body, static=True, initial=np.eye(4))
        for m in world.models:
            if m.name in self.config.obstacle_models and not self.config.obstacles:
                continue
            self.spawn_model(m.name, m.type, m.world_T_model, static=m.static)
        if self.config.objects:
            for model_type, xyz in self.config.default_objects.items():
                T = np.eye(4)
                T[:3, 3] = xyz
                self.spawn_model(model_type, model_type, T)

    def _load_robot(self, urdf_xml):
        name = self.config.robot_name
        if name in self._models:
            raise ModelError(f"robot name '{name}' is already used by a world model")
        xml = resolve_package_uris(urdf_xml)
        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as f:
            f.write(merge_fixed_links(xml) if self.config.merge_fixed_links else xml)
            path = f.name
        try:
            flags = pybullet.URDF_USE_INERTIA_FROM_FILE | pybullet.URDF_MAINTAIN_LINK_ORDER
            body = pybullet.loadURDF(path, useFixedBase=True, flags=flags, physicsClientId=self._client)
        except pybullet.error as e:
            raise BulletSimError(f"pybullet cannot load robot_description: {e}") from e
        finally:
            os.unlink(path)
        model = self._register(name, "robot", body, static=True)
        model.frames = fixed_frames(xml, model.links)
        self.robot = model
        if self.config.robot_base_link not in model.frames:
            raise BulletSimError(f"robot_base_link '{self.config.robot_base_link}' is not a link of the robot "
                                 f"(links: {sorted(model.frames)})")
        contact_by_carrier = {}
        for link, contact in self.config.robot_links.items():
            if link not in model.frames:
                raise BulletSimError(f"robot_links: '{link}' is not a link of the robot")
            carrier = model.frames[link][0]
            other = contact_by_carrier.setdefault(carrier, (link, contact))
            if other[1] != contact:
                raise BulletSimError(f"robot_links: '{link}' and '{other[0]}' are merged into one simulated link "
                                     f"and need the same contact settings")
            self._apply_contact(body, carrier, contact)
        for link in self.config.robot_collision_disabled_links:
            if link not in model.frames:
                raise BulletSimError(f"robot_collision_disabled_links: '{link}' is not a link of the robot")
            pybullet.setCollisionFilterGroupMask(body, model.frames[link][0], 0, 0, physicsClientId=self._client)
        self.hardware = RobotHardware(self._client, body)
        self._initial_joint_positions = self._resolve_initial_q(xml)
        self.hardware.reset(self._initial_q())

    def _resolve_initial_q(self, urdf_xml):
        """Joint name -> initial position: home_q_rad by the arm chain's order (the URDF names the joints), the
        WSG50's jaws open, then initial_joint_positions by name."""
        cfg, known = self.config, set(self.hardware.joint_names)
        q = {}
        if cfg.home_q_rad:
            try:
                arm = ur5_description.arm_joint_names(urdf_xml, cfg.robot_base_link, cfg.robot_tip_link)
            except ValueError as e:
                raise BulletSimError(f"home_q_rad: {e}") from None
            if len(arm) != len(cfg.home_q_rad):
                raise BulletSimError(f"home_q_rad has {len(cfg.home_q_rad)} values, the chain {cfg.robot_base_link} "
                                     f"-> {cfg.robot_tip_link} has the joints {list(arm)}")
            q.update(zip(arm, (float(v) for v in cfg.home_q_rad)))
        q.update({k: v for k, v in GRIPPER_OPEN_Q.items() if k in known})
        missing = set(cfg.initial_joint_positions) - known
        if missing:
            raise BulletSimError(f"initial_joint_positions: unknown joint(s) {sorted(missing)}")
        q.update(cfg.initial_joint_positions)
        return q

    def _initial_q(self):
        return dict(self._initial_joint_positions)

    def _register(self, name, model_type, body, static, initial=None):
        c = self._client
        links = {pybullet.getBodyInfo(body, physicsClientId=c)[0].decode(): -1}
        for j in range(pybullet.getNumJoints(body, physicsClientId=c)):
            links[pybullet.getJointInfo(body, j, physicsClientId=c)[12].decode()] = j
        dyn = pybullet.getDynamicsInfo(body, -1, physicsClientId=c)
        model_T_com = tf.make_transform(dyn[3], quat_xyzw=dyn[4])
        m = _Model(name, model_type, body, static, None, tf.invert(model_T_com), links,
                   {link: (index, np.eye(4)) for link, index in links.items()},
                   {index: link for link, index in links.items()})
        self._models[name] = m
        self._model_by_body[body] = name
        m.initial_world_T_model = initial if initial is not None else self.get_model_state(name)[0]
        return m

    def _apply_contact(self, body, link, contact):
        kwargs = contact.as_pybullet_kwargs()
        if kwargs:
            pybullet.changeDynamics(body, link, physicsClientId=self._client, **kwargs)

    def _check_new_name(self, name):
        if not isinstance(name, str) or not _NAME_RE.fullmatch(name):
            shown = name[:80] + "..." if isinstance(name, str) and len(name) > 80 else name
            raise ModelError(f"invalid model name {shown!r}: 1 to 64 letters, digits or '_'")
        if name in self._models:
            raise ModelError(f"a model named '{name}' already exists")

    def spawn_model(self, name, model_type, world_T_model, static=None):
        """Load model ``model_type`` from rovi_models as ``name`` at ``world_T_model``.

        ``static`` fixes the base (None: the model's URDF decides, a massless base being static).
        """
        self._check_new_name(name)
        T = tf.check_rigid(world_T_model, f"spawn pose of '{name}'")
        import rovi_models
        try:
            urdf = rovi_models.model_urdf(model_type)
        except Exception as e:             # rovi_models raises its own error types for unknown/invalid names
            raise ModelError(f"unknown model type {model_type!r}: {e}") from e
        return self._spawn_body(name, model_type, str(urdf), T, static, self.config.model_contacts.get(model_type))

    def spawn_urdf(self, name, urdf_xml, world_T_model, static=None, model_type=None):
        """Load the URDF text ``urdf_xml`` (any links, geometry and inertia; package:// URIs and absolute mesh
        paths) as ``name`` at ``world_T_model``, with the inertia of the text, pybullet's contact defaults or the
        text's ``<contact>`` settings, and no velocity damping (as in Gazebo). ``model_type``: the name
        model_type() reports (default ``urdf:<robot name>``); no per-type contact settings of the config apply.
        ``static`` as in :meth:`spawn_model`."""
        self._check_new_name(name)
        T = tf.check_rigid(world_T_model, f"spawn pose of '{name}'")
        where = f"spawn '{name}': the URDF"
        xml = resolve_package_uris(urdf_xml, where) if "package://" in urdf_xml else urdf_xml
        try:
            root = ET.fromstring(xml)
        except ET.ParseError as e:
            raise ModelError(f"{where} is not valid XML: {e}") from None
        if root.tag != "robot":
            raise ModelError(f"{where}: the root element is <{root.tag}>, not <robot>")
        relative = [m.get("filename") for m in root.iter("mesh") if not os.path.isabs(m.get("filename") or "")]
        if relative:
            raise ModelError(f"{where}: mesh filenames {relative[:3]} are relative; give package:// URIs or "
                             f"absolute paths (a spawned text has no folder of its own)")
        with tempfile.TemporaryDirectory(prefix="bullet_sim_spawn_") as folder:
            path = os.path.join(folder, "model.urdf")
            with open(path, "w", encoding="utf-8") as f:
                f.write(xml)
            self._spawn_body(name, model_type or f"urdf:{root.get('name')}", path, T, static, None)
        # Gazebo damps no link's velocity unless the model asks (SDF <velocity_decay>); pybullet's multibody default
        # is 0.04 1/s, linear and angular. Our own models keep that default (their figures were measured with it).
        pybullet.changeDynamics(self._models[name].body, -1, linearDamping=0.0, angularDamping=0.0,
                                physicsClientId=self._client)
        return name

    def spawn_model_xml(self, name, spec, world_T_spawn):
        """Spawn what a SpawnModel ``model_xml`` asks for (``spec``: a ``model_xml.ModelXml``) as ``name``, the
        model frame at ``world_T_spawn`` composed with the SDF model pose (Gazebo's rule)."""
        world_T_model = world_T_spawn @ spec.spawn_T_model
        if spec.urdf is None:
            return self.spawn_model(name, spec.name, world_T_model, static=spec.static)
        return self.spawn_urdf(name, spec.urdf, world_T_model, static=spec.static, model_type=spec.model_type)

    def _spawn_body(self, name, model_type, urdf_path, T, static, contact):
        pos, quat = tf.to_xyz_quat(T)
        try:
            body = pybullet.loadURDF(urdf_path, pos, quat, useFixedBase=bool(static),
                                     flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self._client)
        except pybullet.error as e:
            raise ModelError(f"spawn '{name}': pybullet cannot load the URDF of {model_type!r}: {e}") from None
        if contact is not None:
            for link in range(-1, pybullet.getNumJoints(body, physicsClientId=self._client)):
                self._apply_contact(body, link, contact)
        if self.config.allow_sleeping:
            # Static models too: pybullet keeps a fixed-base body awake unless it may sleep, and Bullet skips the
            # contact of two bodies only when both sleep, so a resting object on an awake table costs a
            # narrow-phase test every step (~5 us each, a fifth of the step with the four objects).
            pybullet.changeDynamics(body, -1, activationState=pybullet.ACTIVATION_STATE_ENABLE_SLEEPING,
                                    physicsClientId=self._client)
        mass = pybullet.getDynamicsInfo(body, -1, physicsClientId=self._client)[0]
        self._register(name, model_type, body, static=bool(static) or mass == 0.0, initial=T)
        return name
