# reachability: the original's reachability study (report §3.1, eq. 10; workcell-spec §1.3, §4.1, §6.5).
# For every base position on the grid, the grasp is turned about the object's z in yaw_samples steps over
# [0, 2 pi] (i = 0..180 at 2 deg, both ends included) and the collision-free IK solutions are counted.
grid_x_m: [0.0, 0.8, 0.1]            # start, stop (inclusive), step
grid_y_m: [0.0, 1.1, 0.1]
base_z_m: 0.74
yaw_samples: 181
object_model: bottle
object_xyz_m: [0.5, 1.0, 0.75]
finger_opening_m: 0.05               # gripper open
padding_m: 0.0                       # the original's MoveIt scene had no padding
obstacles: []                        # the original's reachability scene: table and object only
grasps: [side, top]                  # ur5_planner.GRASPS: T_side = t_z(0.1), T_top = t_z(0.2) Rx(-pi/2) (TCP frames)
reference:                           # spec §6.5
  side: {max: 362, centre: 362, at_0.4_0.5: 362, nonzero_cells: 67}
  top: {max: 1236, centre: 724, at_0.4_0.5: 724, nonzero_cells: 53}
