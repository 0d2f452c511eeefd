# pose_estimation_node parameters (private namespace). Lengths in m, world frame.
cloud_topic: /kinect/depth/points   # sensor_msgs/PointCloud2, any frame with a tf path to world_frame
image_topic: /camera/image_raw      # for method "linemod"
world_frame: world
tf_timeout_s: 1.0
input_timeout_s: 10.0               # wall clock: how long a request waits for its frame (request timeout_s = 0)
lazy_subscribe: true                # subscribe to a sensor only while a request waits for its frame
viewpoint_from_cloud_frame: true    # the depth estimator's sensor position: the cloud frame's origin in world_frame
depth:                              # rovi_vision.DepthPoseParams overrides of attempt 0 (defaults: params.hpp)
  voxel_m: 0.01
  num_threads: 2
depth_retry: []                     # overrides of attempts 1, 2, ... (the pipeline's vision_retry)
linemod:                            # rovi_vision.estimators.LinemodParams
  template_folder: ~/.cache/rovi_vision/templates/milk_online
  t_pyramid: [8, 4, 2, 1]
  full_circle: false                # the original's online yaws 0:pi/16:15pi/16
