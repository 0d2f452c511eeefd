"""ros_control's controller_manager services for a :class:`ControllerManager` (imports rospy: loaded only by a ROS
node, the simulator's or a fake-hardware loop's).

Under ``namespace`` (default ``controller_manager``, so ``/controller_manager/...`` for a node in the root
namespace), with controller_manager_msgs' types: ``list_controllers``, ``list_controller_types``,
``load_controller``, ``unload_controller``, ``switch_controller`` and ``reload_controller_libraries``.

- load: the controller's configuration is the node's ``~controllers/<name>`` parameter, else ``<name>`` in the node's
  namespace (where ros_control's spawner expects it, e.g. after ``rosparam load``), else the one it was first loaded
  with; a loaded controller is "initialized" (not running) and gets its ROS interface.
- unload: only a stopped controller; its ROS interface is taken down.
- switch: stop then start in one control cycle (see ``rovi_control.controller_manager``); strictness 0 means
  BEST_EFFORT (as ros_control, which warns); ``start_asap`` and ``timeout`` change nothing (the switch is immediate).
- reload_controller_libraries: re-imports the controllers' modules; with controllers loaded only if ``force_kill``
  (which stops and unloads them all first).

Every change runs in the control loop between two cycles (``call``), and one request at a time.
"""
import threading

import rospy
from controller_manager_msgs.msg import ControllerState, HardwareInterfaceResources
from controller_manager_msgs.srv import (ListControllers, ListControllersResponse, ListControllerTypes,
                                         ListControllerTypesResponse, LoadController, LoadControllerResponse,
                                         ReloadControllerLibraries, ReloadControllerLibrariesResponse,
                                         SwitchController, SwitchControllerResponse, UnloadController,
                                         UnloadControllerResponse)

from .controller_interface import ros_interface_factory
from .controller_manager import BEST_EFFORT, controller_types, reload_controller_modules
from .exceptions import ControllerError

# ros_control's names of the hardware interfaces, for claimed_resources
HARDWARE_INTERFACE_NAMES = {"effort": "hardware_interface::EffortJointInterface"}
READ_ONLY_INTERFACE_NAME = "hardware_interface::JointStateInterface"
BASE_CLASS = "rovi_control::Controller"


class ControllerManagerRos:
    """The six controller_manager services, and the ROS interfaces of the loaded controllers (``adapters``).

    ``call(fn)``: runs ``fn`` in the control loop between two cycles and returns its result (or raises);
    ``context``: the ControllerContext the controllers' ROS interfaces get; ``configs``: {name: config} the
    controllers were loaded with.
    """

    def __init__(self, manager, call, context, configs=None, namespace="controller_manager"):
        self._m = manager
        self._call = call
        self._context = context
        self._configs = {name: dict(cfg) for name, cfg in (configs or {}).items()}
        self._lock = threading.Lock()
        self.adapters = {}
        for name in manager.names:
            self._attach(name)
        ns = namespace.rstrip("/")
        self._services = [rospy.Service(f"{ns}/{name}", srv, cb) for name, srv, cb in (
            ("list_controllers", ListControllers, self._list),
            ("list_controller_types", ListControllerTypes, self._types),
            ("load_controller", LoadController, self._load),
            ("unload_controller", UnloadController, self._unload),
            ("switch_controller", SwitchController, self._switch),
            ("reload_controller_libraries", ReloadControllerLibraries, self._reload))]

    def _attach(self, name):
        c = self._m.get(name)
        factory = ros_interface_factory(c)
        if factory is None:
            rospy.logwarn(f"controller_manager: controller '{name}' ({type(c).__name__}) has no ROS interface")
            return
        self.adapters[name] = factory(c, self._context)

    def _detach(self, name):
        adapter = self.adapters.pop(name, None)
        if adapter is not None and hasattr(adapter, "shutdown"):
            adapter.shutdown()

    # --- services ---------------------------------------------------------------------------------------------
    def _state(self, name):
        c = self._m.get(name)
        iface = HARDWARE_INTERFACE_NAMES.get(c.interface, c.interface) if c.claims_joints else READ_ONLY_INTERFACE_NAME
        return ControllerState(name=name, state=c.state.value, type=self._m.type_of(name),
                               claimed_resources=[HardwareInterfaceResources(hardware_interface=iface,
                                                                             resources=c.claimed_joints())])

    def _list(self, req):
        with self._lock:
            return ListControllersResponse(controller=self._call(lambda: [self._state(n) for n in self._m.names]))

    def _known_types(self):
        keys = {self._m.type_of(n) for n in self._m.names} | {str(c.get("type")) for c in self._configs.values()}
        return {k for k in keys if "/" in k}

    def _types(self, req):
        with self._lock:
            packages = {"rovi_control"} | {k.split("/")[0] for k in self._known_types()}
            types = controller_types(sorted(packages))
            return ListControllerTypesResponse(types=types, base_classes=[BASE_CLASS] * len(types))

    def _config(self, name):
        for key in (f"~controllers/{name}", name):
            try:
                if rospy.has_param(key) and isinstance(rospy.get_param(key), dict):
                    return dict(rospy.get_param(key))
            except (KeyError, ValueError):          # a name that is no valid parameter name
                pass
        return dict(self._configs.get(name, {}))

    def _load(self, req):
        name = req.name
        with self._lock:
            config = self._config(name)
            if "type" not in config:
                rospy.logerr(f"controller_manager: load '{name}': no configuration with a 'type' (looked for the "
                             f"parameters ~controllers/{name} and {name})")
                return LoadControllerResponse(ok=False)
            try:
                self._call(lambda: self._m.load(name, config))
                self._configs.setdefault(name, config)
                self._attach(name)
            except ControllerError as e:
                rospy.logerr(f"controller_manager: load '{name}': {e}")
                return LoadControllerResponse(ok=False)
            return LoadControllerResponse(ok=True)

    def _unload(self, req):
        with self._lock:
            try:
                self._call(lambda: self._m.unload(req.name))
            except ControllerError as e:
                rospy.logerr(f"controller_manager: unload '{req.name}': {e}")
                return UnloadControllerResponse(ok=False)
            self._detach(req.name)
            return UnloadControllerResponse(ok=True)

    def _switch(self, req):
        strictness = req.strictness
        if strictness == 0:
            rospy.logwarn("controller_manager: switch_controller without a strictness: BEST_EFFORT")
            strictness = BEST_EFFORT
        with self._lock:
            ok, message = self._call(lambda: self._m.switch(list(req.start_controllers), list(req.stop_controllers),
                                                            strictness, self._context.now_s()))
        if message:
            (rospy.logwarn if ok else rospy.logerr)(f"controller_manager: switch: {message}")
        return SwitchControllerResponse(ok=ok)

    def _reload(self, req):
        with self._lock:
            names = self._m.names
            if names and not req.force_kill:
                rospy.logerr(f"controller_manager: reload_controller_libraries: controllers {names} are loaded "
                             f"(unload them, or set force_kill)")
                return ReloadControllerLibrariesResponse(ok=False)

            def stop_and_unload_all():
                self._m.stop(self._m.running, self._context.now_s())
                for n in list(self._m.names):
                    self._m.unload(n)
            try:
                self._call(stop_and_unload_all)
                for n in names:
                    self._detach(n)
                reload_controller_modules(self._known_types())
            except ControllerError as e:
                rospy.logerr(f"controller_manager: reload_controller_libraries: {e}")
                return ReloadControllerLibrariesResponse(ok=False)
            return ReloadControllerLibrariesResponse(ok=True)
