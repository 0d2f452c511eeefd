# One loaded controller (wire-compatible with ros_control noetic's controller_manager_msgs/ControllerState).
# state: "initialized", "running", "stopped" (ros_control's words).
string name
string state
string type
controller_manager_msgs/HardwareInterfaceResources[] claimed_resources
