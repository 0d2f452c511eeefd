# pick_and_place: the report's binomial experiment (§5.2) on the pipeline of config/pick_and_place.yaml.
# Sources: workcell-spec §4.1 (locations), §6.3 (the original's results, recomputed from its CSV data).
trials: 30
scenarios:                       # used when no --scenario is given (paths relative to the package)
  - scenarios/pick_location_0.yaml
  - scenarios/pick_location_1.yaml
  - scenarios/pick_location_2.yaml
# --random-poses: each trial's pose is uniform over every (x, y, yaw) that puts the object's footprint (its
# metadata: rovi_system.footprint) fully inside random_pick_area_m [x_min, x_max, y_min, y_max] less
# random_pick_margin_m at every edge: by default the whole pick pad (scenario.PICK_AREA_XY), issue 13.
# random_pick_origin_m (optional) also keeps the object's origin inside a box. The old reachable strip (issue 7:
# every (y, yaw) there has a grasp with a feasible slide-in, rosrun rovi_system pick_area) is
#   random_pick_origin_m: [0.10, 0.525, 0.96, 1.14]
# and with it the poses are drawn exactly as before issue 13.
random_pick_area_m: [0.0, 0.80, 0.9018, 1.20]
random_pick_margin_m: 0.0
random_pick_origin_m: null
# --random-layout (rovi_system.layout): each trial's obstacles, seeded per trial. Every zone's obstacle stands with
# its origin uniform in x_m x y_m [m, world frame] at a uniform yaw; with extra_probability one of the extras is
# added too. Drawn by rejection, one obstacle at a time in this order (the crate first: the biggest), so that every
# footprint is on the table and >= 5 mm (scenario.CLEARANCE_M) clear of the pick pad, the place pad, the robot's
# base (0.4, 0.55; radius 0.076 m) and each other. The zones: the crate anywhere in the band between the base and
# the pick pad, left or right of the base (in front of it there is no room); the can and the mug behind and beside
# the base (y <= 0.45, the side away from the pick pad, on the way to the place pad included); the extra mug or can
# anywhere off the pads, between the base and the pick pad included (the issue's "one extra mug" case).
random_layout:
  zones:
    - {name: crate1, model: crate, x_m: [0.13, 0.67], y_m: [0.20, 0.70]}
    - {name: coffecan1, model: coffecan, x_m: [0.07, 0.73], y_m: [0.07, 0.45]}
    - {name: mug1, model: mug, x_m: [0.07, 0.73], y_m: [0.07, 0.45]}
  extras:
    - {name: mug2, model: mug, x_m: [0.05, 0.75], y_m: [0.05, 0.85]}
    - {name: coffecan2, model: coffecan, x_m: [0.07, 0.73], y_m: [0.07, 0.83]}
  extra_probability: 0.5
# --random-objects N (issue 16, rovi_system.random_objects): N objects of distinct models on the pick pad each trial
# (seeded per trial), the target (--object, else the scenario's) first, the others drawn without replacement from
# models; each footprint on the pad (less margin_m), min_gap_m clear of the others (room for a jaw to slide in
# beside) and 5 mm clear of the obstacles. The package and the can have no grasp table (their grasps come from their
# shape); the mug is outside identification's library (it must come out "unknown" and never be picked).
random_objects:
  models: [milk, bottle, package, can, mug]
  min_gap_m: 0.05
  margin_m: 0.0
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
  success_rate_random: 0.98            # issue 13: whole pad, random poses, of the feasible trials (was 0.95, strip)
  success_rate_random_layout: 0.95     # issue 13: --random-layout, of the feasible trials
  success_rate_random_objects: 0.95    # issue 16: one object picked among others, of the feasible trials
  others_max_disturbance_mm: 2.0       # issue 16: the most any other object moves in any trial
  success_rate_clear: 0.90             # issue 16: --task clear, scenes with every graspable object placed
  xy_error_mean_m: 0.005
  robot_obstacle_contacts: 0
  wall_per_trial_s: 10.0
  rss_growth: 0.10
