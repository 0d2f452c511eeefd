# pick_and_place: the report's binomial experiment (§5.2) on the pipeline of config/pick_and_place.yaml.
# Sources: workcell-spec §4.1 (locations), §6.3 (the original's results, recomputed from its CSV data).
trials: 30
scenarios:                       # used when no --scenario is given (paths relative to the package)
  - scenarios/pick_location_0.yaml
  - scenarios/pick_location_1.yaml
  - scenarios/pick_location_2.yaml
# --random-poses: x_min, x_max, y_min, y_max of the object origin, uniform with a random yaw. The reachable pick
# area (rosrun rovi_system pick_area: the pipeline's grasp selection on a 0.025 m x 0.06 m x 10 deg
# grid, planning only): every (y, yaw) has a collision-free grasp with a feasible slide-in up to x = 0.525 m; beyond,
# behind the crate, 3-14 % of the yaws have none (x 0.55-0.70), so x_max is 0.525 (was 0.70).
random_pick_area_m: [0.10, 0.525, 0.96, 1.14]
random_pick_margin_m: 0.0
# The original (spec §6.3): first 30 of 50 iterations per pick location, object teleported during the approach.
reference:
  success: [25, 28, 24]
  trials: [30, 30, 30]
  xy_error_successes_mean_m: [0.0116, 0.0154, 0.0150]
  xy_error_successes_std_m: [0.0099, 0.0127, 0.0113]
  xy_error_report_all_mean_m: 0.0179   # the report's figure (it includes the 0 placeholders of failed plans)
  xy_error_report_all_std_m: 0.0262
targets:
  success_rate_per_location: 0.98
  success_rate_random: 0.95
  xy_error_mean_m: 0.005
  robot_obstacle_contacts: 0
  wall_per_trial_s: 10.0
  rss_growth: 0.10
