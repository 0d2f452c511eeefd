# planning_interpolation: KDL interpolation-based trajectories through the 7 waypoints of each pick location.
# Sources: workcell-spec §4.1 (locations), §4.3 (waypoints, parameters), §6.2 (the original's results);
# report §3.2 and Table 3. Poses are world frame unless the key says otherwise (original_start_base_T_ee: base
# frame flange poses); SI units.
repetitions: 50                 # planning-time repetitions per (pick, start, method)
v_max_m_s: 0.1                  # the test's real parameters (info.txt), not the report's 0.2 / 0.05 / 0.2
a_max_m_s2: 0.1
corner_radius_m: 0.05
eq_radius_m: 0.001
export_dt_s: 0.01               # Cartesian sample step of the CSV and plots (as the original's export)
joint_dt_s: 0.01                # joint trajectory sample step (IK at every sample)

robot_base_xyz_m: [0.40, 0.55, 0.74]   # world_T_base translation, yaw 0 (spec §1.3, all experiments)
robot_base_yaw_rad: 0.0
# home_q_rad and ee_T_tcp_xyz_m (the WSG50 TCP in the flange frame, spec §3.4) default to the robot's own
# constants, ur5_description.HOME_Q_RAD and wsg50.EE_T_TCP; set them here only to override.

pick_locations_m: [[0.15, 1.05, 0.75], [0.40, 1.05, 0.75], [0.65, 1.05, 0.75]]  # object bottom centre
pick_offset_m: [0.0, 0.0, 0.10]       # T_grasp in the object frame: the TCP 0.10 m above the object base
pre_pick_offset_m: [0.0, -0.10, 0.10]
# TCP via points in order, identity orientation (side grasp: the approach axis, flange +y, along world +y).
via_points_tcp_m:
  - [0.65, 0.60, 1.20]   # orient
  - [0.65, 0.60, 1.00]   # move down
  - [0.65, 0.70, 0.80]   # pre-fork
  - [0.65, 0.80, 0.80]   # fork

# Start poses (waypoint row 0) to run: "home" = FK of home_q_rad (the settled arm, our canonical start);
# "original" = row 0 of the original's logged waypoints.csv (data/20211215_162355, _162448, _162500). For picks 1
# and 2 the original arm had not settled at home (about 5 deg and 2.6 cm away), which is why Table 3 is reproduced
# only from these starts; the home start makes those two trajectories about 0.22 s longer.
starts: [home, original]
original_start_base_T_ee:
  - xyz: [-0.109033, 0.298092, 0.431778]
    R: [[-0.999999, -0.000626409, -0.000798364], [0.000797868, 0.00079047, -0.999999], [0.00062704, -0.999999, -0.00078997]]
  - xyz: [-0.0945361, 0.281933, 0.432916]
    R: [[-0.991795, -0.0901888, -0.0905991], [0.0905289, 0.00487738, -0.995882], [0.0902593, -0.995913, 0.00332733]]
  - xyz: [-0.094536, 0.281933, 0.432916]
    R: [[-0.991795, -0.0901883, -0.0905991], [0.0905289, 0.00487735, -0.995882], [0.0902588, -0.995913, 0.00332731]]

# The report's Table 3 [s] and the original's EE path lengths [m] (spec §6.2), per pick index 0 / 1 / 2
# (x = 0.15 / 0.40 / 0.65; the report's "Pose 1/2/3" are pick 2/1/0).
reference:
  duration_lin_s: [22.85, 20.35, 18.97]
  duration_par_s: [17.33, 14.93, 13.66]
  path_length_lin_m: [1.685, 1.435, 1.297]
  path_length_par_m: [1.633, 1.393, 1.266]
  duration_rel_tolerance: 0.005

# Execution in bullet_sim (home starts). Every trajectory is swept through the scene's collision model first and
# not executed if it touches anything; execute_colliding runs those too (diagnosis, labelled). The original ran this
# test without obstacles ("original_no_obstacles"); its via points lie inside the crate ("with_obstacles").
execute: true
execute_colliding: false
sim_scenes:
  original_no_obstacles: []
  with_obstacles: [coffecan1, mug1, crate1]
sim_object_model: bottle
feasibility_check: true          # every IK branch of the start swept kinematically (feasibility.csv)
feasibility_stride: 5
feasibility_obstacles: [coffecan1, mug1, crate1]
# The labelled variant "joint_move_to_orient" (NOT the spec's trajectory): a joint move from home to the wrist-up,
# elbow-up IK solution of waypoint row variant_from_row, then the spec's Cartesian trajectory from there.
variant: true
variant_from_row: 1
variant_qd_max_rad_s: 1.0
variant_qdd_max_rad_s2: 1.0
