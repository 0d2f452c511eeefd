# Issue 13's failing case: the original's pick location 1 (the milk at (0.4, 1.05), placed at (0.70, 0.10)) with
# the three standard obstacles where models/worlds/workcell.world has them, and one extra mug on the table between
# the robot's base (0.4, 0.55) and the pick pad: 0.08 m clear of the base's cylinder, 0.05 m short of the pad,
# handle towards the crate.
name: pick_location_1_extra_mug
object: milk
pick: {x: 0.4, y: 1.05, yaw: 0.0}
place: {x: 0.70, y: 0.10}
obstacles:
  - {name: coffecan1, model: coffecan, xyz: [0.105778, 0.14609, 0.74], rpy: [1.5e-05, 0.0, 0.14234]}
  - {name: mug1, model: mug, xyz: [0.238709, 0.223757, 0.740674], rpy: [-0.012724, -0.016048, 1.954001]}
  - {name: crate1, model: crate, xyz: [0.641959, 0.676307, 0.739943], rpy: [0.003127, -0.003012, 0.030163]}
  - {name: mug2, model: mug, xyz: [0.40, 0.78, 0.74], rpy: [0.0, 0.0, 0.0]}
noise: {kinect_depth_sigma_m: 0.0, kinect_dropout_ratio: 0.0, kinect_edge_sigma_m: 0.0, camera_intensity_sigma: 0.0}
seed: 2
