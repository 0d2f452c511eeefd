"""Width (position) mode of the WSG50 drive, as the real gripper does it: a jaw-gap set-point that ramps toward the
target at the commanded speed (accelerating and braking at ``acceleration_mps2``, as the WSG50's own acceleration
setting), and a PD on the gap error whose force is saturated at the commanded maximum.

    w_sp(t) -> target at ``speed``,   F = clip(kp (w_sp − w) + kd (ẇ_sp − ẇ), ±F_max)

The acceleration limit keeps the PD's demand smooth: the effort rate limit behind it (50 N/s) acts as a lag, and a
set-point that starts or stops at full speed in one step drives that loop into a limit cycle.

The force F is the per-jaw effort (positive opens, as in effort mode); it goes through a rate limit and the jaw
centring like an effort command. The rate limit is the drive's own, ``effort_rate_max_n_per_s`` here (1000 N/s), not
effort mode's 50 N/s: behind a PD that slow a limit acts as a 0.2 s lag on 0.45 kg jaws, and a move that starts
against the open stop's 10 N swings stop to stop for ever (measured with test/fake_gripper.py). The squeeze on a part
still builds up gently: the set-point runs into the part at the speed, so the force rises at kp · speed (50 N/s at
the defaults). Two outcomes, as ros_control's gripper_action_controller reports them:

- reached: the set-point has arrived at the target, the gap is within ``tolerance_m`` of it and its speed below
  ``reached_velocity_mps``;
- stalled: the gap speed stays below ``stall_velocity_mps`` while the force is saturated at F_max for
  ``stall_time_s`` (the jaws hold an object: the squeeze is F_max).

Plain Python floats: this runs in the physics loop every step.
"""
import math
from dataclasses import dataclass


@dataclass
class WidthControlConfig:
    """Gains, defaults and outcome thresholds of the width mode (SI units; the gap is the pad-to-pad distance)."""
    kp_n_per_m: float = 1000.0              # a 10 mm gap error asks for 10 N
    kd_n_s_per_m: float = 30.0              # with the jaws' 0.45 kg: well damped (the rate limit acts as a lag)
    default_speed_mps: float = 0.05         # the WSG50's default speed (50 mm/s); the range is 5..420 mm/s
    max_speed_mps: float = 0.42
    acceleration_mps2: float = 2.0          # of the set-point (the WSG50 allows 0.1..5 m/s²)
    default_force_n: float = 10.0           # workcell-spec 3.4: the grasp force per jaw
    effort_rate_max_n_per_s: float = 1000.0  # the drive's effort rate limit in width mode
    tolerance_m: float = 0.001              # |gap − target| for "reached" ...
    reached_velocity_mps: float = 0.01      # ... with the gap speed below this
    stall_velocity_mps: float = 0.002       # |gap speed| below this ...
    stall_time_s: float = 0.05              # ... for this long with the force saturated: "stalled"
    grasp_overtravel_m: float = 0.02        # grasp_part(width) aims this far inside the part (at least 2 F_max / kp,
                                            # so the PD saturates on the part and F_max squeezes it)

    def validate(self):
        positive = ("kp_n_per_m", "default_speed_mps", "max_speed_mps", "acceleration_mps2", "default_force_n",
                    "effort_rate_max_n_per_s", "tolerance_m", "reached_velocity_mps", "stall_velocity_mps")
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ValueError(f"width/{name} must be > 0, got {getattr(self, name)}")
        for name in ("kd_n_s_per_m", "stall_time_s", "grasp_overtravel_m"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"width/{name} must be >= 0, got {getattr(self, name)}")
        if self.default_speed_mps > self.max_speed_mps:
            raise ValueError(f"width/default_speed_mps {self.default_speed_mps} exceeds max_speed_mps "
                             f"{self.max_speed_mps}")


class WidthServo:
    """The width set-point ramp, the saturated PD and the reached/stalled detection for one width command."""

    def __init__(self, config: WidthControlConfig):
        self.config = config
        self._kp = float(config.kp_n_per_m)
        self._kd = float(config.kd_n_s_per_m)
        self.target_m = math.nan
        self.speed_mps = 0.0
        self.max_force_n = 0.0
        self.setpoint_m = math.nan
        self.setpoint_velocity_mps = 0.0
        self._accel = float(config.acceleration_mps2)
        self.reached = False
        self.stalled = False
        self._stall_s = 0.0

    def start(self, gap_m, target_m, speed_mps, max_force_n):
        """Begin a command from the measured gap (so a new command never jumps, even after a stall)."""
        self.target_m, self.speed_mps, self.max_force_n = float(target_m), float(speed_mps), float(max_force_n)
        self.setpoint_m = float(gap_m)
        self.setpoint_velocity_mps = 0.0
        self.reached = self.stalled = False
        self._stall_s = 0.0

    def force(self, gap_m, gap_velocity_mps, applied_n, dt_s):
        """The demanded per-jaw force [N] for this cycle; updates ``reached``/``stalled`` from the measured gap [m],
        its rate [m/s] and the force applied in the last cycle (after the rate limit)."""
        v_sp = self._ramp(dt_s)
        f_max = self.max_force_n
        f = self._kp * (self.setpoint_m - gap_m) + self._kd * (v_sp - gap_velocity_mps)
        saturated = f > f_max or f < -f_max
        if saturated:
            f = f_max if f > 0.0 else -f_max
        cfg = self.config
        if saturated and abs(applied_n) >= 0.99 * f_max and abs(gap_velocity_mps) < cfg.stall_velocity_mps:
            self._stall_s += dt_s
        else:
            self._stall_s = 0.0
        self.stalled = self._stall_s >= cfg.stall_time_s and self._stall_s > 0.0
        self.reached = (self.setpoint_m == self.target_m and abs(gap_m - self.target_m) <= cfg.tolerance_m
                        and abs(gap_velocity_mps) < cfg.reached_velocity_mps)
        return f

    def _ramp(self, dt_s):
        """Advance the set-point one cycle: toward the target at up to the speed, braking in time to stop on it."""
        remaining = self.target_m - self.setpoint_m
        v = self.setpoint_velocity_mps
        dv = self._accel * dt_s
        if abs(remaining) <= max(abs(v) * dt_s, 1e-12) and abs(v) <= dv:
            self.setpoint_m, self.setpoint_velocity_mps = self.target_m, 0.0     # arrived
            return 0.0
        # the fastest speed from which the set-point can still stop at the target
        v_stop = math.sqrt(2.0 * self._accel * abs(remaining))
        v_want = math.copysign(min(self.speed_mps, v_stop), remaining)
        v = min(max(v_want, v - dv), v + dv)
        step = v * dt_s
        if abs(step) >= abs(remaining):
            self.setpoint_m, self.setpoint_velocity_mps = self.target_m, 0.0
            return 0.0
        self.setpoint_m += step
        self.setpoint_velocity_mps = v
        return v
