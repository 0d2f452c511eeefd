"""planning_sampling: the original's planning_moveit test (workcell-spec §6.1, report §3.3.2) on ur5_planner.

The bottle stands at each of the three pick locations among the three obstacles; from the home joints the planner
plans to the side grasp (TCP 0.1 above the object base, position box 1 mm, orientation (0.001, 0.001, 3.14) rad,
yaw free) with a 1 s limit. Every (planner, roadmap mode, location) runs ``iterations`` queries. For each query the
run records the status, the planning time, the joint and TCP path lengths and the duration of the time-optimal
trajectory at each acceleration limit, checks the limits on the sampled output, re-checks it for collisions and
computes the joint torques by inverse dynamics (ur5_dynamics). The first ``execute_per_case`` queries of every
case (--execute N, default 10) are run in bullet_sim on the arm controller (bullet_sim.TrajectoryRunner), with the
same table, obstacles and object: tracking error, effort ratio (saturation) and robot contacts per model. Writes
trials.csv, summary.json, the first queries' TCP paths (tcp_path_*.csv) and plots. --quick: RRTConnect, one query
per location.

Modules: config (dataclass, YAML, trials.csv columns), execution (SimExecutor, ExecutionMetrics; also used by
planning_interpolation), trial (scene, planner, one query), summary (statistics, targets, the printed table),
plots, experiment (flags and trial keys for the runner).
"""
from rovi_system.experiments import runner
from rovi_system.experiments.planning_sampling import experiment as _experiment
from rovi_system.experiments.planning_sampling import trial as _trial
from rovi_system.experiments.planning_sampling.config import (CONFIG_PATH, FIELDS, PlanningSamplingConfig,
                                                              default_config_path, load_config)
from rovi_system.experiments.planning_sampling.execution import ExecutionMetrics, SimExecutor
from rovi_system.experiments.planning_sampling.plots import write_plots
from rovi_system.experiments.planning_sampling.summary import read_trials, report, summarize

EXPERIMENT = runner.Experiment(
    name="planning_sampling", description=__doc__, config_type=PlanningSamplingConfig,
    config_path=default_config_path(), fieldnames=FIELDS, plan=_experiment.plan, setup=_trial.setup,
    trial=_trial.trial, summarize=summarize, plots=write_plots, add_arguments=_experiment.add_arguments,
    configure=_experiment.configure, report=report, manifest_ignore=("summarize_only",))


def main(argv=None) -> int:
    return runner.main(EXPERIMENT, argv)
