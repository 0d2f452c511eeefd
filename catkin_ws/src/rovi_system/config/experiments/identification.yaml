# identification: accuracy of rovi_vision.depth.identify with several objects on the pick pad (issue 16).
# World frame, SI units unless the key says otherwise; sigmas in mm of isotropic noise on every cloud point.
models: []                  # drawn from, with replacement (empty: the graspable models of rovi_models)
library: []                 # identified against (empty: models)
objects: [2, 3, 4]
sigmas: [0.0, 8.0]
scenes: 100                 # per object count
pad_xy_m: [0.0, 0.80, 0.9018, 1.20]   # the pick pad (spec §1.2): x0, x1, y0, y1
edge_margin_m: 0.01         # footprints stay this far inside the pad
z_m: 0.75                   # pick-pad top
min_gap_m: 0.005            # footprint circles at least this far apart (non-overlapping; neighbours may touch)
match_xy_m: 0.04            # a detection within this of a true object is its detection
with_robot: true            # the UR5 + WSG50 at home in the scene
identify: {}                # rovi_vision.depth.identify.IdentifyParams overrides
depth: {num_threads: 1}     # rovi_vision.DepthPoseParams overrides (one thread: the time per scene is one core's)
targets:
  accuracy_pct: [[0.0, 98.0], [8.0, 95.0]]   # [sigma_max_mm, accuracy %]
