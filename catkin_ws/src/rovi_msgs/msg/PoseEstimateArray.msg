# Every object identified in one sensor frame (rovi_vision.depth.identify / rovi_vision.rgb multi-model LineMod):
# one estimate per object. An object that no model of the library explains has model_name "unknown", found false,
# reason saying why, and pose/x/y at the centroid of what was seen of it (unrotated; yaw NaN); fitness is its
# label's score (unknown: the best model's).
std_msgs/Header header       # frame_id of every pose (normally "world"); stamp: the input frame's
PoseEstimate[] estimates
