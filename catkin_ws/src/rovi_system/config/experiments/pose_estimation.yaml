# pose_estimation: Monte Carlo evaluation of the pose estimators (report §4.1.2, §4.2.2; workcell-spec §6.4).
# World frame, SI units unless the key says otherwise. Noise: ransac sigma in mm on every cloud point (isotropic;
# or on depth with ransac.noise_model kinect),
# linemod sigma in intensity levels (0..255) on every image channel.
model_name: milk            # the object's name in the sim and in rovi_models
model_type: milk
x_range_m: [0.2, 0.6]       # the pick area (report §4.1.2): object origin (bottom centre) on the pick pad
y_range_m: [1.0, 1.1]
z_m: 0.75                   # pick-pad top (spec §1.2)
symmetry_order: 2           # the milk looks the same after 180 deg about z
graspable_xy_m: 0.03        # "binary": found and xy error <= 30 mm
add_s_fraction: 0.1         # ADD-S threshold: 0.1 of the model diameter
empty_scenes: 20            # empty-scene draws per sigma (no object): every pose returned is a false pose
with_robot: true            # the UR5 + WSG50 at home in the scene, as in the original

ransac:
  sigmas: [0, 4, 8, 12, 16, 20]
  sigma_unit: mm
  poses: 20
  iterations: 20
  params: {}                # rovi_vision.DepthPoseParams overrides (nested keys), e.g. {num_threads: 2}
  noise_model: isotropic    # isotropic: sigma on every coordinate (the report's); kinect: bullet_sim's Kinect model
  kinect_dropout_ratio: 0.0 # kinect model: share of the valid pixels lost, [0, 1)
  kinect_edge_sigma_m: 0.0  # kinect model: extra depth sigma [m] where the clean depth jumps (bullet_sim's edges)
  reference:                # the original (spec §6.4, experimentm2): binary [%], mean run time [s]
    sigmas: [0, 4, 8, 12, 16, 20]
    binary_pct: [100.0, 99.5, 96.5, 74.75, 65.0, 64.75]
    mean_time_s: [5.033, 6.368, 6.360, 4.898, 3.431, 2.661]
    sigma_x_mm: [2.34, 3.58, 5.40, 13.47, 21.46, 21.82]
    sigma_y_mm: [2.30, 7.14, 13.86, 15.74, 15.55, 17.05]
  targets:
    binary: [[8, 99.0], [12, 95.0], [16, 90.0]]
    bias_mm: [[12, 2.0, 2.0]]   # |mean e_x|, |mean e_y| [mm] at sigma <= 12 (issue 13: the estimate's noise bias)
    sigma_theta_deg_at_0: 3.0
    median_time_s: 0.2
    false_poses_on_empty: 0

linemod:
  sigmas: [0, 30, 60, 90, 120, 150, 180]
  sigma_unit: intensity
  poses: 100
  iterations: 20
  params:
    template_folder: ~/.cache/rovi_vision/templates/milk_online
    t_pyramid: [4, 2]         # rovi_vision.rgb's default; the report's [8, 4, 2, 1] loses 10 % of the templates
    full_circle: true         # yaw 0:pi/8:15pi/8: the milk's print is not 180-degree symmetric
    grid: {}                  # rovi_vision.rgb.GridParams overrides (x, y: the original's online grid)
    detector: {top_k: 5, num_threads: 1}   # rovi_vision.rgb.DetectorParams overrides (measured faster, as accurate)
  reference:                # the original (spec §6.4, m4_data X)
    sigmas: [0, 30, 60, 90, 120, 150, 180]
    binary_pct: [54.0, 63.95, 72.6, 66.55, 52.7, 32.3, 17.75]
    mean_time_s: [0.106, 0.122, 0.120, 0.111, 0.100, 0.091, 0.084]
    sigma_x_mm: [58.55, 55.84, 44.69, 50.53, 78.51, 102.67, 121.94]
    sigma_y_mm: [23.67, 22.37, 19.83, 22.01, 26.68, 33.00, 36.90]
  targets:
    binary: [[90, 95.0]]
    median_time_s: 0.05
    false_poses_on_empty: 0
