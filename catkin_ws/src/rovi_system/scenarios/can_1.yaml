# The can (Ø 66 x 120 mm, issue 16) at the original's pick location 1 (0.4, 1.05), placed at the centre of the place
# pad with the three standard obstacles. No grasp table names it: its grasps are generated from its shape
# (ur5_planner.grasp_synthesis).
name: can_1
object: can
pick: {x: 0.4, y: 1.05, yaw: 0.0}
place: {x: 0.70, y: 0.10}
obstacles: standard
noise: {kinect_depth_sigma_m: 0.0, kinect_dropout_ratio: 0.0, kinect_edge_sigma_m: 0.0, camera_intensity_sigma: 0.0}
seed: 22
