# Ground-truth states of every model in the simulation (as gazebo_msgs/ModelStates), all in the world frame.
std_msgs/Header header
string[] name
geometry_msgs/Pose[] pose
geometry_msgs/Twist[] twist
