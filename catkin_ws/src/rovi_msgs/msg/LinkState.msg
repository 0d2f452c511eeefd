# The state of one link (as gazebo_msgs/LinkState). link_name is "model::link".
string link_name
geometry_msgs/Pose pose
geometry_msgs/Twist twist
string reference_frame
