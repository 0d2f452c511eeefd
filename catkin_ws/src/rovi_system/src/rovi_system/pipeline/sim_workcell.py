"""The in-process workcell backend: bullet_sim's Simulator and its sensor renderers, stepped as fast as it goes
(real_time_factor 0). Deterministic for a given scene and noise seed. Physics only through bullet_sim's API
(Simulator queries, TrajectoryRunner, SensorSuite), never pybullet."""
from __future__ import annotations

import dataclasses
import time
from typing import Callable, Dict, Optional, Tuple

import numpy as np

import wsg50
from bullet_sim import ARM_CONTROLLER, GRIPPER_CONTROLLER, TrajectoryRunner
from bullet_sim.sensors import SensorRigConfig, SensorSuite
from ros_utils.wall_profile import charging

from .scene import SceneSetup
from .workcell import Contact, ExecutionResult, JointTrajectorySamples, Workcell


@dataclasses.dataclass
class SimWorkcellConfig:
    step_chunk: int = 10                  # physics steps between checks of the trajectory goal and the contacts
    reset_settle_s: float = 0.3           # after placing the object, before the first cloud
    execute_timeout_margin_s: float = 5.0
    # The release turns the friction anchors of the jaw links and the object off (set_release_contact); the next
    # grasp turns them back on (the ~physics settings, which the carry needs). With an anchor Bullet keeps a
    # manifold point, normal included, for as long as its friction impulse lies inside the Coulomb cone, which a
    # point carrying no load always does, until it drifts beyond the contact breaking threshold (see bullet_sim's
    # config/physics.yaml). Measured at 0.02 m (random trial 6, carton held 3.8 deg tilted): a zero-force point
    # with a vertical normal at a pad corner survived the whole carry; as the squeeze ended the carton settled onto
    # it, it took 7.5 N (three quarters of the carton's weight) and its friction (pad 1.5) carried the carton 14 mm
    # outwards with the opening jaw, where it leant on the open jaw and the retreat dragged it 45 mm (contact 34 N).
    release_anchors_off: bool = True
    # Each reset starts from the physics state saved right after loading (scene models deleted, pybullet's
    # restoreState, the simulator's clock back to 0) and spawns the scene anew: a trial then depends on its scene
    # only, not on the trials before it (Bullet keeps contact manifolds and their warm-start impulses, the broadphase
    # pairs and the bodies' order from step to step, and the controllers' float times depend on the clock's value:
    # measured, trials re-run alone landed up to 2.8 mm from the campaign's; issue 17). sim_time_s() still runs on
    # (it counts the steps of the earlier trials too). False: the models are re-used and teleported.
    fresh_physics_per_reset: bool = True


class SimWorkcell(Workcell):
    """bullet_sim.Simulator + SensorSuite behind the Workcell interface.

    ``frame_sink(sim_time_s)``, if set, is called every ``frame_period_s`` of sim time while time passes (the demo
    renders its video frames from it).
    """

    def __init__(self, physics: Optional[dict] = None, sensors: Optional[dict] = None,
                 config: Optional[SimWorkcellConfig] = None):
        from bullet_sim import load_workcell
        import rovi_models

        self.config = config or SimWorkcellConfig()
        # The obstacles come from each trial's scene, not from the world file.
        self.sim = load_workcell(physics=dict({"obstacles": False}, **(physics or {})))
        self._world = rovi_models.load_world()
        self._rig_config = SensorRigConfig.from_world(self._world, overrides=sensors)
        self.sensors = SensorSuite(self.sim.client_id, self._rig_config)
        self._arm = self.sim.controller(ARM_CONTROLLER)
        self._gripper = self.sim.controller(GRIPPER_CONTROLLER)
        self._joint_index = {n: i for i, n in enumerate(self.sim.hardware.joint_names)}
        self._arm_index = [self._joint_index[n] for n in self._arm.joint_names]
        self._finger_index = [self._joint_index[n] for n in wsg50.FINGER_JOINT_NAMES]
        self.robot = self.sim.config.robot_name
        # the jaw links whose friction anchor the config sets (the release switches them off)
        self._anchored_links = [link for link, contact in self.sim.config.robot_links.items()
                                if contact.friction_anchor is not None]
        # the goal and the contacts are checked every step_chunk steps (the effort every step)
        self._runner = TrajectoryRunner(self.sim, ARM_CONTROLLER, check_every_steps=self.config.step_chunk)
        self._scene_models: Dict[str, str] = {}     # name -> model type of what this backend spawned
        self._scene: Optional[SceneSetup] = None
        self.frame_sink: Optional[Callable[[float], None]] = None
        self.frame_period_s = 0.1
        self._next_frame_s = 0.0
        self._counters = {"physics_steps": 0, "render_wall_s": 0.0, "physics_wall_s": 0.0,
                          "frame_sink_wall_s": 0.0, "reset_wall_s": 0.0}
        # the world and the robot at rest, before any scene model: where every reset starts (fresh_physics_per_reset)
        self._loaded_state = self.sim.save_state()
        self._steps_before_reset = 0        # the simulator's steps before its clock was restarted (sim_time_s)

    # --- scene ---------------------------------------------------------------------------------------------------
    def reset(self, scene: SceneSetup) -> None:
        t0 = time.perf_counter()
        if self.config.fresh_physics_per_reset:
            for name in list(self._scene_models):
                self.sim.delete_model(name)
            self._scene_models.clear()
            self._steps_before_reset += self.sim.step_count
            self.sim.restore_state(self._loaded_state, restart_clock=True)
        free = scene.free_objects()                 # the object first, then the others on the pad (issue 16)
        wanted = {o.name: o.model for o in scene.obstacles + free}
        for name in list(self._scene_models):
            if wanted.get(name) != self._scene_models[name]:
                self.sim.delete_model(name)
                del self._scene_models[name]
        for obstacle in scene.obstacles:
            if obstacle.name not in self._scene_models:
                self.sim.spawn_model(obstacle.name, obstacle.model, obstacle.world_T_model, static=True)
                self._scene_models[obstacle.name] = obstacle.model
        self.sim.reset_world()                      # robot home, controllers restarted, models at their spawn poses
        for obstacle in scene.obstacles:            # after the reset, which would put them back to their spawn poses
            self.sim.set_model_state(obstacle.name, obstacle.world_T_model)
        for obj in free:
            if obj.name not in self._scene_models:
                self.sim.spawn_model(obj.name, obj.model, obj.world_T_model)
                self._scene_models[obj.name] = obj.model
            self.sim.set_model_state(obj.name, obj.world_T_model)
        self._gripper.command(abs(self._gripper.config.release_effort_n))
        self._scene = scene
        self.set_release_contact(True)             # the gripper opens; the next grasp sets the holding contacts
        # the one noise rule of both backends (the ROS one sets it through ~set_sensor_noise)
        self.sensors.set_scene_noise(scene.kinect_depth_sigma_m, scene.camera_intensity_sigma, int(scene.noise_seed),
                                     scene.kinect_dropout_ratio, scene.kinect_edge_sigma_m)
        self._next_frame_s = self.sim.time_s
        self._counters["reset_wall_s"] += time.perf_counter() - t0
        self._step_for(self.config.reset_settle_s)

    # --- sensors -------------------------------------------------------------------------------------------------
    def kinect_cloud_world(self) -> np.ndarray:
        t0 = time.perf_counter()
        cloud = self.sensors.kinect_cloud_world(stamp_s=self.sim.time_s)
        self._counters["render_wall_s"] += time.perf_counter() - t0
        return cloud

    def camera_image(self) -> np.ndarray:
        t0 = time.perf_counter()
        rgb = self.sensors.camera_rgb(stamp_s=self.sim.time_s)      # with the scene's noise (set_scene_noise)
        self._counters["render_wall_s"] += time.perf_counter() - t0
        return rgb

    @property
    def kinect_world_T_optical(self) -> np.ndarray:
        return self.sensors.kinect.world_T_optical

    # --- robot ---------------------------------------------------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        return np.asarray(self.sim.hardware.position, dtype=float)[self._arm_index].copy()

    def finger_positions(self) -> np.ndarray:
        return np.asarray(self.sim.hardware.position, dtype=float)[self._finger_index].copy()

    def world_T_base(self) -> np.ndarray:
        return self.sim.get_model_state(self.sim.config.robot_name)[0]

    @charging("sim_step")
    def execute(self, trajectory: JointTrajectorySamples, watch_models: Tuple[str, ...] = (),
                goal_tolerance_rad: Optional[float] = None) -> ExecutionResult:
        trajectory.validate()
        watch = tuple(m for m in watch_models if m in self._scene_models)
        t0, sink_before = time.perf_counter(), self._counters["frame_sink_wall_s"]
        run = self._runner.run(trajectory.t_s, trajectory.q_rad, trajectory.qd_rad_s, trajectory.qdd_rad_s2,
                               watch_models=watch, goal_tolerance_rad=goal_tolerance_rad,
                               timeout_margin_s=self.config.execute_timeout_margin_s, resample=False,
                               on_steps=self._after_steps)
        # the run's wall time but the frame sink's: stepping and the contact checks
        self._counters["physics_wall_s"] += (time.perf_counter() - t0
                                             - (self._counters["frame_sink_wall_s"] - sink_before))
        clock_s = self._steps_before_reset * self.sim.dt_s        # the simulator's times on sim_time_s()'s clock
        contacts = [Contact(c.link_a, c.model_b, clock_s + c.t_s, -c.distance_m) for c in run.contacts]
        return ExecutionResult(run.success, run.error_code, run.message, run.duration_s, run.max_tracking_error_rad,
                               contacts)

    def set_gripper_effort(self, effort_n: float, settle_s: float) -> None:
        self._gripper.command(effort_n)
        self._step_for(settle_s)

    def set_release_contact(self, releasing: bool) -> None:
        """Friction anchors off on the jaw links and the scene object while ``releasing`` (if
        ``config.release_anchors_off``); back to the configured ~physics contact settings otherwise."""
        if not self.config.release_anchors_off:
            return
        sim = self.sim
        static = self._static_names()
        models = [name for name, model in self._scene_models.items() if name not in static
                  and getattr(sim.config.model_contacts.get(model), "friction_anchor", None) is not None]
        if releasing:
            sim.set_friction_anchors(self.robot, False, links=self._anchored_links)
            for name in models:
                sim.set_friction_anchors(name, False)
        else:
            sim.restore_contact_settings(self.robot)
            for name in models:
                sim.restore_contact_settings(name)

    def _static_names(self) -> set:
        return {o.name for o in self._scene.obstacles} if self._scene is not None else set()

    def finger_width_m(self) -> float:
        return wsg50.jaw_gap_m(*self.finger_positions())

    def wait(self, duration_s: float) -> None:
        self._step_for(duration_s)

    def sim_time_s(self) -> float:
        """Monotonic over resets (the Workcell contract), in whole steps, though the simulator's clock restarts."""
        return (self._steps_before_reset + self.sim.step_count) * self.sim.dt_s

    def ground_truth(self, model_name: str) -> Optional[np.ndarray]:
        if model_name not in self._scene_models:
            return None
        return self.sim.get_model_state(model_name)[0]

    # --- time ----------------------------------------------------------------------------------------------------
    @charging("sim_step")
    def _step_for(self, duration_s: float) -> None:
        n = int(round(duration_s / self.sim.dt_s))
        while n > 0:
            k = min(n, self.config.step_chunk)
            self._step(k)
            n -= k

    def _step(self, n: int) -> None:
        t0 = time.perf_counter()
        self.sim.step(n)
        self._counters["physics_wall_s"] += time.perf_counter() - t0
        self._after_steps(n)

    def _after_steps(self, n: int) -> None:
        """Count ``n`` physics steps just made and render the frame sink's frame when one is due."""
        self._counters["physics_steps"] += n
        if self.frame_sink is not None and self.sim.time_s + 1e-9 >= self._next_frame_s:
            self._next_frame_s += self.frame_period_s
            if self._next_frame_s <= self.sim.time_s:
                self._next_frame_s = self.sim.time_s + self.frame_period_s
            t0 = time.perf_counter()
            self.frame_sink(self.sim_time_s())
            self._counters["frame_sink_wall_s"] += time.perf_counter() - t0

    def stats(self) -> Dict[str, float]:
        return dict(self._counters)

    def close(self) -> None:
        self.sim.close()
