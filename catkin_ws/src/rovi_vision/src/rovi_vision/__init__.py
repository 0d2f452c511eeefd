"""ROVI object pose estimation.

Depth-based (``rovi_vision.depth``, re-exported here): ``estimate_pose(cloud_xyz_world, model_name,
params=None) -> PoseEstimate``, ``PoseEstimator`` for repeated estimates, ``kabsch(src, dst)`` and
``yaw_error(estimate, truth, symmetry_order)``. Importable without ROS.
"""
from rovi_vision import depth as _depth
from rovi_vision.depth import (SYMMETRY_ORDER, AcceptanceParams, ClusterParams, CropBoxParams, DepthPoseParams,
                               FeatureParams, IcpParams, NoiseAdaptationParams, OutlierParams, PlaneParams,
                               PoseEstimate, PoseEstimator, PreprocessParams, RansacParams, RoviModelsSource,
                               SyntheticModelSource, UprightParams, VoxelGridParams, as_cloud, canonical_pose,
                               canonical_yaw, estimate_pose, kabsch, params_from_dict, params_to_dict, preprocess,
                               replace_params, tilt_of, yaw_error, yaw_of)
from rovi_vision.exceptions import (EstimatorInputError, EstimatorUnavailableError, ModelSourceError, RoviVisionError,
                                   UnknownModelError)

# The depth package's names plus the package's exceptions, in the depth list's (case-folded) order.
__all__ = sorted([*_depth.__all__, "EstimatorInputError", "EstimatorUnavailableError", "ModelSourceError",
                  "RoviVisionError", "UnknownModelError"], key=str.lower)
