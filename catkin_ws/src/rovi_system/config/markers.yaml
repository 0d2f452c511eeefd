# workcell_markers_node's ~markers (rovi_system.markers.MarkerConfig): colours (r, g, b, a in [0, 1]) and sizes [m].
# The frame is the profile's world_frame.
table_rgba: [0.78, 0.77, 0.74, 1.0]
pick_pad_rgba: [0.77, 0.76, 0.58, 1.0]
place_pad_rgba: [0.13, 0.54, 0.13, 1.0]
obstacle_rgba: [0.85, 0.35, 0.2, 0.9]
object_rgba: [0.95, 0.95, 0.95, 0.9]
planned_rgba: [0.2, 0.5, 1.0, 1.0]        # the planned TCP path of each leg
executed_rgba: [1.0, 0.6, 0.0, 1.0]       # the TCP path as executed (tf)
grasp_rgba: [1.0, 0.9, 0.1, 0.9]          # grasp candidates: pre-pick -> grasp arrows
first_grasp_rgba: [0.1, 1.0, 0.3, 1.0]    # the candidate the task planner tries first
estimate_rgba: [0.1, 0.9, 0.2, 0.5]       # the estimated object (axes + shapes)
truth_rgba: [0.9, 0.9, 0.9, 0.5]          # the true object at the estimate (EVALUATION ONLY)
path_width_m: 0.004
axis_length_m: 0.08
axis_width_m: 0.006
grasp_shaft_m: 0.006
executed_min_step_m: 0.002
max_path_points: 20000
pad_tolerance_m: 0.001
