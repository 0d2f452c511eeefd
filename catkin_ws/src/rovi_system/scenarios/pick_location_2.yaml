# The original's pick location 2 (workcell-spec §4.1): the object at (0.65, 1.05) on the pick pad,
# placed at the centre of the place pad (0.70, 0.10), with the three standard obstacles.
name: pick_location_2
object: milk
pick: {x: 0.65, y: 1.05, yaw: 0.0}
place: {x: 0.70, y: 0.10}
obstacles: standard
noise: {kinect_depth_sigma_m: 0.0, camera_intensity_sigma: 0.0}
seed: 3
