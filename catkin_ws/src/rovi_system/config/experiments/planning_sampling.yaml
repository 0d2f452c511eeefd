# planning_sampling: the original's planning_moveit test (workcell-spec §6.1, report §3.3.2, Figs. 14-16) on
# ur5_planner (OMPL + Bullet collision + TOPP-RA). World frame, SI units.
iterations: 50                       # queries per (planner, roadmap mode, pick location)
planners: [PRM, SBL, RRTConnect, LazyPRM]   # any of ur5_planner.planner_names()
roadmap_reuse: [false, true]         # reuse modes for roadmap planners (PRM family); others run without
max_planning_time_s: 1.0             # as the original's allowed_planning_time
planning_attempts: 10                # sequential attempts within the time limit (the original's 10)
motion_resolution_rad: 0.005         # longest checked joint-space step
padding_m: 0.005                     # robot vs world padding
simplify_time_s: 0.2
motion_check: clearance              # certified motion checks (exact); "discrete" = OMPL's, every resolution
# Plan to approach states 0.1 m back along the TCP approach axis from collision-free goal states (each joined to its
# goal state by a certified straight motion, appended to the path): the planners then work outside the narrow slot
# around the bottle (the fingers clear it by ~6 mm beyond the padding).
goal_approach_m: 0.10
goal_approach_states: 8

robot_base_xyz_m: [0.40, 0.55, 0.74]
# home_q_rad defaults to ur5_description.HOME_Q_RAD (set it here only to override)
object_model: bottle
pick_locations_m: [[0.15, 1.05, 0.75], [0.40, 1.05, 0.75], [0.65, 1.05, 0.75]]   # spec §4.1
grasp_offset_m: [0.0, 0.0, 0.10]                    # T_grasp: TCP 0.1 above the object base (side grasp)
position_tolerance_m: [0.001, 0.001, 0.001]         # box side lengths
orientation_tolerance_rad: [0.001, 0.001, 3.14]     # yaw (TCP z, vertical) free
obstacles: [coffecan1, mug1, crate1]                # from models/worlds/workcell.world (spec §1.4)

max_velocity_rad_s: 3.141592653589793
# Durations are computed for each acceleration limit: 1.0 = the original's (TOTG default); 4.0 = ours for the UR5
# (the torque check in summary.json shows it stays within the joint efforts).
acceleration_limits_rad_s2: [1.0, 4.0]
dt_s: 0.001

# The original's results (spec §6.1): planning time [s] and trajectory duration [s], mean over 150.
reference:
  PRM: {planning_time_mean_s: 0.8285, planning_time_sd_s: 0.2549, duration_mean_s: 5.730, duration_sd_s: 1.089}
  SBL: {planning_time_mean_s: 1.1240, planning_time_sd_s: 0.0577, duration_mean_s: 6.245, duration_sd_s: 1.327}
targets:
  success_rate: 1.0
  median_planning_time_s: 0.020        # PRM and RRTConnect; stretch 0.002
  median_duration_original_limits_s: 4.0
  median_duration_our_limits_s: 2.5
