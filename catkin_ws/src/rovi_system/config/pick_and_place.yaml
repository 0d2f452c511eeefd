# The pick-and-place pipeline (rovi_system.pipeline.PipelineConfig). SI units; poses in the world frame.
# Sources: workcell-spec §3.4 (gripper efforts), §4.1 (T_grasp: TCP 0.10 m above the object base, side grasp),
# §4.2 (planner), report §5 (the suggested improvements: a per-object grasp table, a pre-pick pose and a slide-in).
estimator: ransac            # ransac | linemod | ground_truth (diagnosis only; results are labelled as such)
planner:                     # ur5_planner.PlannerConfig
  planner: PRM
  # A seeded plan ends on its work budget, so that a trial's result does not depend on the machine's load (issue
  # 17); the time limit is a backstop. Every exact plan of a 12-trial random-layout campaign took 67 iterations
  # (the first batch); a query that never connects reached 312-522 in 1 s at load 3.5.
  max_planning_iterations: 800
  max_planning_time_s: 10.0
  planning_attempts: 1
  reuse_roadmap: true
  seed: 1
  log_level: error
# rovi_vision.DepthPoseParams overrides. Measured on 40 random milk poses in the Kinect view (noise-free): the
# defaults (voxel 0.01 m, FPFH, min fitness 0.6) find 7 of 20 fixed test poses and miss most poses that show one
# face (yaw near 0 or 90 deg); voxel 0.007 m with min fitness 0.45 finds 39/40, each retry set below the rest.
# icp.whole_model_yaw_iterations: the grasp needs the yaw more than the estimator's defaults give it under depth noise.
# Measured at sigma 12 mm, locations 1 and 2, 10 trials each: yaw error up to 18 deg without (8 of 20 failed: the
# jaws closed 17 deg off square, and no free turn squared them), at most 11 deg with (20 of 20 succeeded).
vision: {voxel_m: 0.007, acceptance: {min_fitness: 0.45}, icp: {whole_model_yaw_iterations: 10}}
vision_retry:                # parameter sets of estimate_pose retries 1, 2, ...
  - {voxel_m: 0.007, features: {descriptor: spin_image}}
  - {voxel_m: 0.008}
grasps:                      # the lookup table: one side grasp per graspable object
  milk:                      # 71 x 71 mm carton body up to z 0.1895 m: any of its four faces
    tcp_offset_m: [0.0, 0.0, 0.10]
    symmetry_order: 4
    width_m: 0.071
    width_tolerance_m: 0.010
    square_tolerance_m: 0.0003   # measured at 8 mm depth noise: jaws closed 0.7-1.2 deg off square (gap 71.4-72.1 mm)
                                 # hold the carton on two edges, and it turned 24-47 deg about the jaw axis in the carry
    position_tolerance_m: [0.001, 0.001, 0.001]
    orientation_tolerance_rad: [0.005, 0.005, 0.005]
    pre_pick_distance_m: 0.12
    pre_pick_alternatives_m: [0.08]   # a shorter slide-in where the 0.12 m one is infeasible (fingertips still clear the carton)
  bottle:                    # 80 mm cylinder: any approach yaw
    tcp_offset_m: [0.0, 0.0, 0.09]
    symmetry_order: 0
    width_m: 0.080
    width_tolerance_m: 0.010
    position_tolerance_m: [0.001, 0.001, 0.001]
    orientation_tolerance_rad: [0.005, 0.005, 0.005]
    pre_pick_distance_m: 0.12
grasp_synthesis:             # a movable object the table does not name (package, can): grasps from its shape
  samples: 400               # surface points drawn (ur5_planner.grasp_synthesis), seeded: the same grasps every run
  seed: 0
  approach_bin_rad: 0.2617993877991494   # 15 deg: the best grasp of each approach bin is a candidate
  quality_tier: 0.05         # candidates this close in quality are tried nearest the base direction first
  width_tolerance_m: 0.010   # each candidate's jaw gap, verified after the close
  pre_pick_distance_m: 0.12
  pre_pick_alternatives_m: [0.08]
budget:
  estimate_attempts: 3
  plan_attempts: 3
  execute_attempts: 2
  grasp_attempts: 2
  squaring_attempts: 3
  release_attempts: 3
motion:
  cartesian_speed_m_s: 0.25
  cartesian_acceleration_m_s2: 1.0
  cartesian_dt_s: 0.01
  trajectory_dt_s: 0.01
  lift_m: 0.10
  lift_alternatives_m: [0.20]      # higher lifts tried when no grasp has an upright carry from lift_m (the crate's top is 0.19 m above the pads)
  place_height_m: 0.001       # object bottom 1 mm above the pad at the end of the (sag-compensated, level) descent; pressed 2 mm
                              # onto it, the jaws jammed (pad forces 130-220 N) and the carton was dragged 13 mm
  pre_place_height_m: 0.10
  retreat_distance_m: 0.10
  grasp_effort_n: -20.0       # the original used -10 N; at -10 N the carton sometimes rotated in the jaws during the carry and fell at the release
  grasp_effort_roll_over_n: -35.0   # every carry but the straight upright one (reconfiguring, roll-over, OMPL): measured
                                    # (random trial 22) at -20 N a roll-over slipped 6.6 deg and 10 mm in the jaws, or the
                                    # wrist left its path tolerance and it fell; at -35 N it was set down within 2.7 mm.
                                    # A reconfiguring carry at -20 N turned a carton 48 deg (estimate 0.6 deg off in yaw)
  release_effort_n: 3.0        # opening gently: at +10 N (the original's) a receding jaw often dragged the carton along
                               # at the release (kicked 13 mm and turned 17 deg, then caught by a finger in the retreat);
                               # the simulated workcell also turns the jaws' and the object's friction anchors off while
                               # the gripper is open (SimWorkcellConfig.release_anchors_off: a stale anchored contact
                               # point carried the carton along with the opening jaw)
  grasp_settle_s: 0.6
  release_settle_s: 0.5              # re-opening between grasp attempts
  release_open_gap_m: 0.090          # the release waits for this jaw gap (carton 71 mm) before the retreat
  release_timeout_s: 1.5
  release_poll_s: 0.02
  release_unstick_m: 0.004          # a stuck release backs the TCP off this much along the approach, then opens again
  # home_q_rad: ur5_description.HOME_Q_RAD (config/robot.yaml, the one source)
  place_surface_z_m: 0.75
  contact_check_period_s: 0.01
  holding_goal_tolerance_rad: 0.04   # the controller does not model the 1 kg payload
  holding_max_velocity_rad_s: 1.2    # the carry: slow enough that the held carton does not slip
  holding_max_acceleration_rad_s2: 1.5
  # The arm sags under the payload the controller does not model (~3 mm and 0.8 deg at the pre-place, mostly in the
  # wrist): uncompensated, the carton came down on one bottom edge, still hanging 1 mm above the pad, slapped flat
  # at the release and rocked for seconds. The descent now adds the measured steady-state joint error (commanded
  # minus measured at rest), phased in over its first half, and sets it down level on the pad. (The earlier Cartesian-only compensation, with the
  # carton released 3 mm above the pad, dropped it: 17 of 62 toppled.)
  place_sag_compensation: true
  place_sag_settle_s: 0.1
  place_sag_ramp_fraction: 0.5
  place_sag_max_rad: 0.08
  release_dwell_s: 0.2               # the carton settles before the fingers slide back past it
  retreat_goal_tolerance_rad: 0.04   # the retreat only clears the object; home re-plans from where it ends
  direct_first: true                # pick approach and home: the straight joint-space line when free, else OMPL
  # The carry (MotionGenerator.upright_carry). Diagnosed on the failed trials of the first campaign: the PRM
  # carry turned the carton over (up to 180 deg of tilt) and swung the gripper about its jaw axis, the one rotation
  # only the pads' friction resists; the carton turned 14-48 deg in the jaws, was set down on an edge and fell (or
  # jammed between the jaws). The carry now keeps it upright and never turns it about the jaw axis.
  upright_carry: true
  carry_max_velocity_rad_s: 2.0
  carry_max_acceleration_rad_s2: 3.0
  carry_max_jaw_rotation_rad: 0.05
  carry_max_tilt_rad: 0.05
  carry_family_tolerance_rad: 0.1
  carry_via_offsets_rad: [[-0.4, 0.0], [-0.8, 0.0], [-0.4, -0.4], [-0.8, -0.8], [0.0, -0.6], [-1.2, 0.0]]
  carry_allow_roll_over: true       # last resort: a full roll about the approach axis (the pads' normal forces hold it)
  # Which face of the box to grasp (of the reachable ones): the first with an upright carry from its lift. Measured
  # on the failed random-pose trials: roll-over carries let the carton slip and turn in the jaws (up to 31 deg at
  # the place; pad forces up to 600 N where it jammed), and it fell at the release or stayed wedged; OMPL carries
  # were refused for turning it 267-323 deg about the jaw axis, where another face had an upright carry.
  grasp_by_upright_carry: true
  carry_fallback_max_jaw_rotation_rad: 0.2   # an OMPL carry is used only when it turns the carton less than this
  # The over-the-shoulder place puts q6 on its limit (pi); a small roll about the approach axis moves it off, but
  # it tilts the carton by as much: at 0.015 rad (0.9 deg) the carton came down on one edge (pad forces to 180 N).
  # The place and retreat lines now start from the commanded states, not the sagging measured ones, so they need
  # only a small margin from the limits.
  line_limit_margin_rad: 0.002
  place_roll_margin_rad: 0.003      # 0.17 deg: 0.2 mm across the carton's 71 mm base
# The task plan (pipeline.task_plan), decided before anything moves: the strategies in the order tried. Measured
# behind the crate (x 0.55-0.70 m, planning only, 30 random milk poses): an upright carry from the first reachable
# face at 0.10 m for about half; the roll-over carries the old pipeline fell back to there let the carton fall
# (0.618, 0.979, -0.61 rad: set down 85 mm off, tilted 93 deg), and 8 of 30 had no carry of any kind. A regrasp
# (set it down on the pick pad where the second pick has an upright carry) comes before them; where nothing is
# feasible the trial ends infeasible with every rejection.
task_plan:
  strategies: [upright, regrasp, roll_over, ompl]
  lift_start_offsets_rad: []       # the lift also checked from starts this far off the planned grasp state
  reason_max_chars: 600
  regrasp_targets_xy_m: [[0.40, 1.05], [0.25, 1.05], [0.40, 0.98], [0.15, 1.05]]   # object xy on the pick pad
  regrasp_min_move_m: 0.05
  regrasp_lift_m: 0.05             # low: the set-down only moves along the pad (a 0.10 m lift from behind the
                                   # crate can bring the forearm down onto the carton's top: link3-milk1)
  regrasp_max_second_plans: 2       # measured on a random layout whose place side was blocked: 6 second plans
                                    # (each at both lifts) took 22 s before the regrasp gave up; behind the crate
                                    # (12 poses) 2 at one lift find the same regrasps as 6, 1 finds 11
  # the set-down's approach yaw: the grasp's plus these (0, +-30, +-60, +-90, 180 deg). Measured on 12 poses behind
  # the crate whose first grasp has no upright carry: quarter turns only found a regrasp for 10, these for 12 (a
  # set-down's carry must stay in the arm's upright family, which small turns of the approach keep)
  regrasp_yaw_offsets_rad: [0.0, 0.5235988, -0.5235988, 1.0471976, -1.0471976, 1.5707963, -1.5707963, 3.1415927]
success:
  xy_tolerance_m: 0.05
  max_tilt_rad: 0.175
  settle_s: 0.5
place_yaw_tolerance_rad: 3.14
