# The package (55 x 85 x 150 mm box, issue 16) at the original's pick location 1 (0.4, 1.05), turned 0.3 rad, placed
# at the centre of the place pad with the three standard obstacles. No grasp table names it: its grasps are
# generated from its shape (ur5_planner.grasp_synthesis).
name: package_1
object: package
pick: {x: 0.4, y: 1.05, yaw: 0.3}
place: {x: 0.70, y: 0.10}
obstacles: standard
noise: {kinect_depth_sigma_m: 0.0, kinect_dropout_ratio: 0.0, kinect_edge_sigma_m: 0.0, camera_intensity_sigma: 0.0}
seed: 21
