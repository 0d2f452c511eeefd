# A link's pose and twist; wire-compatible with gazebo_msgs/LinkState (noetic).
string link_name            # scoped name "model::link"
geometry_msgs/Pose pose     # the link frame's pose in reference_frame [m, unit quaternion]
geometry_msgs/Twist twist   # [m/s, rad/s] in reference_frame
string reference_frame      # a link name; empty, "world" or "map" = the world frame
