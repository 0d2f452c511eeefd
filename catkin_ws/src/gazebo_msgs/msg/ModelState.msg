# A model's pose and twist; wire-compatible with gazebo_msgs/ModelState (noetic).
string model_name           # the model instance
geometry_msgs/Pose pose     # the model frame's pose in reference_frame [m, unit quaternion]
geometry_msgs/Twist twist   # [m/s, rad/s] in reference_frame
string reference_frame      # an entity name; empty, "world" or "map" = the world frame
