# One pick-and-place pipeline phase event.
std_msgs/Header header
uint32 trial
string phase          # e.g. "estimate_pose", "plan_pick", "grasp"
string event          # "start", "success" or "failure"
float64 duration_s    # wall time of the phase when event != "start"
string message
