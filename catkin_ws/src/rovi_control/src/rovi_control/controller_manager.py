"""Load controllers by their type key and run them once per physics step.

A type key ``"<package>/<ClassName>"`` names the class ``ClassName`` in the Python module
``<package>.<class_name>`` (snake case), e.g. ``ur5_controllers/JointPositionController`` ->
``ur5_controllers.joint_position_controller.JointPositionController``. This is the plugin table: no registry to keep
in sync. The ``type`` key is required; everything else in a controller's namespace goes to its ``init``.
"""
import importlib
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


class ControllerManager:
    """Owns the loaded controllers of one hardware interface and updates the running ones in load order."""

    def __init__(self, hardware):
        self._hw = hardware
        self._controllers = {}
        self._running = []

    def load(self, name, config):
        """Construct and initialise controller ``name`` from its namespace ``config`` (a dict with ``type``)."""
        if name in self._controllers:
            raise ControllerError(f"controller '{name}' is already loaded")
        config = dict(config)
        if "type" not in config:
            raise ControllerError(f"controller '{name}': no 'type' key in its configuration")
        cls = controller_class(config.pop("type"))
        controller = cls(name)
        if not controller.init(self._hw, config):
            raise ControllerError(f"controller '{name}' failed to initialise: {controller.message}")
        self._controllers[name] = controller
        return controller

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
