# Every model's state, in the world frame; wire-compatible with gazebo_msgs/ModelStates (noetic). No header.
string[] name                 # model names
geometry_msgs/Pose[] pose     # world_T_model [m, unit quaternion]
geometry_msgs/Twist[] twist   # [m/s, rad/s] in the world frame
