"""planning_interpolation: the original's interpolation test (report §3.2, Table 3) on rovi_planner.

For each pick location, the 7 flange waypoints of workcell-spec §4.3 (start, orient, move down, pre-fork, fork,
pre-pick, pick) are joined by a linear trajectory (stops at every waypoint) and a rounded ("parabolic") one. The run
records, per pick location, start pose and method:
  * the duration (deterministic) against the report's Table 3, and the EE path length against the original's data;
  * planning times over the repetitions (mean, sd, median, min, max and the first call), measured around the Python
    call and inside the C++ core; the trials run in an order shuffled with the seed (trials.csv, one row each);
  * the joint trajectory through the analytic IK (nearest-solution rule from the home joints) and its maximum joint
    velocity against the UR5's limit (needs ur5_dynamics);
and writes CSV files, summary.json and plots to the output folder.

With ``execute`` (default on; --no-execute turns it off) every joint trajectory from the home start runs in
bullet_sim (in-process, bullet_sim.TrajectoryRunner) on the arm controller, in two scenes, each with the table and a
static bottle at the pick location: "original_no_obstacles", the original's own scene for this test (its launch file
spawns no obstacles), and "with_obstacles" (coffee can, mug, crate), which the original's test never had: the spec's
pre-fork and fork via points put the flange and the TCP inside the crate. It records the controller's tracking
error, the effort ratio (saturation) and the robot contacts with each model (after every physics step) in
execution.csv and summary.json. Before a trajectory runs it is swept through the scene's collision model; one that
touches anything is not executed (--execute-colliding: it is, labelled). The "original" starts are not executed:
their first joint state is not the home joints the sim starts from.

With ``feasibility_check`` (default on) a kinematic study (no dynamics) tells whether any joint trajectory through
the spec's waypoints could be executed: every IK solution of the start pose as q0 of the nearest-solution rule, each
conversion's status and its contacts with the table and each obstacle (feasibility.csv), the wrist centre's distance
from the base axis against d4 (the shoulder singularity, where the IK has no solution) and the waypoints inside an
obstacle (summary.json "feasibility"). --quick: 3 repetitions, no feasibility study, no variant.

Modules: config (dataclass, YAML), waypoints (poses, the two methods, IK branches), scene (kinematic sweeps through
bullet_sim), feasibility, execution, cases (the deterministic tables), report (the printed table), plots, experiment
(the runner hooks).
"""
from rovi_system.experiments import runner
from rovi_system.experiments.planning_interpolation import experiment as _experiment
from rovi_system.experiments.planning_interpolation.config import (CONFIG_PATH, METHODS, STARTS, VARIANT_LABEL,
                                                                   PlanningInterpolationConfig, default_config_path,
                                                                   load_config)
from rovi_system.experiments.planning_interpolation.feasibility import feasibility_study, joint_move_variant
from rovi_system.experiments.planning_interpolation.plots import write_plots
from rovi_system.experiments.planning_interpolation.report import report
from rovi_system.experiments.planning_interpolation.scene import (SweepScene, load_scene, pre_execution_check, sweep,
                                                                  waypoint_obstacle_report)
from rovi_system.experiments.planning_interpolation.waypoints import (home_base_T_ee, plan, start_candidates,
                                                                      start_pose, waypoints_base_T_ee,
                                                                      wrist_centre_radius_m)

EXPERIMENT = runner.Experiment(
    name="planning_interpolation", description=__doc__, config_type=PlanningInterpolationConfig,
    config_path=default_config_path(), fieldnames=_experiment.TRIAL_FIELDS, plan=_experiment.plan,
    setup=_experiment.setup, trial=_experiment.trial, summarize=_experiment.summarize, plots=write_plots,
    add_arguments=_experiment.add_arguments, configure=_experiment.configure, report=report,
    finish=_experiment.finish)


def main(argv=None) -> int:
    return runner.main(EXPERIMENT, argv)
