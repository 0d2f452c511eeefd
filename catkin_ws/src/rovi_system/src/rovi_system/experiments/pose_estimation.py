"""pose_estimation: the report's Monte Carlo evaluation of the pose estimators (report §4.1.2, §4.2.2; spec §6.4).

Protocol. Random milk poses in the pick area (x in x_range_m, y in y_range_m, yaw uniform in [-pi, pi)) on the pick
pad of the standard workcell (table, obstacles, robot at home), rendered in process with bullet_sim's sensors:
  * ransac: the clean Kinect cloud is rendered once per pose and transformed to the world frame; each iteration adds
    zero-mean isotropic Gaussian noise of sigma (0, 4, ..., 20 mm) to every point and runs rovi_vision's depth
    estimator (preprocessing included in the timing);
  * linemod: the top camera image is rendered once per pose; each iteration adds Gaussian noise of sigma
    (0, 30, ..., 180 intensity levels of 255) and runs rovi_vision.rgb's LineMod detector.
Empty scenes (no object) get the same noise draws; any pose they return is a false pose.

Metrics per sigma: binary graspable (found and xy error <= graspable_xy_m, over all trials), found rate, mean and
standard deviation of e_x and e_y, sigma_theta (yaw error modulo the milk's 180-degree symmetry), ADD-S at
add_s_fraction of the model diameter, run time (wall median/mean and CPU median). Errors are estimate - truth.

Output in --out: rows.csv (one row per trial, flushed as it is produced), summary.json (the table beside the
original's numbers of spec §6.4, the targets, the resolved config, seed, software version and machine load) and
scatter plots like the report's Figs. 18 and 20. The same seed gives the same rows (timing columns aside).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from ros_utils.params import ConfigError, load_config, to_dict
from ros_utils import transforms as tf
from rovi_system.stats import wilson_interval
from rovi_system.trial_log import TrialLog
from rovi_system.experiments.common import software_version

METHODS = ("ransac", "linemod")
EMPTY_POSE = -1  # the pose index of empty-scene rows

ROW_FIELDS = [
    "method", "sigma", "sigma_unit", "pose", "iteration", "empty", "x_m", "y_m", "yaw_rad", "found", "status",
    "x_est_m", "y_est_m", "z_est_m", "yaw_est_rad", "e_x_mm", "e_y_mm", "e_xy_mm", "e_z_mm", "e_yaw_deg", "tilt_deg",
    "add_s_mm", "add_s_ok", "graspable", "false_pose", "score", "rmse_mm", "noise_est_mm", "wall_s", "cpu_s", "reason",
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
    sigma_theta_deg_at_0: Optional[float] = None
    median_time_s: Optional[float] = None
    false_poses_on_empty: int = 0


@dataclasses.dataclass
class MethodConfig:
    sigmas: List[float]
    sigma_unit: str
    poses: int
    iterations: int
    reference: Reference
    targets: Targets
    params: dict = dataclasses.field(default_factory=dict)   # estimator parameters (see each method)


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

    def validate(self):
        for name in ("x_range_m", "y_range_m"):
            lo, hi = getattr(self, name)
            if not lo <= hi:
                raise ValueError(f"'{name}' must be [lo, hi] with lo <= hi, got {getattr(self, name)}")
        if self.graspable_xy_m <= 0 or self.add_s_fraction <= 0:
            raise ValueError("'graspable_xy_m' and 'add_s_fraction' must be positive")
        if self.empty_scenes < 0:
            raise ValueError(f"'empty_scenes' must be >= 0, got {self.empty_scenes}")
        for name in METHODS:
            m = getattr(self, name)
            if m.poses < 1 or m.iterations < 1 or not m.sigmas or min(m.sigmas) < 0:
                raise ValueError(f"'{name}': poses and iterations must be >= 1 and sigmas non-negative")

    def method(self, name: str) -> MethodConfig:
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
    import yaml

    path = Path(path or default_config_path())
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except FileNotFoundError as error:
        raise ConfigError(f"{path}: no such file") from error
    return load_config(PoseEstimationConfig, data, str(path))


# --- metrics -----------------------------------------------------------------------------------------------------

def model_diameter_m(model_xyz: np.ndarray) -> float:
    """Largest distance between two model points (over the convex hull's vertices)."""
    from scipy.spatial import ConvexHull

    pts = np.asarray(model_xyz, float)
    hull = pts[ConvexHull(pts).vertices]
    d = np.linalg.norm(hull[:, None, :] - hull[None, :, :], axis=2)
    return float(d.max())


def add_s_m(model_xyz: np.ndarray, world_T_est: np.ndarray, world_T_true: np.ndarray, tree=None) -> float:
    """ADD-S: mean over the model points at the true pose of the distance to the nearest model point at the
    estimated pose (symmetry-aware average distance, Hinterstoisser et al. 2012)."""
    from scipy.spatial import cKDTree

    est = model_xyz @ world_T_est[:3, :3].T + world_T_est[:3, 3]
    true = model_xyz @ world_T_true[:3, :3].T + world_T_true[:3, 3]
    tree = cKDTree(est) if tree is None else tree
    return float(tree.query(true)[0].mean())


def yaw_error_rad(yaw_est_rad: float, yaw_true_rad: float, symmetry_order: int) -> float:
    """Signed yaw error estimate - truth modulo 2 pi / symmetry_order, in [-period/2, period/2)."""
    period = 2.0 * math.pi / max(1, symmetry_order)
    return (yaw_est_rad - yaw_true_rad + period / 2.0) % period - period / 2.0


def random_poses(config: PoseEstimationConfig, count: int, seed: int) -> np.ndarray:
    """(count, 3) x, y, yaw in the pick area (seeded)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    return np.column_stack([rng.uniform(*config.x_range_m, count), rng.uniform(*config.y_range_m, count),
                            rng.uniform(-math.pi, math.pi, count)])


def noise_rng(seed: int, pose: int, sigma_index: int, iteration: int) -> np.random.Generator:
    """The generator of one trial's noise: independent of the trial order."""
    return np.random.default_rng(np.random.SeedSequence([seed, 1, pose + 1, sigma_index, iteration]))


def summarise(rows: List[dict], sigmas, config: PoseEstimationConfig, method: MethodConfig) -> dict:
    """The results table: one entry per sigma, the empty scenes, the reference and the targets."""
    table = []
    for sigma in sigmas:
        trials = [r for r in rows if r["sigma"] == sigma and not r["empty"]]
        if not trials:
            continue
        found = [r for r in trials if r["found"]]
        n = len(trials)
        grasp = sum(r["graspable"] for r in trials)
        lo, hi = wilson_interval(grasp, n)

        def stat(key, fn):
            values = np.array([r[key] for r in found], float)
            return float(fn(values)) if len(values) > 1 else None

        walls = np.array([r["wall_s"] for r in trials], float)
        cpus = np.array([r["cpu_s"] for r in trials], float)
        table.append({
            "sigma": sigma, "trials": n, "found_pct": 100.0 * len(found) / n, "binary_pct": 100.0 * grasp / n,
            "binary_wilson95_pct": [100.0 * lo, 100.0 * hi],
            "mean_e_x_mm": stat("e_x_mm", np.mean), "sigma_x_mm": stat("e_x_mm", lambda v: v.std(ddof=1)),
            "mean_e_y_mm": stat("e_y_mm", np.mean), "sigma_y_mm": stat("e_y_mm", lambda v: v.std(ddof=1)),
            "median_e_xy_mm": stat("e_xy_mm", np.median), "max_e_xy_mm": stat("e_xy_mm", np.max),
            "sigma_theta_deg": stat("e_yaw_deg", lambda v: v.std(ddof=1)),
            "median_abs_e_theta_deg": stat("e_yaw_deg", lambda v: np.median(np.abs(v))),
            "add_s_pct": 100.0 * sum(r["add_s_ok"] for r in trials) / n,
            "median_wall_s": float(np.median(walls)), "mean_wall_s": float(walls.mean()),
            "median_cpu_s": float(np.median(cpus)), "mean_cpu_s": float(cpus.mean()),
        })
    empty = [r for r in rows if r["empty"]]
    empty_summary = {"trials": len(empty), "false_poses": sum(r["false_pose"] for r in empty),
                     "by_sigma": {str(s): sum(r["false_pose"] for r in empty if r["sigma"] == s) for s in sigmas}}
    ref = method.reference
    reference = [{"sigma": s, "binary_pct": b, "mean_time_s": t} for s, b, t in
                 zip(ref.sigmas, ref.binary_pct, ref.mean_time_s)]
    checks = []
    by_sigma = {e["sigma"]: e for e in table}
    for sigma_max, pct in method.targets.binary:
        for e in table:
            if e["sigma"] <= sigma_max:
                checks.append({"target": f"binary >= {pct} % at sigma {e['sigma']} (<= {sigma_max})",
                               "value": e["binary_pct"], "met": e["binary_pct"] >= pct})
    if method.targets.sigma_theta_deg_at_0 is not None and 0 in by_sigma:
        v = by_sigma[0]["sigma_theta_deg"]
        checks.append({"target": f"sigma_theta <= {method.targets.sigma_theta_deg_at_0} deg at sigma 0",
                       "value": v, "met": v is not None and v <= method.targets.sigma_theta_deg_at_0})
    if method.targets.median_time_s is not None:
        for e in table:
            checks.append({"target": f"median wall time <= {method.targets.median_time_s} s at sigma {e['sigma']}",
                           "value": e["median_wall_s"], "met": e["median_wall_s"] <= method.targets.median_time_s,
                           "median_cpu_s": e["median_cpu_s"]})
    if empty:
        checks.append({"target": f"<= {method.targets.false_poses_on_empty} false poses on empty scenes",
                       "value": empty_summary["false_poses"],
                       "met": empty_summary["false_poses"] <= method.targets.false_poses_on_empty})
    return {"table": table, "empty_scenes": empty_summary, "reference_original": reference, "targets": checks,
            "all_targets_met": all(c["met"] for c in checks)}


# --- scenes and estimators ----------------------------------------------------------------------------------------

class SimScene:
    """The standard workcell in bullet_sim (DIRECT) with its sensor suite; the object is placed statically (no
    physics steps), so its ground truth is exact."""

    def __init__(self, config: PoseEstimationConfig):
        import rovi_models
        from bullet_sim.sensors import SensorRigConfig, SensorSuite
        from bullet_sim.simulator import Simulator, load_workcell

        world = rovi_models.load_world()
        if config.with_robot:
            self.sim = load_workcell(physics={"obstacles": True, "objects": False}, world=world)
        else:
            self.sim = Simulator({"obstacles": True, "objects": False}, None, None, world=world)
        self.suite = SensorSuite(self.sim.client_id, SensorRigConfig.from_world(world))
        self.world_T_optical = self.suite.kinect.world_T_optical
        self.name = config.model_name
        self.model_type = config.model_type
        self.sim.spawn_model(self.name, config.model_type, tf.make_transform((0.0, 0.0, -1.0)), static=True)
        self._present = True
        self.z_m = config.z_m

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

    def kinect_cloud_world(self) -> np.ndarray:
        """The clean Kinect cloud in the world frame, (N, 3) float32 with NaN where nothing was hit."""
        from bullet_sim.sensors import transform_points

        points = self.suite.render_kinect().points_optical.reshape(-1, 3).astype(np.float64)
        return transform_points(self.world_T_optical, points).astype(np.float32)

    def camera_bgr(self) -> np.ndarray:
        rgb = np.asarray(self.suite.render_camera().rgb)
        if rgb.dtype != np.uint8:
            rgb = np.clip(np.round(rgb * 255.0 if rgb.max() <= 1.0 else rgb), 0, 255).astype(np.uint8)
        return np.ascontiguousarray(rgb[..., 2::-1])

    def close(self):
        self.sim.close()


class RansacMethod:
    """rovi_vision's depth estimator on the Kinect cloud with Gaussian point noise of sigma [mm]."""

    def __init__(self, config: PoseEstimationConfig, params: dict, seed: int):
        import rovi_vision as rv

        self.params = load_config(rv.DepthPoseParams, dict(params), "ransac.params")
        self.params.ransac.seed = seed
        self.estimator = rv.PoseEstimator(self.params)
        self.estimator.prepare(config.model_name)
        self.model_name = config.model_name
        self.model_xyz = np.asarray(self.estimator.model_source.model_cloud(config.model_name), float)

    def observe(self, scene: SimScene):
        return scene.kinect_cloud_world()

    def estimate(self, clean, sigma: float, rng: np.random.Generator):
        cloud = clean if sigma == 0 else clean + rng.normal(0.0, sigma / 1000.0, clean.shape).astype(np.float32)
        wall0, cpu0 = time.perf_counter(), time.process_time()
        est = self.estimator.estimate(cloud, self.model_name)
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        return dict(found=est.found, status=est.status, reason=est.reason, world_T_obj=est.world_T_obj,
                    score=est.fitness, rmse_mm=1000.0 * est.inlier_rmse_m, noise_est_mm=1000.0 * est.noise_sigma_m,
                    wall_s=wall, cpu_s=cpu)


class LinemodMethod:
    """rovi_vision.rgb's LineMod detector on the top camera image with Gaussian noise of sigma [0..255]."""

    def __init__(self, config: PoseEstimationConfig, params: dict, seed: int):
        try:
            from rovi_vision import rgb
        except ImportError as error:
            raise RuntimeError(f"the linemod method needs rovi_vision.rgb, which cannot be imported: {error}") from error
        import rovi_models

        self.rgb = rgb
        p = dict(params)
        folder = Path(os.path.expanduser(p.pop("template_folder", "~/.cache/rovi_vision/templates/milk_online")))
        pyramid = tuple(p.pop("t_pyramid", (4, 2)))
        # The milk's print is not 180-degree symmetric: the templates must cover the full circle of yaws.
        full_circle = bool(p.pop("full_circle", True))
        grid_overrides = dict(p.pop("grid", {}))
        grid = rgb.GridParams.full_circle(**grid_overrides) if full_circle else rgb.GridParams(**grid_overrides)
        detector_params = load_config(rgb.DetectorParams, dict(p.pop("detector", {})), "linemod.params.detector")
        if p:
            raise ConfigError(f"linemod.params: unknown key(s) {sorted(p)}; valid: template_folder, t_pyramid, "
                              f"full_circle, grid, detector")
        obj = rgb.object_model(config.model_name)
        camera = rgb.top_camera()
        key = rgb.cache_key("online", grid, camera, obj)
        scene = rgb.PybulletWorkcellCamera(camera, obj)
        try:
            templates = rgb.cached_templates(folder, key, lambda: rgb.generate_online(scene, obj, grid))
        finally:
            scene.close()
        self.params = detector_params
        self.grid = grid
        self.model = rgb.LinemodTrainer(rgb.TrainerParams(t_pyramid=pyramid)).train(templates)
        self.detector = None  # built in prepare(), with the experiment scene's own background
        self.model_xyz = np.asarray(rovi_models.model_cloud(config.model_name), float)

    def prepare(self, scene: SimScene):
        """The detector's background image is the empty experiment scene (with the robot when it is in the
        scene): the template generator's scene has no robot, whose arm the top camera sees."""
        scene.place(None)
        self.detector = self.rgb.LinemodDetector(self.model, self.params, background_bgr=scene.camera_bgr())

    def observe(self, scene: SimScene):
        return scene.camera_bgr()

    def estimate(self, clean, sigma: float, rng: np.random.Generator):
        image = clean
        if sigma > 0:
            image = np.clip(clean.astype(np.float64) + rng.normal(0.0, sigma, clean.shape), 0, 255).astype(np.uint8)
        wall0, cpu0 = time.perf_counter(), time.process_time()
        est = self.detector.estimate_pose(image)
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        return dict(found=est.found, status="found" if est.found else "not_found", reason=est.reason,
                    world_T_obj=est.world_T_obj, score=est.score, rmse_mm=math.nan, noise_est_mm=math.nan,
                    wall_s=wall, cpu_s=cpu)


def _make_method(name, config, params, seed):
    return {"ransac": RansacMethod, "linemod": LinemodMethod}[name](config, params, seed)


# --- the run -------------------------------------------------------------------------------------------------------

def _row(method, config, sigma, pose, iteration, truth, result, model_xyz, diameter_m, tree_cache):
    found = bool(result["found"])
    T = np.asarray(result["world_T_obj"], float)
    row = {k: "" for k in ROW_FIELDS}
    row.update(method=method.name, sigma=sigma, sigma_unit=method.unit, pose=pose, iteration=iteration,
               empty=int(truth is None), found=int(found), status=result["status"],
               reason=result["reason"].replace("\n", " "), score=result["score"], rmse_mm=result["rmse_mm"],
               noise_est_mm=result["noise_est_mm"], wall_s=result["wall_s"], cpu_s=result["cpu_s"])
    if truth is not None:
        row.update(x_m=truth[0, 3], y_m=truth[1, 3], yaw_rad=tf.yaw_of(truth))
    if found:
        row.update(x_est_m=T[0, 3], y_est_m=T[1, 3], z_est_m=T[2, 3], yaw_est_rad=tf.yaw_of(T),
                   tilt_deg=math.degrees(math.acos(max(-1.0, min(1.0, T[2, 2])))))
    graspable = add_ok = False
    if truth is not None and found:
        e = (T[:3, 3] - truth[:3, 3]) * 1000.0
        e_xy = math.hypot(e[0], e[1])
        e_yaw = math.degrees(yaw_error_rad(tf.yaw_of(T), tf.yaw_of(truth), config.symmetry_order))
        add = add_s_m(model_xyz, T, truth)
        graspable = e_xy <= config.graspable_xy_m * 1000.0
        add_ok = add <= config.add_s_fraction * diameter_m
        row.update(e_x_mm=e[0], e_y_mm=e[1], e_xy_mm=e_xy, e_z_mm=e[2], e_yaw_deg=e_yaw, add_s_mm=add * 1000.0)
    row.update(graspable=int(graspable), add_s_ok=int(add_ok), false_pose=int(truth is None and found))
    return row



def run(config: PoseEstimationConfig, method_name: str, out_dir, seed: int, *, poses: Optional[int] = None,
        iterations: Optional[int] = None, sigmas: Optional[List[float]] = None, empty_scenes: Optional[int] = None,
        with_plots: bool = True, progress=None) -> dict:
    """Run the Monte Carlo for one method, write rows.csv, summary.json and plots to out_dir; return the summary."""
    mc = config.method(method_name)
    poses = mc.poses if poses is None else poses
    iterations = mc.iterations if iterations is None else iterations
    sigmas = list(mc.sigmas if sigmas is None else sigmas)
    empty_scenes = config.empty_scenes if empty_scenes is None else empty_scenes
    if poses < 1 or iterations < 1 or not sigmas or min(sigmas) < 0 or empty_scenes < 0:
        raise ConfigError("poses and iterations must be >= 1, sigmas non-empty and >= 0, empty scenes >= 0")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    log = TrialLog(out / "rows.csv", ROW_FIELDS)
    load_before = os.getloadavg()
    t_start = time.perf_counter()
    scene = SimScene(config)
    try:
        method = _make_method(method_name, config, mc.params, seed)
        method.name, method.unit = method_name, mc.sigma_unit
        if hasattr(method, "prepare"):
            method.prepare(scene)
        model_xyz = method.model_xyz
        if len(model_xyz) > 4000:  # ADD-S on an evenly thinned model cloud
            model_xyz = model_xyz[np.random.default_rng(0).permutation(len(model_xyz))[:4000]]
        diameter_m = model_diameter_m(method.model_xyz)
        rows = []
        cases = [(i, p) for i, p in enumerate(random_poses(config, poses, seed))]
        cases += [(EMPTY_POSE, None)] if empty_scenes else []
        for pose_index, pose in cases:
            truth = None if pose is None else scene.place(*pose)
            if pose is None:
                scene.place(None)
            clean = method.observe(scene)
            n_iter = empty_scenes if pose is None else iterations
            for k, sigma in enumerate(sigmas):
                for it in range(n_iter):
                    result = method.estimate(clean, sigma, noise_rng(seed, pose_index, k, it))
                    row = _row(method, config, sigma, pose_index, it, truth, result, model_xyz, diameter_m, None)
                    log.append(row)
                    rows.append(row)
                if progress:
                    progress(pose_index, sigma, rows)
    finally:
        scene.close()
    summary = summarise(rows, sigmas, config, mc)
    summary.update(
        method=method_name, seed=seed, poses=poses, iterations=iterations, sigmas=sigmas, sigma_unit=mc.sigma_unit,
        empty_scenes_per_sigma=empty_scenes, model_diameter_m=diameter_m, add_s_threshold_m=config.add_s_fraction *
        diameter_m, run_time_s=time.perf_counter() - t_start, load_average_before=list(load_before),
        load_average_after=list(os.getloadavg()), cpu_count=os.cpu_count(), software_version=software_version(),
        config=to_dict(config), estimator_params=_estimator_params(method))
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=_json_default))
    if with_plots:
        plot(rows, sigmas, mc.sigma_unit, method_name, out, config.graspable_xy_m)
    return summary


def _estimator_params(method):
    params = getattr(method, "params", None)
    return to_dict(params) if dataclasses.is_dataclass(params) else None


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def plot(rows, sigmas, unit, method_name, out: Path, graspable_xy_m: float):
    """Figs. 18/20 style: the x/y error scatter per sigma with the graspable circle, and binary/time against sigma."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(sigmas)
    cols = min(n, 4)
    fig, axes = plt.subplots(int(math.ceil(n / cols)), cols, figsize=(3.2 * cols, 3.2 * math.ceil(n / cols)),
                             squeeze=False)
    r_mm = graspable_xy_m * 1000.0
    for ax, sigma in zip(axes.flat, sigmas):
        pts = [(r["e_x_mm"], r["e_y_mm"]) for r in rows if r["sigma"] == sigma and not r["empty"] and r["found"]]
        if pts:
            e = np.array(pts, float)
            ax.scatter(e[:, 0], e[:, 1], s=6, alpha=0.6)
        ax.add_patch(plt.Circle((0, 0), r_mm, fill=False, ls="--", color="k"))
        ax.set_xlim(-2 * r_mm, 2 * r_mm)
        ax.set_ylim(-2 * r_mm, 2 * r_mm)
        ax.set_aspect("equal")
        ax.set_title(f"sigma = {sigma:g} {unit}")
        ax.set_xlabel("e_x [mm]")
        ax.set_ylabel("e_y [mm]")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(f"{method_name}: position error (estimate - truth); dashed: graspable {r_mm:g} mm")
    fig.tight_layout()
    fig.savefig(out / "scatter_xy.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    for sigma in sigmas:
        e = [r["e_yaw_deg"] for r in rows if r["sigma"] == sigma and not r["empty"] and r["found"]]
        axes[0].scatter([sigma] * len(e), e, s=6, alpha=0.5, color="C0")
    axes[0].set_xlabel(f"sigma [{unit}]")
    axes[0].set_ylabel("yaw error mod symmetry [deg]")
    binary = [100.0 * np.mean([r["graspable"] for r in rows if r["sigma"] == s and not r["empty"]]) for s in sigmas]
    axes[1].plot(sigmas, binary, "o-")
    axes[1].set_ylim(0, 105)
    axes[1].set_xlabel(f"sigma [{unit}]")
    axes[1].set_ylabel("binary graspable [%]")
    walls = [[r["wall_s"] for r in rows if r["sigma"] == s and not r["empty"]] for s in sigmas]
    axes[2].boxplot(walls)
    axes[2].set_xticks(range(1, len(sigmas) + 1), [f"{s:g}" for s in sigmas])
    axes[2].set_xlabel(f"sigma [{unit}]")
    axes[2].set_ylabel("run time [s]")
    fig.tight_layout()
    fig.savefig(out / "yaw_binary_time.png", dpi=110)
    plt.close(fig)


def _print_table(summary):
    print(f"{summary['method']}: {summary['poses']} poses x {summary['iterations']} iterations, seed {summary['seed']}")
    print(f"{'sigma':>6} {'binary%':>8} {'found%':>7} {'sx mm':>7} {'sy mm':>7} {'sth deg':>8} {'ADD-S%':>7} "
          f"{'med s':>7} {'cpu s':>7}")
    for e in summary["table"]:
        def f(v, w=7, d=2):
            return f"{v:{w}.{d}f}" if v is not None else " " * (w - 1) + "-"
        print(f"{e['sigma']:>6g} {f(e['binary_pct'], 8, 1)} {f(e['found_pct'], 7, 1)} {f(e['sigma_x_mm'])} "
              f"{f(e['sigma_y_mm'])} {f(e['sigma_theta_deg'], 8)} {f(e['add_s_pct'], 7, 1)} "
              f"{f(e['median_wall_s'], 7, 3)} {f(e['median_cpu_s'], 7, 3)}")
    es = summary["empty_scenes"]
    print(f"empty scenes: {es['false_poses']} false poses in {es['trials']} trials")
    for c in summary["targets"]:
        print(f"  [{'ok' if c['met'] else 'MISSED'}] {c['target']}: {c['value']}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="pose_estimation", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--method", required=True, choices=METHODS, help="estimator to evaluate")
    parser.add_argument("--out", required=True, type=Path, help="output folder (created; rows.csv must not exist)")
    parser.add_argument("--seed", type=int, default=0, help="seed of poses, noise and RANSAC (default 0)")
    parser.add_argument("--poses", type=int, default=None, help="random object poses (default: the config's)")
    parser.add_argument("--iterations", type=int, default=None, help="noise draws per pose and sigma")
    parser.add_argument("--sigmas", type=float, nargs="+", default=None,
                        help="noise levels (mm for ransac, intensity 0..255 for linemod; default: the config's)")
    parser.add_argument("--empty-scenes", type=int, default=None, help="empty-scene draws per sigma (default 20)")
    parser.add_argument("--config", type=Path, default=None, help=f"experiment YAML (default {default_config_path()})")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    args = parser.parse_args(argv)
    if args.seed < 0:
        parser.error("--seed must be >= 0")
    try:
        config = load_experiment_config(args.config)
        summary = run(config, args.method, args.out, args.seed, poses=args.poses, iterations=args.iterations,
                      sigmas=args.sigmas, empty_scenes=args.empty_scenes, with_plots=not args.no_plots,
                      progress=lambda p, s, rows: print(f"pose {p} sigma {s:g}: {len(rows)} rows", flush=True))
    except (ConfigError, FileExistsError, RuntimeError) as error:
        print(f"pose_estimation: {error}", file=sys.stderr)
        return 2
    _print_table(summary)
    print(f"results in {args.out}")
    return 0 if summary["all_targets_met"] else 1
