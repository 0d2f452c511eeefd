# Wire-compatible with control_msgs/GripperCommand (1.5).
float64 position    # [m] jaw gap
float64 max_effort  # [N]; 0 or negative = no limit
