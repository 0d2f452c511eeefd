# Per-joint tolerance (as control_msgs/JointTolerance). 0 means the default, a negative value means no limit.
string name
float64 position      # [rad]
float64 velocity      # [rad/s]
float64 acceleration  # [rad/s^2]
