# Issue 13's infeasible case: a layout that walls off the pick pad. Two crates, turned 90 deg, stand side by side
# between the robot's base and the pick pad (x 0.005-0.795, y 0.636-0.894: 7 mm short of the pad, 10 mm clear of
# the base's cylinder, 10 mm apart, clear of the arm at home), so no grasp of the carton at location 1 has a
# collision-free arm configuration (measured: PickAndPlace.plan_task says UNREACHABLE, every face, in 33 ms).
# A valid scene: scenario validation passes; the pipeline must report it infeasible before any motion.
name: walled_off_pick_pad
object: milk
pick: {x: 0.4, y: 1.05, yaw: 0.0}
place: {x: 0.70, y: 0.10}
obstacles:
  - {name: crate1, model: crate, xyz: [0.20, 0.765, 0.74], rpy: [0.0, 0.0, 1.5708]}
  - {name: crate2, model: crate, xyz: [0.60, 0.765, 0.74], rpy: [0.0, 0.0, 1.5708]}
noise: {kinect_depth_sigma_m: 0.0, kinect_dropout_ratio: 0.0, kinect_edge_sigma_m: 0.0, camera_intensity_sigma: 0.0}
seed: 21
