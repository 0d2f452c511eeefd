# The bottle at the original's pick location 1 (workcell-spec §4.1): (0.4, 1.05) on the pick pad, placed at the
# centre of the place pad (0.70, 0.10), with the three standard obstacles; for the whole-pad bottle campaigns
# (--random-poses draws the pose; the seed differs from the carton's scenarios so the trials' noise does too).
name: bottle_location_1
object: bottle
pick: {x: 0.4, y: 1.05, yaw: 0.0}
place: {x: 0.70, y: 0.10}
obstacles: standard
noise: {kinect_depth_sigma_m: 0.0, kinect_dropout_ratio: 0.0, kinect_edge_sigma_m: 0.0, camera_intensity_sigma: 0.0}
seed: 11
