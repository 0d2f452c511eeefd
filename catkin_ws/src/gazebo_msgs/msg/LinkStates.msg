# Every link's state, in the world frame; wire-compatible with gazebo_msgs/LinkStates (noetic). No header.
string[] name                 # scoped link names "model::link"
geometry_msgs/Pose[] pose     # world_T_link [m, unit quaternion]
geometry_msgs/Twist[] twist   # [m/s, rad/s] in the world frame
