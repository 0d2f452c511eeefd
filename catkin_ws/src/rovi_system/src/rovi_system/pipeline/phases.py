"""Phase bookkeeping: every phase is timed (wall and sim time), logged as start/success/failure events, and a
failing trial names its phase. Only an ``Exception`` fails a phase: KeyboardInterrupt (Ctrl-C, SIGTERM through the
runner), SystemExit and GeneratorExit pass through untouched, neither recorded nor turned into a PhaseFailure.
A phase's record also splits its wall time by what spent it (``ros_utils.wall_profile``: sim stepping, rendering,
planning, vision; the rest is "other")."""
from __future__ import annotations

import dataclasses
import time
from typing import Callable, Dict, List, Optional

from ros_utils import wall_profile

from .status import FailureReason, failure_code

#: The phases of one trial, in order.
PHASES = ("reset", "estimate_pose", "compute_grasp", "plan_pick", "execute_pick", "approach", "grasp",
          "verify_grasp", "lift", "compute_place", "plan_place", "execute_place", "place", "release", "retreat", "home")


@dataclasses.dataclass
class PhaseEvent:
    """One event of a phase: ``event`` is start, retry, success or failure."""
    trial: int
    phase: str
    event: str
    wall_s: float                 # wall time since the phase started (0 at start)
    sim_s: float                  # sim time since the phase started
    attempt: int
    message: str = ""


@dataclasses.dataclass
class PhaseRecord:
    phase: str
    success: bool
    wall_s: float
    sim_s: float
    attempts: int
    message: str = ""
    wall_by_category_s: Dict[str, float] = dataclasses.field(default_factory=dict)   # wall_profile.CATEGORIES


class PhaseFailure(Exception):
    """Ends a trial: the phase ran out of its attempts. ``reason`` is the failure's code (``status.failure_code``),
    ``message`` the text for people."""

    def __init__(self, phase: str, message: str, reason: str = ""):
        super().__init__(f"{phase}: {message}")
        self.phase = phase
        self.message = message
        self.reason = reason


class PhaseClock:
    """Context manager factory: ``with clock.phase("plan_pick") as p: ... p.retry(msg) ... p.fail(msg)``."""

    def __init__(self, trial: int, sim_time: Callable[[], float], sink: Optional[Callable[[PhaseEvent], None]] = None):
        self.trial = trial
        self._sim_time = sim_time
        self._sink = sink
        self.records: List[PhaseRecord] = []

    def emit(self, event: PhaseEvent) -> None:
        if self._sink is not None:
            self._sink(event)

    def phase(self, name: str) -> "_Phase":
        if name not in PHASES:
            raise ValueError(f"unknown phase {name!r}; phases: {PHASES}")
        return _Phase(self, name)


class _Phase:
    def __init__(self, clock: PhaseClock, name: str):
        self.clock = clock
        self.name = name
        self.attempt = 1
        self.message = ""

    def _elapsed(self):
        return time.perf_counter() - self._t0, self.clock._sim_time() - self._s0

    def __enter__(self) -> "_Phase":
        self._t0 = time.perf_counter()
        self._s0 = self.clock._sim_time()
        self._charged0 = wall_profile.totals()
        self.clock.emit(PhaseEvent(self.clock.trial, self.name, "start", 0.0, 0.0, 1))
        return self

    def retry(self, message: str) -> None:
        """Log a failed attempt and count the next one."""
        wall, sim = self._elapsed()
        self.clock.emit(PhaseEvent(self.clock.trial, self.name, "retry", wall, sim, self.attempt, message))
        self.attempt += 1

    def fail(self, message: str, reason: str = "") -> None:
        """End the trial in this phase; ``reason``: the failure's code (``status.failure_code``)."""
        raise PhaseFailure(self.name, message, reason)

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None and not issubclass(exc_type, Exception):
            return False      # Ctrl-C, SIGTERM, SystemExit, GeneratorExit: they stop the campaign, not this trial
        wall, sim = self._elapsed()
        charged = wall_profile.spent_since(self._charged0)
        if exc_type is None:
            self.clock.records.append(PhaseRecord(self.name, True, wall, sim, self.attempt, self.message, charged))
            self.clock.emit(PhaseEvent(self.clock.trial, self.name, "success", wall, sim, self.attempt, self.message))
            return False
        message = exc.message if isinstance(exc, PhaseFailure) else f"{exc_type.__name__}: {exc}"
        self.clock.records.append(PhaseRecord(self.name, False, wall, sim, self.attempt, message, charged))
        self.clock.emit(PhaseEvent(self.clock.trial, self.name, "failure", wall, sim, self.attempt, message))
        if not isinstance(exc, PhaseFailure):
            raise PhaseFailure(self.name, message, failure_code(FailureReason.EXCEPTION, exc_type.__name__)) from exc
        return False
