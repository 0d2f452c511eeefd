# WSG50 gripper parameters (workcell-spec 3.4).
# ee_T_tcp: translation of the tool centre point in the flange frame `ee` (identity rotation), m.
ee_T_tcp: [0.0, 0.1507, 0.0]
# Finger joints: prismatic, 0..0.05 m each, q > 0 opens; jaw gap = min_gap_m + q_r + q_l.
finger_joint_names: [joint_r, joint_l]
stroke_m: 0.050
min_gap_m: 0.002
# The hand's grasp geometry (workcell-spec 3.4, the xacro's boxes; test_wsg50 checks them against the URDF), for
# grasp synthesis. The tip pads, in the TCP frame: their height across the jaw plane, their length along the approach
# and how far they reach past the TCP (0.1704 - 0.1507 m from the flange).
pad_height_m: 0.0194
pad_length_m: 0.053
pad_tip_reach_m: 0.0197
# The housing (wsg50_base): its half height across the jaw plane and its depth from the flange along the approach.
housing_half_height_m: 0.025
housing_depth_m: 0.0725
# The WSG 50's rated grip force per jaw (Schunk datasheet: 80 N); the URDF's 150 N is the simulated drive's limit.
max_grip_force_n: 80.0
wsg50_joint_effort_controller:
  type: wsg50/JointEffortController
  joint_names: [joint_r, joint_l]
  grasp_effort_n: -10.0
  release_effort_n: 10.0
  effort_rate_max_n_per_s: 50.0
wsg50_joint_state_controller:
  publish_rate_hz: 100.0
