# The state of one model (as gazebo_msgs/ModelState).
string model_name
geometry_msgs/Pose pose      # the model frame's pose in reference_frame [m, unit quaternion]
geometry_msgs/Twist twist    # [m/s, rad/s] in reference_frame
string reference_frame       # empty or "world" means the world frame
