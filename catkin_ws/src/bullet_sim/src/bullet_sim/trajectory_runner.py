"""TrajectoryRunner: sends one joint trajectory to the arm controller, steps the simulator until the goal is done,
and measures the execution (tracking error, effort ratio, saturation, contacts with watched models).

The one way to execute a trajectory in process: the pick-and-place backend and the experiments use it, so they
send the same samples and measure the same way. It never resets the world; callers do.
"""
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from .config import ARM_CONTROLLER
from .queries import TimedContact

NO_RESULT = -100        # the goal never finished (ur5_controllers.trajectory.PREEMPTED, the cancel's code)


@dataclass
class RunResult:
    """What one execution did. ``error_code`` is the control_msgs code of the goal (0 = success); contacts are
    those of the robot with each watched model, checked every ``check_every_steps`` physics steps."""
    success: bool
    error_code: int
    message: str
    duration_s: float                   # sim time from the command to the goal's end
    max_tracking_error_rad: float       # max over joints and cycles of |q_desired - q|
    max_effort_ratio: float             # max over joints and steps of |effort| / URDF effort limit
    saturated_cycles: int               # joint-cycles with the effort clamped during the run
    contacts: List[TimedContact] = field(default_factory=list)
    contact_steps: Dict[str, int] = field(default_factory=dict)          # checks with a contact, per watched model
    max_penetration_m: Dict[str, float] = field(default_factory=dict)    # per watched model (0: none)
    contact_links: Dict[str, List[str]] = field(default_factory=dict)    # robot links in contact, touched models


class TrajectoryRunner:
    """Executes joint trajectories on ``sim`` through its trajectory controller ``controller``.

    Args:
        sim: a bullet_sim.Simulator with a robot.
        controller: the name of a ur5_controllers.JointPositionController loaded in ``sim``.
        sample_dt_s: spacing of the samples sent to the controller when ``run`` resamples [s].
        check_every_steps: physics steps between checks of the goal and of the contacts (the effort is read every
            step).
    """

    def __init__(self, sim, controller: str = ARM_CONTROLLER, sample_dt_s: float = 0.01, check_every_steps: int = 1):
        if int(check_every_steps) < 1:
            raise ValueError(f"TrajectoryRunner: check_every_steps must be >= 1, got {check_every_steps!r}")
        if not float(sample_dt_s) > 0.0:
            raise ValueError(f"TrajectoryRunner: sample_dt_s must be > 0, got {sample_dt_s!r}")
        self.sim = sim
        self.arm = sim.controller(controller)
        self.sample_dt_s = float(sample_dt_s)
        self.check_every_steps = int(check_every_steps)
        hw = sim.hardware
        self._index = np.array([hw.joint_names.index(n) for n in self.arm.joint_names])
        self.effort_limit = np.array([hw.handle(n).limits.effort for n in self.arm.joint_names])
        self.robot = sim.config.robot_name

    def run(self, t_s, q_rad, qd_rad_s, qdd_rad_s2=None, *, watch_models: Sequence[str] = (),
            goal_tolerance_rad: Optional[float] = None, timeout_margin_s: float = 3.0, resample: bool = True,
            on_steps: Optional[Callable[[int], None]] = None) -> RunResult:
        """Run joint samples (``t_s`` from the start, the arm's joint order) from the arm's current state.

        ``resample``: send ``ur5_controllers.trajectory.resample_for_controller`` of the samples (else as given).
        ``goal_tolerance_rad``: one goal tolerance for every joint (None: the controller's). The goal is cancelled
        ``timeout_margin_s`` after its end plus the controller's goal_time. ``on_steps(n)`` is called after every
        ``n`` physics steps the runner makes.
        """
        from ur5_controllers.trajectory import resample_for_controller

        sim, arm, k = self.sim, self.arm, self.check_every_steps
        watch = list(watch_models)
        for model in watch:
            sim.model_type(model)                   # raises ModelError naming an unknown model
        t, Q, V = np.asarray(t_s, dtype=float), np.asarray(q_rad, dtype=float), np.asarray(qd_rad_s, dtype=float)
        A = None if qdd_rad_s2 is None else np.asarray(qdd_rad_s2, dtype=float)
        if resample:
            t, Q, V, A = resample_for_controller(t, Q, V, A, self.sample_dt_s)
        tolerance = None if goal_tolerance_rad is None else np.full(len(arm.joint_names), float(goal_tolerance_rad))
        goal = arm.make_goal(arm.validate_trajectory(arm.joint_names, t, Q, V, () if A is None else A),
                             goal_tolerance=tolerance)
        saturation_before = int(np.sum(arm.saturation_count))
        t0 = sim.time_s
        deadline = t0 + float(t[-1]) + arm.config.goal_time + float(timeout_margin_s)
        result = RunResult(False, NO_RESULT, "", 0.0, 0.0, 0.0, 0, contact_steps={m: 0 for m in watch},
                           max_penetration_m={m: 0.0 for m in watch})
        links = {}
        effort, index, limit = sim.hardware.effort, self._index, self.effort_limit
        ratio = 0.0
        arm.command_trajectory(goal)
        while not goal.done.is_set():
            if sim.time_s > deadline:
                goal.cancel()                       # the controller finishes it as PREEMPTED on its next cycle
                sim.step(1)
                if on_steps is not None:
                    on_steps(1)
                break
            for _ in range(k):
                sim.step(1)
                ratio = max(ratio, float(np.max(np.abs(effort[index]) / limit)))
            if on_steps is not None:
                on_steps(k)
            self._check_contacts(watch, result, links)
        code = int(goal.error_code) if goal.error_code is not None else NO_RESULT
        result.success = code == 0
        result.error_code = code
        result.message = goal.error_string or ("" if result.success else
                                               f"trajectory not finished within {deadline - t0:.2f} s")
        result.duration_s = sim.time_s - t0
        result.max_tracking_error_rad = float(goal.max_error)
        result.max_effort_ratio = ratio
        result.saturated_cycles = int(np.sum(arm.saturation_count)) - saturation_before
        result.contact_links = {m: sorted(v) for m, v in links.items()}
        return result

    def _check_contacts(self, watch, result, links):
        t_s = self.sim.time_s
        for model in watch:
            points = self.sim.contacts(self.robot, model)
            if not points:
                continue
            result.contact_steps[model] += 1
            result.max_penetration_m[model] = max(result.max_penetration_m[model], max(-p.distance_m for p in points))
            links.setdefault(model, set()).update(p.link_a for p in points)
            result.contacts.extend(TimedContact(p.model_a, p.link_a, p.model_b, p.link_b, p.distance_m,
                                                p.normal_force_n, p.position_world, t_s) for p in points)
