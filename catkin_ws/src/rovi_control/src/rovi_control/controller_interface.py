"""The controller base class: a guarded init -> starting -> update ... -> stopping lifecycle (as ros_control).

A controller implements ``_init(handles, config)``, ``_starting(t_s)``, ``_update(t_s, dt_s)`` and ``_stopping(t_s)``.
The public ``init/starting/update/stopping`` methods keep the state machine: a controller that failed to initialise
cannot start, and ``update`` does nothing unless the controller is running.

Commands from other threads go through a :class:`CommandBuffer` that ``update`` reads once per cycle.

Each controller declares its own ROS interface in ``ros_interface`` ("<module>:<factory>", imported only when a
ROS node asks for it with :func:`ros_interface_factory`), so a simulator or driver attaches interfaces without
knowing the controller types.
"""
import enum
import importlib
import threading
from dataclasses import dataclass
from typing import Callable

from ros_utils.params import load_config

from .exceptions import ControllerError
from .hardware import EFFORT_INTERFACE, JointGroup


class ControllerState(enum.Enum):
    CONSTRUCTED = "constructed"
    INITIALIZED = "initialized"
    RUNNING = "running"
    STOPPED = "stopped"
    FAILED = "failed"


class CommandBuffer:
    """A lock-protected double buffer: writers ``write()`` from any thread; the control loop ``read()``s once per cycle.

    ``read()`` returns ``(value, is_new)``: the latest written value and whether it arrived since the last read.
    The lock is held only for a reference swap, so a writer never blocks the loop for long.

    Every write gets a sequence number (``write`` returns it; 1, 2, ... in the order the loop sees them) and
    ``current_seq`` is the number of the value the loop read last, so a writer can tell whether the loop has taken
    its command (``current_seq == seq``), not yet (``<``) or a later one (``>``). ``reset`` counts as a write.
    """

    def __init__(self, initial=None):
        self._lock = threading.Lock()
        self._pending = None
        self._has_pending = False
        self._current = initial
        self._seq = 0               # the last sequence number handed out
        self._pending_seq = 0
        self.current_seq = 0        # the sequence number of the value returned by the last read

    def write(self, value):
        """Queue ``value`` (replacing an unread one); returns its sequence number."""
        with self._lock:
            self._seq += 1
            self._pending = value
            self._pending_seq = self._seq
            self._has_pending = True
            return self._seq

    @property
    def has_pending(self):
        """True when a value was written since the last read (a plain attribute read, for the loop's fast path)."""
        return self._has_pending

    def read(self):
        if not self._has_pending:          # a plain attribute read: no lock on the fast path
            return self._current, False
        with self._lock:
            self._current, self._pending = self._pending, None
            self.current_seq = self._pending_seq
            self._has_pending = False
        return self._current, True

    def reset(self, value=None):
        """Drop any unread value and make ``value`` current, under a new sequence number (earlier writers see
        that they were superseded)."""
        with self._lock:
            self._seq += 1
            self._pending, self._has_pending, self._current = None, False, value
            self.current_seq = self._pending_seq = self._seq


class Controller:
    """Base class of in-loop controllers.

    Subclasses set ``interface`` (the hardware interface they need) and implement the underscore methods.
    ``_init`` returns ``(ok, message)``; every method but ``_init`` runs in the physics thread.
    """
    interface = EFFORT_INTERFACE
    # "<module>:<factory>" of this controller's ROS adapter: factory(controller, ControllerContext); None: none
    ros_interface = None
    # whether the controller commands its joints (two running controllers may not claim one joint); a controller
    # that only reads them (JointStateController) sets False
    claims_joints = True

    def __init__(self, name):
        self.name = name
        self.state = ControllerState.CONSTRUCTED
        self.message = ""

    # --- lifecycle (public, guarded) --------------------------------------------------------------------------
    def init(self, hardware, config):
        """Take the joint handles and read ``config`` (this controller's namespace). Returns True on success."""
        if self.state is not ControllerState.CONSTRUCTED:
            raise ControllerError(f"{self.name}: init called twice")
        if self.interface not in hardware.interfaces:
            ok, msg = False, f"needs the '{self.interface}' interface, the hardware offers {list(hardware.interfaces)}"
        else:
            try:
                ok, msg = self._init(hardware, dict(config))
            except (ControllerError, ValueError, KeyError, TypeError) as e:
                ok, msg = False, str(e)
        self.message = msg if not ok else ""
        self.state = ControllerState.INITIALIZED if ok else ControllerState.FAILED
        return ok

    def starting(self, t_s):
        if self.state not in (ControllerState.INITIALIZED, ControllerState.STOPPED):
            raise ControllerError(f"{self.name}: cannot start a controller in state '{self.state.value}'"
                                  + (f" ({self.message})" if self.message else ""))
        self._starting(t_s)
        self.state = ControllerState.RUNNING

    def update(self, t_s, dt_s):
        if self.state is ControllerState.RUNNING:
            self._update(t_s, dt_s)

    def stopping(self, t_s):
        if self.state is ControllerState.RUNNING:
            self._stopping(t_s)
            self.state = ControllerState.STOPPED

    @property
    def running(self):
        return self.state is ControllerState.RUNNING

    def claimed_joints(self):
        """The joints this controller commands (ros_control's claimed resources)."""
        return list(getattr(self, "joint_names", ())) if self.claims_joints else []

    def _load_joints(self, config_type, config, hardware):
        """For ``_init``: load ``config`` into ``config_type`` (a dataclass with ``joint_names``), keep it as
        ``self.config`` and take its joints' handles as ``self._g`` (a JointGroup). Returns the config."""
        self.config = load_config(config_type, config, self.name)
        self.joint_names = list(self.config.joint_names)
        self._g = JointGroup([hardware.handle(j) for j in self.joint_names])
        return self.config

    # --- to implement -----------------------------------------------------------------------------------------
    def _init(self, hardware, config):
        raise NotImplementedError

    def _starting(self, t_s):
        pass

    def _update(self, t_s, dt_s):
        raise NotImplementedError

    def _stopping(self, t_s):
        pass


@dataclass(frozen=True)
class ControllerContext:
    """What a controller's ROS interface may use of the loop that runs the controller."""
    now_s: Callable[[], float]          # the controllers' clock (sim time) [s]


def ros_interface_factory(controller):
    """The factory named by ``controller.ros_interface`` (imported now), or None if the controller declares none."""
    spec = getattr(type(controller), "ros_interface", None)
    if not spec:
        return None
    module_name, sep, attr = str(spec).partition(":")
    if not sep or not module_name or not attr:
        raise ControllerError(f"{type(controller).__name__}.ros_interface must be '<module>:<factory>', got {spec!r}")
    try:
        factory = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as e:
        raise ControllerError(f"{type(controller).__name__}.ros_interface {spec!r}: {e}") from e
    if not callable(factory):
        raise ControllerError(f"{type(controller).__name__}.ros_interface {spec!r} is not callable")
    return factory


def pop_known(config, defaults, where):
    """Return {key: config.get(key, default)} for ``defaults`` and raise ValueError on any unknown key."""
    unknown = set(config) - set(defaults)
    if unknown:
        raise ValueError(f"{where}: unknown parameter(s) {sorted(unknown)}; known: {sorted(defaults)}")
    return {k: config.get(k, v) for k, v in defaults.items()}
