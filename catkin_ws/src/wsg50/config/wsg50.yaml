# WSG50 gripper parameters (workcell-spec 3.4).
# ee_T_tcp: translation of the tool centre point in the flange frame `ee` (identity rotation), m.
ee_T_tcp: [0.0, 0.1507, 0.0]
# Finger joints: prismatic, 0..0.05 m each, q > 0 opens; jaw gap = min_gap_m + q_r + q_l.
finger_joint_names: [joint_r, joint_l]
stroke_m: 0.050
min_gap_m: 0.002
wsg50_joint_effort_controller:
  type: wsg50/JointEffortController
  joint_names: [joint_r, joint_l]
  grasp_effort_n: -10.0
  release_effort_n: 10.0
  effort_rate_max_n_per_s: 50.0
wsg50_joint_state_controller:
  publish_rate_hz: 100.0
