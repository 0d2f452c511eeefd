"""The Workcell contract: what every backend of ``rovi_system.pipeline.workcell.Workcell`` must do, checked the same
way, with the same tolerances, on each (SimWorkcell in ``test_workcell_contract.py``, RosWorkcell in the rostest
``workcell_contract.test``).

Each ``check_*(workcell, ...)`` resets the workcell into a scene of its own, asserts behaviour that a wrong backend
would fail (references come from the world file, the scene, the robot and gripper metadata and the controller
config, never from a backend's own output), and returns the numbers it measured, so that a harness can log them or
compare two backends. Only sim time is used: a loaded machine makes a check slower, never wrong.
``WorkcellContractTests`` turns the checks into unittest test methods for a harness that sets ``workcell``.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Callable, Dict, Optional, Set

import numpy as np

from rovi_system.pipeline.config import load_pipeline_config, package_dir
from rovi_system.pipeline.scene import PAD_TOP_Z_M, ModelPose, SceneSetup, scene_from_scenario
from rovi_system.pipeline.workcell import JointTrajectorySamples
from rovi_system.scenario import load_scenario
from ros_utils import transforms as tf

#: a harness's view of the backend's world: the names of every model in it (robot, table and scene models), or
#: None where the harness cannot list them
WorldModels = Optional[Callable[[], Optional[Set[str]]]]


@dataclasses.dataclass
class ContractLimits:
    """The contract's tolerances: one set for every backend."""
    home_tolerance_rad: float = 0.02
    open_gap_margin_m: float = 0.01          # open: the wsg50's full-stroke gap less this
    closed_gap_max_m: float = 0.005          # closed on nothing
    object_position_tolerance_m: float = 0.005     # a dynamic object after the reset's settle
    object_angle_tolerance_rad: float = math.radians(2.0)
    static_position_tolerance_m: float = 0.001     # static obstacles stay where they were put
    static_angle_tolerance_rad: float = math.radians(0.5)
    world_T_base_tolerance: float = 1e-6
    wait_s: float = 0.5
    # A ROS backend's simulator keeps stepping while the caller works, so a wait may overshoot; only the lower
    # bound is tight.
    wait_margin_s: float = 2.0
    min_cloud_points: int = 10000
    min_object_points: int = 200             # Kinect points inside the object's footprint
    object_top_tolerance_m: float = 0.01     # the highest of them vs the object's top (a wrong tf shifts them)
    # The Kinect (1.28 m high, 0.76 m beyond the table's far edge) sees the floor around and under the table: 28 %
    # of its points lie on the table, so "most points above the table" would be false. The frame is checked by the
    # table's top and pads instead: a dense layer of points within table_layer_m of them, and nothing below the floor.
    table_layer_m: float = 0.005
    table_edge_margin_m: float = 0.05        # points over the table counted away from its edges
    min_table_points: int = 10000
    floor_margin_m: float = 0.01
    trajectory_duration_s: float = 2.0
    trajectory_delta_rad: tuple = (0.2, -0.1, 0.1, 0.0, 0.1, 0.0)
    max_tracking_error_rad: float = 0.05
    gripper_effort_n: float = 10.0
    gripper_settle_s: float = 1.0


LIMITS = ContractLimits()
NO_SUCH_MODEL = "no_such_model"
BLOCKER = "blocker1"


# --- references ----------------------------------------------------------------------------------------------------
def home_q_rad() -> np.ndarray:
    import ur5_description
    return np.asarray(ur5_description.HOME_Q_RAD, dtype=float)


def open_gap_m() -> float:
    import wsg50
    return wsg50.jaw_gap_m(wsg50.STROKE_M, wsg50.STROKE_M)


def world():
    import rovi_models
    return rovi_models.load_world()


def arm_goal_tolerance_rad() -> float:
    """The arm controller's goal tolerance (the largest over the joints) from bullet_sim's controllers.yaml (the
    file workcell.launch loads, read as a file: the ROS harness must not import the simulator), through
    ur5_controllers' own config type."""
    import rospkg
    from ros_utils.params import load_config, load_yaml_file
    from ur5_controllers.joint_position_controller import JointConstraint, JointPositionControllerConfig

    path = f"{rospkg.RosPack().get_path('bullet_sim')}/config/controllers.yaml"
    controllers = load_yaml_file(path)
    arms = {name: c for name, c in controllers.items() if c.get("type") == "ur5_controllers/JointPositionController"}
    if len(arms) != 1:
        raise ValueError(f"{path}: expected one ur5_controllers/JointPositionController, found {sorted(arms)}")
    name, data = next(iter(arms.items()))
    config = load_config(JointPositionControllerConfig, {k: v for k, v in data.items() if k != "type"},
                         f"{path}: {name}")
    goals = [config.default_constraint.goal] + [load_config(JointConstraint, c, f"{path}: {name}/constraints/{j}").goal
                                                for j, c in config.constraints.items()]
    return max(float(g) for g in goals)


def table_top():
    """(z of the table top [m], z of its pads' top [m], (x_min, x_max, y_min, y_max) of its footprint) from the world
    and the table model's metadata."""
    import rovi_models
    table = world().model("table")
    info = rovi_models.model_info(table.type)
    xyz = np.asarray(table.world_T_model, dtype=float)[:3, 3]
    lo, hi = info["bbox_m"]["min"], info["bbox_m"]["max"]
    return (float(xyz[2] + info["dimensions"]["top_z_m"]), float(xyz[2] + info["dimensions"]["pad_top_z_m"]),
            (xyz[0] + lo[0], xyz[0] + hi[0], xyz[1] + lo[1], xyz[1] + hi[1]))


def pose_error(a_T: np.ndarray, b_T: np.ndarray):
    """(position error [m], rotation angle between them [rad])."""
    a_T, b_T = np.asarray(a_T, dtype=float), np.asarray(b_T, dtype=float)
    r = a_T[:3, :3].T @ b_T[:3, :3]
    angle = math.acos(max(-1.0, min(1.0, (float(np.trace(r)) - 1.0) / 2.0)))
    return float(np.linalg.norm(a_T[:3, 3] - b_T[:3, 3])), angle


def timed_trajectory(q_from, q_to, duration_s: float) -> JointTrajectorySamples:
    """The straight joint line from ``q_from`` to ``q_to`` timed by ur5_planner.time_parameterize to
    ``duration_s`` (TOPP-RA is time-optimal, so limits v/k and a/k^2 stretch it by k), sampled for the
    controller as the pipeline does."""
    import ur5_planner
    from ur5_controllers.trajectory import resample_for_controller

    path = np.array([q_from, q_to], dtype=float)
    v_rad_s, a_rad_s2 = 1.0, 2.0
    k = duration_s / ur5_planner.time_parameterize(path, v_rad_s, a_rad_s2).duration_s
    traj = ur5_planner.time_parameterize(path, v_rad_s / k, a_rad_s2 / k ** 2)
    dt_s = load_pipeline_config().motion.trajectory_dt_s
    return JointTrajectorySamples(*resample_for_controller(traj.t_s, traj.q_rad, traj.qd_rad_s, traj.qdd_rad_s2,
                                                           dt_s))


# --- scenes --------------------------------------------------------------------------------------------------------
def _scenario(name: str):
    return load_scenario(package_dir() / "scenarios" / f"{name}.yaml")


def pick_scene() -> SceneSetup:
    """Pick location 1: the milk carton and the three standard obstacles."""
    return scene_from_scenario(_scenario("pick_location_1"))


def empty_scene() -> SceneSetup:
    """Pick location 2's obstacles, the object missing on purpose."""
    return scene_from_scenario(_scenario("pick_location_2"), object_present=False)


def other_scene() -> SceneSetup:
    """A scene no pipeline test uses: a bottle instead of the milk, coffecan1 moved, crate1 gone, a second mug."""
    base = pick_scene()
    by_name = {o.name: o for o in base.obstacles}
    obstacles = [ModelPose("coffecan1", "coffecan", tf.make_transform((0.15, 0.40, 0.74)) @ tf.rot_z(0.3)),
                 by_name["mug1"],
                 ModelPose("mug2", "mug", tf.make_transform((0.70, 0.40, 0.74)) @ tf.rot_z(-1.0))]
    world_T_obj = tf.make_transform((0.25, 1.00, PAD_TOP_Z_M)) @ tf.rot_z(0.7)
    return dataclasses.replace(base, object_name="bottle1", object_model="bottle", world_T_obj=world_T_obj,
                               obstacles=obstacles)


def blocked_scene_and_trajectory(limits: ContractLimits = LIMITS):
    """The standard obstacles plus a static coffee can hanging where the TCP passes when joint1 turns 0.8 rad from
    home (it is 0.5 rad along that sweep), no object; and that sweep (``limits.trajectory_duration_s``)."""
    import rovi_models
    import ur5_dynamics

    home = home_q_rad()
    world_T_base = np.asarray(world().robot.world_T_base, dtype=float)
    q_in = home + np.array([0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    world_T_tcp = world_T_base @ np.asarray(ur5_dynamics.fwd_kin(q_in)) @ np.asarray(ur5_dynamics.EE_T_TCP)
    can_height_m = float(rovi_models.model_info("coffecan")["bbox_m"]["max"][2])
    xyz = world_T_tcp[:3, 3] - np.array([0.0, 0.0, can_height_m / 2.0])
    scene = dataclasses.replace(empty_scene(), obstacles=empty_scene().obstacles + [
        ModelPose(BLOCKER, "coffecan", tf.make_transform(tuple(xyz)))])
    q_to = home + np.array([0.8, 0.0, 0.0, 0.0, 0.0, 0.0])
    return scene, timed_trajectory(home, q_to, limits.trajectory_duration_s)


# --- checks --------------------------------------------------------------------------------------------------------
def _assert_pose(what, got, expected, position_m, angle_rad):
    assert got is not None, f"{what}: ground_truth is None, expected a pose"
    dp, da = pose_error(got, expected)
    assert dp <= position_m and da <= angle_rad, (
        f"{what}: {dp * 1000:.2f} mm / {math.degrees(da):.2f} deg from {np.round(expected[:3, 3], 4)}, "
        f"allowed {position_m * 1000:.1f} mm / {math.degrees(angle_rad):.1f} deg (got {np.round(got[:3, 3], 4)})")
    return dp, da


def _assert_scene(wc, scene: SceneSetup, limits: ContractLimits):
    """The object (if any) and the obstacles where ``scene`` puts them."""
    measured = {}
    if scene.world_T_obj is not None:
        measured["object_error_m"], measured["object_error_rad"] = _assert_pose(
            f"object {scene.object_name}", wc.ground_truth(scene.object_name), scene.world_T_obj,
            limits.object_position_tolerance_m, limits.object_angle_tolerance_rad)
    else:
        assert wc.ground_truth(scene.object_name) is None, f"object {scene.object_name} is missing on purpose"
    for o in scene.obstacles:
        _assert_pose(f"obstacle {o.name}", wc.ground_truth(o.name), o.world_T_model,
                     limits.static_position_tolerance_m, limits.static_angle_tolerance_rad)
    return measured


def _assert_later(t_before: float, t_after: float, what: str):
    assert t_after >= t_before, f"sim time went backwards over {what}: {t_before:.4f} -> {t_after:.4f} s"


def check_reset(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """reset: robot at home, jaws open, object settled at its pose, obstacles at theirs, unknown names None."""
    scene = pick_scene()
    t0 = wc.sim_time_s()
    wc.reset(scene)
    _assert_later(t0, wc.sim_time_s(), "reset")
    q = np.asarray(wc.joint_positions(), dtype=float)
    assert q.shape == (6,), f"joint_positions() shape {q.shape}, expected (6,)"
    home_error = float(np.abs(q - home_q_rad()).max())
    assert home_error <= limits.home_tolerance_rad, f"after reset the arm is {home_error:.4f} rad from home"
    gap = wc.finger_width_m()
    assert gap > open_gap_m() - limits.open_gap_margin_m, f"after reset the jaw gap is {gap:.4f} m, expected open"
    measured = _assert_scene(wc, scene, limits)
    assert wc.ground_truth(NO_SUCH_MODEL) is None, "ground_truth of a model that does not exist is not None"
    return dict(measured, home_error_rad=home_error, gap_m=gap)


def check_reset_missing_object(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """reset with the object missing on purpose: no object, the obstacles still right."""
    wc.reset(pick_scene())
    scene = empty_scene()
    wc.reset(scene)
    assert wc.ground_truth(scene.object_name) is None, "the object of the previous scene was left behind"
    return _assert_scene(wc, scene, limits)


def check_reset_replaces_scene(wc, world_models: WorldModels = None, limits: ContractLimits = LIMITS):
    """A second reset with another scene removes what only the first had and puts the new one right; going back
    to the first scene gives the first world again (nothing left behind). ``world_models``, if given, lists the
    backend world's models, so that leftovers the backend forgot about are found too."""
    first, second = pick_scene(), other_scene()
    first_names = {o.name for o in first.obstacles} | {first.object_name}
    second_names = {o.name for o in second.obstacles} | {second.object_name}
    wc.reset(first)
    world_first = world_models() if world_models is not None else None
    wc.reset(second)
    for name in sorted(first_names - second_names):
        assert wc.ground_truth(name) is None, f"{name} of the first scene is still there after the second reset"
    measured = _assert_scene(wc, second, limits)
    if world_first is not None:
        world_second = world_models()
        assert second_names <= world_second, f"missing from the world: {sorted(second_names - world_second)}"
        left = (first_names - second_names) & world_second
        assert not left, f"left behind in the world: {sorted(left)}"
    wc.reset(first)
    _assert_scene(wc, first, limits)
    if world_first is not None:
        world_again = world_models()
        added, gone = sorted(world_again - world_first), sorted(world_first - world_again)
        assert world_again == world_first, f"the world differs after going back to the first scene: +{added} -{gone}"
    return measured


def check_world_T_base(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """world_T_base: the world file's robot pose."""
    expected = np.asarray(world().robot.world_T_base, dtype=float)
    got = np.asarray(wc.world_T_base(), dtype=float)
    assert got.shape == (4, 4), f"world_T_base() shape {got.shape}"
    error = float(np.abs(got - expected).max())
    assert error <= limits.world_T_base_tolerance, f"world_T_base is {error:.2e} from the world file's robot pose"
    return {"world_T_base_error": error}


def check_sim_time(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """wait(d) lets at least d of sim time pass (and not much more); the clock never goes backwards."""
    wc.reset(empty_scene())
    t0 = wc.sim_time_s()
    wc.wait(limits.wait_s)
    t1 = wc.sim_time_s()
    waited = t1 - t0
    assert waited >= limits.wait_s - 1e-6, f"wait({limits.wait_s}) let only {waited:.4f} s of sim time pass"
    assert waited < limits.wait_s + limits.wait_margin_s, f"wait({limits.wait_s}) let {waited:.4f} s pass"
    stamps = [t1]
    for _ in range(5):
        stamps.append(wc.sim_time_s())
    assert all(b >= a for a, b in zip(stamps, stamps[1:])), f"sim time went backwards: {stamps}"
    return {"waited_s": waited}


def check_sensors(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """The Kinect cloud is in the world frame (the object is where it stands, the table under it) and the top
    camera's image has the world file's size and shows something."""
    import rovi_models

    scene = pick_scene()
    wc.reset(scene)
    cloud = np.asarray(wc.kinect_cloud_world())
    assert cloud.ndim == 2 and cloud.shape[1] == 3, f"kinect_cloud_world() shape {cloud.shape}, expected (N, 3)"
    assert np.all(np.isfinite(cloud)), "kinect_cloud_world() has NaN or inf points"
    assert len(cloud) > limits.min_cloud_points, f"only {len(cloud)} Kinect points"
    # the object: points inside its footprint, the highest at its top
    bbox = rovi_models.model_info(scene.object_model)["bbox_m"]
    obj_T_world = tf.invert(scene.world_T_obj)
    in_obj = cloud.astype(float) @ obj_T_world[:3, :3].T + obj_T_world[:3, 3]
    inside = np.all((in_obj[:, :2] >= np.asarray(bbox["min"][:2]) - 0.002)
                    & (in_obj[:, :2] <= np.asarray(bbox["max"][:2]) + 0.002), axis=1) & (in_obj[:, 2] > 0.005)
    n_object = int(inside.sum())
    assert n_object >= limits.min_object_points, (
        f"only {n_object} Kinect points inside {scene.object_name}'s footprint at "
        f"{np.round(scene.world_T_obj[:3, 3], 3)}")
    top_error = float(in_obj[inside, 2].max() - bbox["max"][2])
    assert abs(top_error) <= limits.object_top_tolerance_m, (
        f"the highest Kinect point over {scene.object_name} is {top_error * 1000:.1f} mm from its top")
    # the table: over its footprint, a layer of points at its top and its pads' top; nothing below the floor
    top_z, pad_z, (x0, x1, y0, y1) = table_top()
    m = limits.table_edge_margin_m
    over = (cloud[:, 0] > x0 + m) & (cloud[:, 0] < x1 - m) & (cloud[:, 1] > y0 + m) & (cloud[:, 1] < y1 - m)
    on_top = over & ((np.abs(cloud[:, 2] - top_z) <= limits.table_layer_m)
                     | (np.abs(cloud[:, 2] - pad_z) <= limits.table_layer_m))
    n_table = int(on_top.sum())
    assert n_table >= limits.min_table_points, (
        f"only {n_table} Kinect points within {limits.table_layer_m} m of the table top ({top_z:.3f} m) or its "
        f"pads ({pad_z:.3f} m)")
    lowest = float(cloud[:, 2].min())
    assert lowest > -limits.floor_margin_m, f"a Kinect point {-lowest:.3f} m below the floor"
    image = np.asarray(wc.camera_image())
    camera = world().sensor("camera")
    assert image.shape == (camera.height, camera.width, 3), (
        f"camera_image() shape {image.shape}, expected {(camera.height, camera.width, 3)}")
    assert image.dtype == np.uint8, f"camera_image() dtype {image.dtype}, expected uint8"
    assert image.std() > 1.0, f"camera_image() is (nearly) constant: std {image.std():.3f}"
    return {"cloud_points": float(len(cloud)), "object_points": float(n_object), "object_top_error_m": top_error,
            "table_points": float(n_table), "image_std": float(image.std())}


def check_execute(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """A 2 s trajectory from home: success, ends within the goal tolerance, takes at least its duration, tracks
    well, and the arm holds the goal afterwards."""
    wc.reset(empty_scene())
    goal = home_q_rad() + np.asarray(limits.trajectory_delta_rad, dtype=float)
    trajectory = timed_trajectory(wc.joint_positions(), goal, limits.trajectory_duration_s)
    tolerance = arm_goal_tolerance_rad()
    t0 = wc.sim_time_s()
    result = wc.execute(trajectory)
    t1 = wc.sim_time_s()
    assert result.success and result.error_code == 0, f"execute failed: code {result.error_code}: {result.message}"
    end_error = float(np.abs(wc.joint_positions() - goal).max())
    assert end_error <= tolerance, f"the arm ended {end_error:.4f} rad from the goal (goal tolerance {tolerance})"
    # one controller sample of slack for clock granularity
    slack_s = load_pipeline_config().motion.trajectory_dt_s
    assert result.duration_s >= trajectory.duration_s - slack_s, (
        f"execution took {result.duration_s:.3f} s of sim time, the trajectory lasts {trajectory.duration_s:.3f} s")
    assert t1 - t0 >= trajectory.duration_s - slack_s, f"only {t1 - t0:.3f} s of sim time passed during execute"
    assert result.duration_s <= t1 - t0 + slack_s, (
        f"duration_s {result.duration_s:.3f} s is longer than the sim time that passed ({t1 - t0:.3f} s)")
    assert math.isfinite(result.max_tracking_error_rad), "max_tracking_error_rad is not finite"
    assert 0.0 <= result.max_tracking_error_rad < limits.max_tracking_error_rad, (
        f"max tracking error {result.max_tracking_error_rad:.4f} rad")
    assert not result.contacts, f"contacts while moving in free space: {result.contacts[:3]}"
    wc.wait(limits.wait_s)
    hold_error = float(np.abs(wc.joint_positions() - goal).max())
    assert hold_error <= tolerance, f"{limits.wait_s} s after the goal the arm is {hold_error:.4f} rad from it"
    return {"duration_s": result.duration_s, "trajectory_duration_s": trajectory.duration_s,
            "end_error_rad": end_error, "max_tracking_error_rad": result.max_tracking_error_rad}


def check_execute_contacts(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """A sweep into a static obstacle reports contacts with it when it is watched, none when it is not."""
    scene, trajectory = blocked_scene_and_trajectory(limits)
    wc.reset(scene)
    unwatched = wc.execute(trajectory, watch_models=("mug1",))
    assert not unwatched.contacts, f"contacts reported with models not watched: {unwatched.contacts[:3]}"
    wc.reset(scene)
    t0 = wc.sim_time_s()
    result = wc.execute(trajectory, watch_models=(BLOCKER,))
    t1 = wc.sim_time_s()
    assert result.contacts, (f"a sweep through {BLOCKER} reported no contacts (code {result.error_code}: "
                             f"{result.message})")
    for c in result.contacts:
        assert c.model == BLOCKER, f"a contact with {c.model!r}, only {BLOCKER} is watched"
        assert c.robot_link, f"a contact without the robot link: {c}"
        assert t0 - 1e-6 <= c.t_s <= t1 + 1e-6, f"contact at {c.t_s:.3f} s, outside the execution [{t0:.3f}, {t1:.3f}]"
        assert math.isfinite(c.depth_m), f"contact depth not finite: {c}"
    return {"contacts": float(len(result.contacts)), "error_code": float(result.error_code)}


def check_invalid_trajectories(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """A NaN, non-increasing times or a wrong shape raise ValueError before the arm moves (the valid start of each
    would move it 0.3 rad)."""
    wc.reset(empty_scene())
    q0 = np.asarray(wc.joint_positions(), dtype=float)
    good = timed_trajectory(q0, q0 + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0]), 1.0)
    nan_q = good.q_rad.copy()
    nan_q[-1, 2] = np.nan
    repeated_t = good.t_s.copy()
    repeated_t[-1] = repeated_t[-2]
    bad = {"NaN position": dataclasses.replace(good, q_rad=nan_q),
           "non-increasing times": dataclasses.replace(good, t_s=repeated_t),
           "5 joints": dataclasses.replace(good, q_rad=good.q_rad[:, :5], qd_rad_s=good.qd_rad_s[:, :5],
                                           qdd_rad_s2=None)}
    for what, trajectory in bad.items():
        try:
            wc.execute(trajectory)
        except ValueError:
            pass
        else:
            raise AssertionError(f"execute accepted a trajectory with a {what}")
    wc.wait(limits.wait_s)
    moved = float(np.abs(np.asarray(wc.joint_positions()) - q0).max())
    assert moved < 1e-3, f"the arm moved {moved:.4f} rad after invalid trajectories"
    return {"moved_rad": moved}


def check_gripper(wc, limits: ContractLimits = LIMITS) -> Dict[str, float]:
    """With nothing between the jaws, a negative effort closes them and a positive one opens them, each within
    the settle time it is given."""
    wc.reset(empty_scene())
    t0 = wc.sim_time_s()
    wc.set_gripper_effort(-limits.gripper_effort_n, limits.gripper_settle_s)
    t1 = wc.sim_time_s()
    closed = wc.finger_width_m()
    assert t1 - t0 >= limits.gripper_settle_s - 1e-6, f"the closing settled for only {t1 - t0:.3f} s of sim time"
    assert closed < limits.closed_gap_max_m, f"closed on nothing the jaw gap is {closed:.4f} m"
    wc.set_gripper_effort(limits.gripper_effort_n, limits.gripper_settle_s)
    opened = wc.finger_width_m()
    assert opened > open_gap_m() - limits.open_gap_margin_m, f"opened the jaw gap is {opened:.4f} m"
    return {"closed_gap_m": closed, "open_gap_m": opened}


class WorkcellContractTests:
    """unittest mixin: ``class T(WorkcellContractTests, unittest.TestCase)`` with ``workcell`` set (e.g. in
    setUpClass); override ``world_models`` to list the backend world's models. ``measured`` collects the numbers."""
    workcell = None
    limits = LIMITS
    measured: Dict[str, Dict[str, float]] = {}

    def world_models(self) -> Optional[Set[str]]:
        return None

    last_sim_time_s = -math.inf        # across the checks too: no reset may turn the clock back

    def _run(self, check, *args):
        self.assertIsNotNone(self.workcell, "the harness set no workcell")
        t0 = self.workcell.sim_time_s()
        _assert_later(type(self).last_sim_time_s, t0, f"the checks before {check.__name__}")
        type(self).measured = dict(type(self).measured, **{check.__name__: check(self.workcell, *args)})
        type(self).last_sim_time_s = self.workcell.sim_time_s()
        _assert_later(t0, type(self).last_sim_time_s, check.__name__)

    def test_reset(self):
        self._run(check_reset, self.limits)

    def test_reset_missing_object(self):
        self._run(check_reset_missing_object, self.limits)

    def test_reset_replaces_scene(self):
        self._run(check_reset_replaces_scene, self.world_models, self.limits)

    def test_world_T_base(self):
        self._run(check_world_T_base, self.limits)

    def test_sim_time(self):
        self._run(check_sim_time, self.limits)

    def test_sensors(self):
        self._run(check_sensors, self.limits)

    def test_execute(self):
        self._run(check_execute, self.limits)

    def test_execute_contacts(self):
        self._run(check_execute_contacts, self.limits)

    def test_invalid_trajectories(self):
        self._run(check_invalid_trajectories, self.limits)

    def test_gripper(self):
        self._run(check_gripper, self.limits)
