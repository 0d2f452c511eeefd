# An object pose estimate.
std_msgs/Header header       # frame_id is the frame of pose (normally "world")
string model_name
string method                # "ransac" or "linemod"
bool found
string reason                # why not found, when found is false
geometry_msgs/Pose pose      # world_T_obj
float64 x                    # [m]
float64 y                    # [m]
float64 yaw                  # [rad], reduced by the object's symmetry
float64 fitness              # method-specific score in [0, 1]
float64 runtime_s
