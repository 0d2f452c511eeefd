# The statistics of every loaded controller.
std_msgs/Header header
controller_manager_msgs/ControllerStatistics[] controller
