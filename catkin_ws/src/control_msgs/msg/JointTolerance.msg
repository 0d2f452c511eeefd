# Per-joint tolerance, wire-compatible with control_msgs/JointTolerance (1.5).
# 0 = unspecified (the server's default applies); -1 = erased (no limit for this joint).
string name
float64 position  # [rad] (revolute) or [m] (prismatic)
float64 velocity  # [rad/s] or [m/s]
float64 acceleration  # [rad/s^2] or [m/s^2]
