"""Load controllers by their type key and run them once per physics step.

A type key ``"<package>/<ClassName>"`` names the class ``ClassName`` in the Python module
``<package>.<class_name>`` (snake case), e.g. ``ur5_controllers/JointPositionController`` ->
``ur5_controllers.joint_position_controller.JointPositionController``. This is the plugin table: no registry to keep
in sync. The ``type`` key is required; everything else in a controller's namespace goes to its ``init``.

The manager changes only in the thread that runs ``update`` (or between two of its calls): a ROS layer
(``rovi_control.ros_controller_manager``) hands load/unload/switch to the loop. Switching follows ros_control's
controller_manager: stop, then start, in one cycle; STRICT fails (changing nothing) on any bad name, BEST_EFFORT
skips those; a switch that would leave two running controllers claiming one joint fails either way.
"""
import importlib
import pkgutil
import re

from .controller_interface import Controller
from .exceptions import ControllerError

_TYPE_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)/([A-Z][A-Za-z0-9]*)$")


def controller_class(type_key):
    """Resolve a type key to its Controller subclass, or raise ControllerError saying why not."""
    m = _TYPE_RE.match(str(type_key))
    if not m:
        raise ControllerError(f"controller type '{type_key}' is not of the form '<package>/<ClassName>'")
    package, cls_name = m.groups()
    module_name = package + "." + re.sub(r"(?<!^)(?=[A-Z])", "_", cls_name).lower()
    try:
        module = importlib.import_module(module_name)
    except ImportError as e:
        raise ControllerError(f"controller type '{type_key}': cannot import {module_name} ({e})") from e
    cls = getattr(module, cls_name, None)
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise ControllerError(f"controller type '{type_key}': {module_name} has no Controller class {cls_name}")
    return cls


def controller_types(packages):
    """The type keys of every Controller class in the given Python packages whose module is named after it
    (``<package>.<class_name>``), sorted. ROS adapter modules (``ros_*``) are not imported."""
    found = set()
    for package in packages:
        try:
            pkg = importlib.import_module(package)
        except ImportError:
            continue
        for info in pkgutil.iter_modules(getattr(pkg, "__path__", [])):
            if info.name.startswith(("ros_", "_")):
                continue
            try:
                module = importlib.import_module(f"{package}.{info.name}")
            except ImportError:
                continue
            for attr, cls in vars(module).items():
                if (isinstance(cls, type) and issubclass(cls, Controller) and cls is not Controller
                        and cls.__module__ == module.__name__
                        and re.sub(r"(?<!^)(?=[A-Z])", "_", attr).lower() == info.name):
                    found.add(f"{package}/{attr}")
    return sorted(found)


def reload_controller_modules(type_keys):
    """Re-import the modules of ``type_keys`` (after their source changed); raises ControllerError on failure."""
    for key in sorted(set(type_keys)):
        module = importlib.import_module(controller_class(key).__module__)
        try:
            importlib.reload(module)
        except Exception as e:        # a syntax error in the new source, say: report it, keep the old module
            raise ControllerError(f"reloading {module.__name__}: {e}") from e


BEST_EFFORT = 1        # controller_manager_msgs/SwitchController strictness
STRICT = 2


class ControllerManager:
    """Owns the loaded controllers of one hardware interface and updates the running ones in load order."""

    def __init__(self, hardware):
        self._hw = hardware
        self._controllers = {}
        self._types = {}             # name -> type key
        self._running = []

    def load(self, name, config):
        """Construct and initialise controller ``name`` from its namespace ``config`` (a dict with ``type``)."""
        if name in self._controllers:
            raise ControllerError(f"controller '{name}' is already loaded")
        config = dict(config)
        if "type" not in config:
            raise ControllerError(f"controller '{name}': no 'type' key in its configuration")
        type_key = config.pop("type")
        cls = controller_class(type_key)
        controller = cls(name)
        if not controller.init(self._hw, config):
            raise ControllerError(f"controller '{name}' failed to initialise: {controller.message}")
        self._controllers[name] = controller
        self._types[name] = str(type_key)
        return controller

    def unload(self, name):
        """Forget a stopped (or never started) controller; a running one must be stopped first."""
        c = self.get(name)
        if c in self._running:
            raise ControllerError(f"controller '{name}' is running: stop it before unloading it")
        del self._controllers[name]
        del self._types[name]

    def type_of(self, name):
        self.get(name)
        return self._types[name]

    def switch(self, start, stop, strictness, t_s):
        """Stop ``stop`` and then start ``start`` (names) in this cycle. Returns ``(ok, message)``; with STRICT
        nothing changes unless every name is loaded, every stop is running and every start is startable."""
        if strictness not in (BEST_EFFORT, STRICT):
            return False, f"strictness must be BEST_EFFORT ({BEST_EFFORT}) or STRICT ({STRICT}), got {strictness}"
        problems, to_stop, to_start = [], [], []
        for name in stop:
            c = self._controllers.get(name)
            if c is None:
                problems.append(f"cannot stop '{name}': not loaded")
            elif c not in self._running:
                problems.append(f"cannot stop '{name}': not running")
            elif c not in to_stop:
                to_stop.append(c)
        for name in start:
            c = self._controllers.get(name)
            if c is None:
                problems.append(f"cannot start '{name}': not loaded")
            elif c in self._running and c not in to_stop:
                problems.append(f"cannot start '{name}': already running")
            elif c.state.value == "failed":
                problems.append(f"cannot start '{name}': it failed to initialise")
            elif c not in to_start:
                to_start.append(c)
        if problems and strictness == STRICT:
            return False, "; ".join(problems)
        after = [c for c in self._running if c not in to_stop] + [c for c in to_start if c not in self._running
                                                                 or c in to_stop]
        owner = {}
        for c in after:
            for joint in c.claimed_joints():
                if joint in owner:
                    return False, (f"resource conflict: '{c.name}' and '{owner[joint]}' would both command "
                                   f"'{joint}'")
                owner[joint] = c.name
        self.stop([c.name for c in to_stop], t_s)
        self.start([c.name for c in to_start], t_s)
        return True, "; ".join(problems)

    def load_all(self, configs):
        """Load every ``{name: config}`` entry; returns the controllers in the given order."""
        return [self.load(name, cfg) for name, cfg in configs.items()]

    def start(self, names, t_s):
        for name in names:
            c = self.get(name)
            if c not in self._running:
                c.starting(t_s)
                self._running.append(c)

    def stop(self, names, t_s):
        for name in names:
            c = self.get(name)
            if c in self._running:
                c.stopping(t_s)
                self._running.remove(c)

    def restart_all(self, t_s):
        """Stop and start the running controllers (after a reset: their set-points follow the new state)."""
        running = list(self._running)
        for c in reversed(running):
            c.stopping(t_s)
        for c in running:
            c.starting(t_s)

    def get(self, name):
        try:
            return self._controllers[name]
        except KeyError:
            raise ControllerError(f"no controller '{name}' (loaded: {sorted(self._controllers)})") from None

    @property
    def names(self):
        return list(self._controllers)

    @property
    def running(self):
        return [c.name for c in self._running]

    def update(self, t_s, dt_s):
        for c in self._running:
            c._update(t_s, dt_s)
