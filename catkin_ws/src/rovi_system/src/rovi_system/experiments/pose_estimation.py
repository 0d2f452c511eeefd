"""pose_estimation: the report's Monte Carlo evaluation of the pose estimators (report §4.1.2, §4.2.2; spec §6.4).

Protocol. Random milk poses in the pick area (x in x_range_m, y in y_range_m, yaw uniform in [-pi, pi)) on the pick
pad of the standard workcell (table, obstacles, robot at home), rendered in process with bullet_sim's sensors:
  * ransac: the clean Kinect cloud is rendered once per pose and transformed to the world frame; each iteration adds
    zero-mean isotropic Gaussian noise of sigma (0, 4, ..., 20 mm) to every point and runs rovi_vision's depth
    estimator (preprocessing included in the timing); with ``ransac.noise_model: kinect`` (--noise-model) the
    noise is bullet_sim's Kinect model instead: sigma on each pixel's depth (along its ray), optionally with
    dropout (kinect_dropout_ratio) and extra noise at depth edges (kinect_edge_sigma_m);
  * linemod: the top camera image is rendered once per pose; each iteration adds Gaussian noise of sigma
    (0, 30, ..., 180 intensity levels of 255) and runs rovi_vision.rgb's LineMod detector.
Empty scenes (no object) get the same noise draws; any pose they return is a false pose.

Metrics per sigma: binary graspable (found and xy error <= graspable_xy_m, over all trials), found rate, mean and
standard deviation of e_x and e_y, sigma_theta (yaw error modulo the milk's 180-degree symmetry), ADD-S at
add_s_fraction of the model diameter, run time (wall median/mean and CPU median). Errors are estimate - truth.

Output in --out (experiments/runner.py): trials.csv (one row per estimate, appended as each pose's trials end;
a runner trial is one pose with all its sigmas and iterations, the empty scenes the last), summary.json (the table
beside the original's numbers of spec §6.4, the targets, the resolved config, seed, software version and machine
load) and scatter plots like the report's Figs. 18 and 20. The same seed gives the same rows (timing columns
aside). --quick: 3 poses x 2 iterations, two sigmas, 2 empty scenes.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path
from typing import List, Optional, Tuple

import numpy as np
import yaml

from ros_utils import transforms as tf
from ros_utils.params import ConfigError, load_yaml_config, to_dict
from rovi_system.experiments import runner
from rovi_system.experiments.pose_estimation_metrics import (add_s_m, format_table, model_diameter_m, noise_rng,
                                                             parse_row, plot, random_poses, summarise)

METHODS = ("ransac", "linemod")
EMPTY_POSE = -1  # the pose index of empty-scene rows

ROW_FIELDS = [
    "method", "sigma", "sigma_unit", "pose", "iteration", "empty", "x_m", "y_m", "yaw_rad", "found", "status",
    "x_est_m", "y_est_m", "z_est_m", "yaw_est_rad", "e_x_mm", "e_y_mm", "e_xy_mm", "e_z_mm", "e_yaw_deg", "tilt_deg",
    "add_s_mm", "add_s_ok", "graspable", "false_pose", "score", "rmse_mm", "noise_est_mm", "wall_s", "cpu_s", "reason",
    # --baseline-params: the baseline estimator on the same observation (empty without it)
    "baseline_found", "baseline_e_x_mm", "baseline_e_y_mm", "baseline_cpu_s",
]


@dataclasses.dataclass
class Reference:
    """The original's results (spec §6.4): binary [%] and mean run time [s] per sigma."""

    sigmas: List[float]
    binary_pct: List[float]
    mean_time_s: List[Optional[float]]
    sigma_x_mm: List[Optional[float]] = dataclasses.field(default_factory=list)
    sigma_y_mm: List[Optional[float]] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Targets:
    """Our targets: binary at or above binary_pct for sigma <= each sigma_max; sigma_theta and median time."""

    binary: List[List[float]]            # [[sigma_max, binary_pct], ...]
    bias_mm: List[List[float]] = dataclasses.field(default_factory=list)  # [[sigma_max, |mean e_x|, |mean e_y|]]
    sigma_theta_deg_at_0: Optional[float] = None
    median_time_s: Optional[float] = None
    false_poses_on_empty: int = 0


NOISE_MODELS = ("isotropic", "kinect")


@dataclasses.dataclass
class MethodConfig:
    sigmas: List[float]
    sigma_unit: str
    poses: int
    iterations: int
    reference: Reference
    targets: Targets
    params: dict = dataclasses.field(default_factory=dict)   # estimator parameters (see each method)
    # ransac: overrides of params for a baseline estimator run on the same observations (--baseline-params; None: none)
    baseline_params: Optional[dict] = None
    # ransac only: "isotropic" (sigma on every coordinate, the report's protocol) or "kinect" (bullet_sim's
    # Kinect model: sigma on depth, i.e. along each pixel's ray, plus the dropout and edge noise below).
    noise_model: str = "isotropic"
    kinect_dropout_ratio: float = 0.0      # kinect model: share of the valid pixels lost, [0, 1)
    kinect_edge_sigma_m: float = 0.0       # kinect model: extra depth sigma where the clean depth jumps [m]

    def validate_noise(self, name: str):
        if self.noise_model not in NOISE_MODELS:
            raise ValueError(f"'{name}.noise_model' must be one of {list(NOISE_MODELS)}, got {self.noise_model!r}")
        if name != "ransac" and self.noise_model != "isotropic":
            raise ValueError(f"'{name}.noise_model': only ransac has a Kinect noise model")
        if not (math.isfinite(self.kinect_dropout_ratio) and 0.0 <= self.kinect_dropout_ratio < 1.0):
            raise ValueError(f"'{name}.kinect_dropout_ratio' must be in [0, 1), got {self.kinect_dropout_ratio!r}")
        if not (math.isfinite(self.kinect_edge_sigma_m) and self.kinect_edge_sigma_m >= 0.0):
            raise ValueError(f"'{name}.kinect_edge_sigma_m' must be >= 0, got {self.kinect_edge_sigma_m!r}")
        if self.noise_model == "isotropic" and (self.kinect_dropout_ratio or self.kinect_edge_sigma_m):
            raise ValueError(f"'{name}': kinect_dropout_ratio and kinect_edge_sigma_m need noise_model 'kinect'")


@dataclasses.dataclass
class PoseEstimationConfig:
    model_name: str
    model_type: str
    x_range_m: Tuple[float, float]
    y_range_m: Tuple[float, float]
    z_m: float
    symmetry_order: int
    graspable_xy_m: float
    add_s_fraction: float
    empty_scenes: int
    with_robot: bool
    ransac: MethodConfig
    linemod: MethodConfig
    method: str = "ransac"      # the estimator evaluated (--method)

    def validate(self):
        if self.method not in METHODS:
            raise ValueError(f"'method' must be one of {list(METHODS)}, got {self.method!r}")
        for name in ("x_range_m", "y_range_m"):
            lo, hi = getattr(self, name)
            if not lo <= hi:
                raise ValueError(f"'{name}' must be [lo, hi] with lo <= hi, got {getattr(self, name)}")
        if self.graspable_xy_m <= 0 or self.add_s_fraction <= 0:
            raise ValueError("'graspable_xy_m' and 'add_s_fraction' must be positive")
        if self.symmetry_order < 0:
            raise ValueError(f"'symmetry_order' must be >= 0 (0: rotationally symmetric), got {self.symmetry_order}")
        if self.empty_scenes < 0:
            raise ValueError(f"'empty_scenes' must be >= 0, got {self.empty_scenes}")
        for name in METHODS:
            m = getattr(self, name)
            if m.poses < 1 or m.iterations < 1 or not m.sigmas or min(m.sigmas) < 0:
                raise ValueError(f"'{name}': poses and iterations must be >= 1 and sigmas non-negative")
            m.validate_noise(name)

    def method_config(self, name: Optional[str] = None) -> MethodConfig:
        """The settings of method ``name`` (default: the evaluated one)."""
        name = self.method if name is None else name
        if name not in METHODS:
            raise ConfigError(f"unknown method {name!r}; methods are {list(METHODS)}")
        return getattr(self, name)


def default_config_path() -> Path:
    """config/experiments/pose_estimation.yaml of rovi_system (source or install space)."""
    try:
        import rospkg

        return Path(rospkg.RosPack().get_path("rovi_system")) / "config" / "experiments" / "pose_estimation.yaml"
    except Exception:  # rospkg missing or package not on ROS_PACKAGE_PATH: the source tree
        return Path(__file__).resolve().parents[3] / "config" / "experiments" / "pose_estimation.yaml"


def load_experiment_config(path=None) -> PoseEstimationConfig:
    return load_yaml_config(PoseEstimationConfig, Path(path or default_config_path()))


# --- the scene and the estimators --------------------------------------------------------------------------------

class Scene:
    """The standard workcell through bullet_sim's door (Simulator, DIRECT, and its SensorSuite); the object is
    placed statically (no physics steps), so its ground truth is exact."""

    def __init__(self, config: PoseEstimationConfig):
        import rovi_models
        from bullet_sim.sensors import SensorRigConfig, SensorSuite
        from bullet_sim.simulator import Simulator, load_workcell

        world = rovi_models.load_world()
        physics = {"obstacles": True, "objects": False}
        self.sim = (load_workcell(physics=physics, world=world) if config.with_robot
                    else Simulator(physics, None, None, world=world))
        self.suite = SensorSuite(self.sim.client_id, SensorRigConfig.from_world(world))
        self.name, self.model_type, self.z_m = config.model_name, config.model_type, config.z_m
        self.sim.spawn_model(self.name, self.model_type, tf.make_transform((0.0, 0.0, -1.0)), static=True)
        self._present = True

    def place(self, x_m: Optional[float], y_m: float = 0.0, yaw_rad: float = 0.0) -> Optional[np.ndarray]:
        """Put the object at (x, y, yaw) on the pad, or remove it (x None); the true world_T_obj (or None)."""
        if x_m is None:
            if self._present:
                self.sim.delete_model(self.name)
                self._present = False
            return None
        T = tf.make_transform((x_m, y_m, self.z_m), rpy=(0.0, 0.0, yaw_rad))
        if not self._present:
            self.sim.spawn_model(self.name, self.model_type, T, static=True)
            self._present = True
        self.sim.set_model_state(self.name, T)
        return self.sim.get_model_state(self.name)[0]

    def observe(self, method: str) -> np.ndarray:
        """ransac: the clean world-frame Kinect cloud, one row per pixel (NaN where nothing was hit), so that
        the noise draws do not depend on the scene; linemod: the top camera's BGR image."""
        if method == "ransac":
            return self.suite.kinect_cloud_world(keep_invalid=True)
        return np.ascontiguousarray(np.asarray(self.suite.camera_rgb())[..., 2::-1])

    def close(self):
        self.sim.close()


def noisy(method: str, clean: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """The clean observation with zero-mean Gaussian noise: sigma in mm on every point coordinate (ransac) or in
    intensity levels on every channel (linemod, clipped to 0..255)."""
    if sigma == 0:
        return clean
    if method == "ransac":
        return clean + rng.normal(0.0, sigma / 1000.0, clean.shape).astype(np.float32)
    return np.clip(clean.astype(np.float64) + rng.normal(0.0, sigma, clean.shape), 0, 255).astype(np.uint8)


class KinectDepthNoise:
    """bullet_sim's Kinect noise model (bullet_sim.sensors.KinectNoise: Gaussian on depth, extra Gaussian at depth
    edges, dropout; no disparity quantisation, whose steps would add to sigma) on the clean world-frame cloud of
    one row per pixel: the depth of each pixel is perturbed and its point moved along its ray."""

    def __init__(self, world_T_optical: np.ndarray, focal_px: float, shape_px: Tuple[int, int],
                 dropout_ratio: float, edge_sigma_m: float):
        self.optical_T_world = tf.invert(np.asarray(world_T_optical, float))
        self.world_T_optical = np.asarray(world_T_optical, float)
        self.focal_px, self.shape_px = float(focal_px), tuple(shape_px)
        self.dropout_ratio, self.edge_sigma_m = float(dropout_ratio), float(edge_sigma_m)

    def apply(self, clean_world: np.ndarray, sigma_m: float, rng: np.random.Generator) -> np.ndarray:
        from bullet_sim.sensors import KinectNoise
        from bullet_sim.sensors.config import KinectNoiseConfig

        config = KinectNoiseConfig(enabled=True, depth_sigma_m=sigma_m, quantise=False, seed=int(rng.integers(2**32)),
                                   dropout_ratio=self.dropout_ratio, edge_sigma_m=self.edge_sigma_m)
        optical = clean_world.astype(np.float64) @ self.optical_T_world[:3, :3].T + self.optical_T_world[:3, 3]
        depth = optical[:, 2].reshape(self.shape_px)
        noisy_depth = KinectNoise(config, self.focal_px).apply(depth).reshape(-1).astype(np.float64)
        with np.errstate(invalid="ignore", divide="ignore"):
            optical *= (noisy_depth / optical[:, 2])[:, None]
        return (optical @ self.world_T_optical[:3, :3].T + self.world_T_optical[:3, 3]).astype(np.float32)


def depth_noise(config: PoseEstimationConfig, scene: Scene) -> Optional[KinectDepthNoise]:
    """The Kinect noise model of the evaluated method, or None for the isotropic one."""
    mc = config.method_config()
    if mc.noise_model != "kinect":
        return None
    kinect = scene.suite.kinect
    return KinectDepthNoise(kinect.world_T_optical, kinect.intrinsics.fx,
                            (kinect.intrinsics.height, kinect.intrinsics.width), mc.kinect_dropout_ratio,
                            mc.kinect_edge_sigma_m)


@dataclasses.dataclass
class Context:
    scene: Scene
    estimator: object           # rovi_vision.estimators.DepthEstimator or LinemodEstimator
    seed: int
    poses: np.ndarray           # (poses, 3) x, y, yaw
    model_xyz: np.ndarray       # the (thinned) model cloud for ADD-S
    diameter_m: float
    estimator_params: Optional[dict]
    depth_noise: Optional[KinectDepthNoise] = None   # ransac's Kinect noise model (None: isotropic)
    baseline: Optional[object] = None                # --baseline-params: the baseline DepthEstimator

    def close(self):
        self.scene.close()


def make_estimator(config: PoseEstimationConfig, seed: int, overrides: Optional[dict] = None):
    """The evaluated estimator from the method's ``params`` (with ``overrides`` merged over them: the baseline's;
    rovi_vision.estimators); ransac seeded with seed."""
    from rovi_vision import estimators

    params = merged(dict(config.method_config().params), overrides or {})
    if config.method == "ransac":
        estimator = estimators.DepthEstimator.from_overrides(params, where="ransac.params")
        estimator.params[0].ransac.seed = seed
        return estimator
    return estimators.LinemodEstimator.from_overrides(params, "linemod.params")


def setup(config: PoseEstimationConfig, args: argparse.Namespace, out_dir: Path) -> Context:
    mc = config.method_config()
    scene = Scene(config)
    try:
        estimator = make_estimator(config, args.seed)
        if config.method == "linemod":
            # The detector's background is the empty experiment scene (with the robot when it is in the scene):
            # the template generator's scene has no robot, whose arm the top camera sees.
            scene.place(None)
            detector = estimator.detector(config.model_name, background_bgr=scene.observe("linemod"))
            params = to_dict(detector.params)
            import rovi_models

            full_model = np.asarray(rovi_models.model_cloud(config.model_name), float)
        else:
            import rovi_vision

            estimator.prepare(config.model_name)  # the model's descriptors before the first trial's timing
            params = rovi_vision.params_to_dict(estimator.params[0])
            full_model = estimator.model_cloud(config.model_name)
            if mc.baseline_params is not None:
                baseline = make_estimator(config, args.seed, mc.baseline_params)
                baseline.prepare(config.model_name)
    except BaseException:
        scene.close()
        raise
    model_xyz = full_model
    if len(model_xyz) > 4000:  # ADD-S on an evenly thinned model cloud
        model_xyz = model_xyz[np.random.default_rng(0).permutation(len(model_xyz))[:4000]]
    return Context(scene, estimator, args.seed, random_poses(config, mc.poses, args.seed), model_xyz,
                   model_diameter_m(full_model), params, depth_noise(config, scene),
                   baseline if mc.baseline_params is not None and config.method == "ransac" else None)


def plan(config: PoseEstimationConfig, args: argparse.Namespace) -> List[dict]:
    """One trial per pose (all its sigmas and iterations), then the empty scenes (pose -1) if any."""
    poses = list(range(config.method_config().poses)) + ([EMPTY_POSE] if config.empty_scenes else [])
    return [{"trial": i, "pose": p} for i, p in enumerate(poses)]


def trial(ctx: Context, config: PoseEstimationConfig, key: dict) -> List[dict]:
    mc = config.method_config()
    pose_index = int(key["pose"])
    truth = None if pose_index == EMPTY_POSE else ctx.scene.place(*ctx.poses[pose_index])
    if truth is None:
        ctx.scene.place(None)
    clean = ctx.scene.observe(config.method)
    n_iter = config.empty_scenes if truth is None else mc.iterations
    rows = []
    for k, sigma in enumerate(mc.sigmas):
        for it in range(n_iter):
            rng = noise_rng(ctx.seed, pose_index, k, it)
            observation = (noisy(config.method, clean, sigma, rng) if ctx.depth_noise is None
                           else ctx.depth_noise.apply(clean, sigma / 1000.0, rng))
            if ctx.baseline is None:
                result = ctx.estimator.estimate(observation, config.model_name)
                rows.append(_row(config, sigma, pose_index, it, truth, result, ctx))
                continue
            # the A/B: both on the same observation, which one goes first alternating (caches, turbo, load)
            pair = (ctx.estimator, ctx.baseline) if it % 2 == 0 else (ctx.baseline, ctx.estimator)
            first, second = (e.estimate(observation, config.model_name) for e in pair)
            result, base = (first, second) if it % 2 == 0 else (second, first)
            row = _row(config, sigma, pose_index, it, truth, result, ctx)
            row.update(baseline_found=int(bool(base.found)), baseline_cpu_s=base.cpu_s)
            if truth is not None and base.found:
                e = (np.asarray(base.world_T_obj, float)[:2, 3] - truth[:2, 3]) * 1000.0
                row.update(baseline_e_x_mm=e[0], baseline_e_y_mm=e[1])
            rows.append(row)
    return rows


def _row(config, sigma, pose, iteration, truth, result, ctx: Context) -> dict:
    import rovi_vision

    found = bool(result.found)
    T = np.asarray(result.world_T_obj, float)
    row = {k: "" for k in ROW_FIELDS}
    row.update(method=config.method, sigma=sigma, sigma_unit=config.method_config().sigma_unit, pose=pose,
               iteration=iteration, empty=int(truth is None), found=int(found), status=result.status.name,
               reason=result.reason.replace("\n", " "), score=result.score, rmse_mm=1000.0 * result.rmse_m,
               noise_est_mm=1000.0 * result.noise_sigma_m, wall_s=result.runtime_s, cpu_s=result.cpu_s)
    if truth is not None:
        row.update(x_m=truth[0, 3], y_m=truth[1, 3], yaw_rad=tf.yaw_of(truth))
    if found:
        row.update(x_est_m=T[0, 3], y_est_m=T[1, 3], z_est_m=T[2, 3], yaw_est_rad=tf.yaw_of(T),
                   tilt_deg=math.degrees(math.acos(max(-1.0, min(1.0, T[2, 2])))))
    graspable = add_ok = False
    if truth is not None and found:
        e = (T[:3, 3] - truth[:3, 3]) * 1000.0
        e_xy = math.hypot(e[0], e[1])
        e_yaw = math.degrees(rovi_vision.yaw_error(tf.yaw_of(T), tf.yaw_of(truth), config.symmetry_order))
        add = add_s_m(ctx.model_xyz, T, truth)
        graspable = e_xy <= config.graspable_xy_m * 1000.0
        add_ok = add <= config.add_s_fraction * ctx.diameter_m
        row.update(e_x_mm=e[0], e_y_mm=e[1], e_xy_mm=e_xy, e_z_mm=e[2], e_yaw_deg=e_yaw, add_s_mm=add * 1000.0)
    row.update(graspable=int(graspable), add_s_ok=int(add_ok), false_pose=int(truth is None and found))
    return row


# --- the runner's hooks -------------------------------------------------------------------------------------------

def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--method", required=True, choices=METHODS, help="estimator to evaluate")
    parser.add_argument("--poses", type=int, default=None, help="random object poses (default: the config's)")
    parser.add_argument("--iterations", type=int, default=None, help="noise draws per pose and sigma")
    parser.add_argument("--sigmas", type=float, nargs="+", default=None,
                        help="noise levels (mm for ransac, intensity 0..255 for linemod; default: the config's)")
    parser.add_argument("--empty-scenes", type=int, default=None, help="empty-scene draws per sigma (default 20)")
    parser.add_argument("--noise-model", choices=NOISE_MODELS, default=None,
                        help="ransac: isotropic (sigma on every coordinate, the report's) or kinect (sigma on depth, "
                             "with the config's kinect_dropout_ratio and kinect_edge_sigma_m)")
    parser.add_argument("--kinect-dropout-ratio", type=float, default=None,
                        help="kinect noise model: share of the valid pixels lost, [0, 1)")
    parser.add_argument("--kinect-edge-sigma-m", type=float, default=None,
                        help="kinect noise model: extra depth sigma at depth edges [m]")
    parser.add_argument("--baseline-params", type=_params_mapping, default=None, metavar="YAML",
                        help="ransac: also run a baseline estimator (the params with these overrides) on every same "
                             "observation, in alternating order, into the baseline_* columns: an A/B of accuracy "
                             "and CPU time under one load")
    parser.add_argument("--params", type=_params_mapping, default=None, metavar="YAML",
                        help="estimator parameter overrides, a YAML mapping merged key by key over the config's "
                             "(e.g. \"{icp: {method: point_to_plane}}\")")


def _params_mapping(text: str) -> dict:
    """--params: a YAML mapping (argparse reports the ArgumentTypeError as a usage error, exit 2)."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise argparse.ArgumentTypeError(f"not valid YAML ({error})") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"a YAML mapping of estimator parameters is needed, got {text!r}")
    return value


def merged(base: dict, overrides: dict) -> dict:
    """``overrides`` over ``base``, nested mappings merged key by key."""
    out = dict(base)
    for key, value in overrides.items():
        out[key] = merged(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def configure(config: PoseEstimationConfig, args: argparse.Namespace) -> PoseEstimationConfig:
    """--method, --quick, the protocol flags and --params into the config (validated by the runner)."""
    if args.seed < 0:
        raise ValueError("--seed must be >= 0")
    mc = config.method_config(args.method)
    quick = {"poses": 3, "iterations": 2, "sigmas": mc.sigmas[::max(1, len(mc.sigmas) // 2)][:2],
             "empty_scenes": 2} if args.quick else {}
    chosen = {name: getattr(args, name) if getattr(args, name) is not None else quick.get(name)
              for name in ("poses", "iterations", "sigmas", "empty_scenes")}
    for name in ("noise_model", "kinect_dropout_ratio", "kinect_edge_sigma_m"):
        chosen[name] = getattr(args, name, None)
    if getattr(args, "params", None):
        chosen["params"] = merged(mc.params, args.params)
    if getattr(args, "baseline_params", None) is not None:
        if args.method != "ransac":
            raise ValueError("--baseline-params is for --method ransac")
        chosen["baseline_params"] = args.baseline_params
    mc = dataclasses.replace(mc, **{k: (list(v) if k == "sigmas" else v) for k, v in chosen.items()
                                    if v is not None and k != "empty_scenes"})
    empty = config.empty_scenes if chosen["empty_scenes"] is None else chosen["empty_scenes"]
    return dataclasses.replace(config, method=args.method, empty_scenes=empty, **{args.method: mc})


def summarize(config: PoseEstimationConfig, rows: List[dict], meta: dict) -> dict:
    mc = config.method_config()
    summary = summarise([parse_row(r) for r in rows], mc.sigmas, config, mc)
    summary.update(method=config.method, poses=mc.poses, iterations=mc.iterations, sigmas=mc.sigmas,
                   sigma_unit=mc.sigma_unit, empty_scenes_per_sigma=config.empty_scenes, noise_model=mc.noise_model,
                   kinect_dropout_ratio=mc.kinect_dropout_ratio, kinect_edge_sigma_m=mc.kinect_edge_sigma_m)
    return summary


def finish(ctx: Context, config: PoseEstimationConfig, rows: List[dict], out_dir: Path) -> dict:
    return {"model_diameter_m": ctx.diameter_m, "add_s_threshold_m": config.add_s_fraction * ctx.diameter_m,
            "estimator_params": ctx.estimator_params}


def plots(config: PoseEstimationConfig, rows: List[dict], out_dir: Path) -> None:
    mc = config.method_config()
    plot([parse_row(r) for r in rows], mc.sigmas, mc.sigma_unit, config.method, Path(out_dir), config.graspable_xy_m)


EXPERIMENT = runner.Experiment(
    name="pose_estimation", description=__doc__, config_type=PoseEstimationConfig,
    config_path=default_config_path(), fieldnames=ROW_FIELDS, plan=plan, setup=setup, trial=trial,
    summarize=summarize, plots=plots, add_arguments=add_arguments, configure=configure, report=format_table,
    finish=finish)


def main(argv=None) -> int:
    return runner.main(EXPERIMENT, argv)
