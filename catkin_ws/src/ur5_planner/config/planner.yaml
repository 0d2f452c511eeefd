# planner_node parameters (private namespace): ur5_planner.PlannerConfig under planner/, SceneConfig under scene/.
# The scene's objects, padding and finger opening come from the client (~set_planning_scene); these are the
# defaults until then. The pipeline launches the node with its own config instead (planner.launch config:=...).
planner:
  planner: PRM
  max_planning_time_s: 1.0
  planning_attempts: 10
  motion_resolution_rad: 0.005
  reuse_roadmap: true
  simplify_time_s: 0.1
  max_velocity_rad_s: 3.141592653589793
  max_acceleration_rad_s2: 4.0   # our UR5 limit: planning_sampling's torque check stays within the efforts
  dt_s: 0.001
  motion_check: clearance      # certified (exact) motion checks; "discrete": OMPL's states every resolution
  goal_approach_m: 0.0         # > 0: pose goals plan to approach states this far back along the approach (README)
  smoothing: true              # post-processing also times smooth curves: direct ones to the goal states quickest
                               # by the time lower bound, B-splines of the path (README "Trajectories")
  planner_params:
    PRM: {max_nearest_neighbors: 10}   # as the original (spec §4.2)
scene:
  padding_m: 0.005
  finger_opening_m: 0.05
