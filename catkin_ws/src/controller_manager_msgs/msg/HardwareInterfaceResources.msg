# The joints (resources) a controller claims on one hardware interface (e.g. "hardware_interface::EffortJointInterface").
string hardware_interface
string[] resources
