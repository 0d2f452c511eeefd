# In-loop controllers of the bullet_sim node (~controllers). Each entry is one controller's namespace; `type` picks
# the class ("<package>/<ClassName>" -> <package>.<class_name>.ClassName). Other keys go to the controller's init.
ur5_joint_state_controller:
  type: rovi_control/JointStateController
  publish_rate_hz: 50.0                  # /joint_states, in sim time (ros_control joint_state_controller default 50)
ur5_joint_position_controller:
  type: ur5_controllers/JointPositionController
  joint_names: [joint1, joint2, joint3, joint4, joint5, joint6]
  kp: 800.0                              # [1/s^2]; error poles -4.1 and -196 rad/s with kd 200
  kd: 200.0                              # [1/s]
  dynamics: ur5_dynamics                 # inverse_dynamics(q, qd, qdd) with the WSG50 payload
  damping_compensation: true             # add the URDF joint damping D qd to the torque
  state_publish_rate_hz: 50.0
  goal_time: 0.5                         # [s] after the end of a trajectory to reach the goal tolerances
  stopped_velocity_tolerance: 0.05       # [rad/s]
  ros_namespace: ""                      # "" = the controller's name: <name>/follow_joint_trajectory, /state, /command
  default_constraint: {trajectory: 0.1, goal: 0.01}   # [rad] path and goal tolerances of every joint ...
  constraints: {}                        # ... unless {<joint>: {trajectory: .., goal: ..}} here says otherwise
wsg50_joint_effort_controller:
  type: wsg50/JointEffortController
  joint_names: [joint_r, joint_l]
  grasp_effort_n: -10.0                  # spec 3.4 (N: the jaws are prismatic)
  release_effort_n: 10.0
  initial_effort_n: 10.0                 # start open (pushing against the open stop)
  effort_rate_max_n_per_s: 50.0          # a full -10 <-> +10 swing takes 0.4 s
  symmetry_stiffness_n_per_m: 20000.0    # jaw centring coupling (see wsg50/joint_effort_controller.py):
  symmetry_damping_n_s_per_m: 100.0      #   a 5 N sideways load shifts the jaw pair by 0.25 mm
  width:                                 # width mode (gripper_cmd, wsg_50_driver/move|grasp|release): see
    kp_n_per_m: 1000.0                   #   wsg50/width_control.py; a saturated PD on the jaw gap
    kd_n_s_per_m: 30.0
    default_speed_mps: 0.05              # the WSG50's default 50 mm/s (range 5..420 mm/s)
    max_speed_mps: 0.42
    acceleration_mps2: 2.0
    default_force_n: 10.0                # max_effort 0 in a GripperCommand; the grasp service's force
    effort_rate_max_n_per_s: 1000.0      # the drive's own limit (50 N/s behind the PD makes a limit cycle)
    tolerance_m: 0.001                   # reached: |gap - target| and ...
    reached_velocity_mps: 0.01           #   ... |gap speed| below these
    stall_velocity_mps: 0.002            # stalled: slower than this at the max force ...
    stall_time_s: 0.05                   #   ... for this long
    grasp_overtravel_m: 0.02             # grasp(width) aims this far inside the part
  ros_namespace: ""                      # "" = the controller's name: <name>/gripper_cmd, <name>/command
  wsg_50_namespace: /wsg_50_driver       # the WSG50 driver's move, grasp, release services
  command_timeout_margin_s: 2.0          # sim time beyond a width command's expected duration: timeout
