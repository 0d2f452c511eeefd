# Issue 13's infeasible layout: the carton at pick location 1, walled off by two crates 10 mm from its left and
# right faces (their long sides reaching past its front and back). No side grasp has room for the open jaws or the
# gripper: every face's pre-pick or slide-in collides with a crate, so no pick exists, and the trial must end
# before anything moves.
name: walled_off_pick
object: milk
pick: {x: 0.40, y: 1.05, yaw: 0.0}
place: {x: 0.70, y: 0.10}
obstacles:
  - {name: crate_left, model: crate, xyz: [0.225, 1.004, 0.74], rpy: [0.0, 0.0, 0.0]}
  - {name: crate_right, model: crate, xyz: [0.575, 1.004, 0.74], rpy: [0.0, 0.0, 0.0]}
noise: {kinect_depth_sigma_m: 0.0, camera_intensity_sigma: 0.0}
seed: 13
