"""Depth-based pose estimation: preprocessing, descriptors, RANSAC and ICP (C++ core on PCL)."""
from rovi_vision.depth.estimator import PoseEstimate, PoseEstimator, as_cloud, estimate_pose, kabsch, preprocess
from rovi_vision.depth.models import SYMMETRY_ORDER, RoviModelsSource, SyntheticModelSource
from rovi_vision.depth.params import (AcceptanceParams, ClusterParams, CropBoxParams, DepthPoseParams, FeatureParams,
                                      IcpParams, NoiseAdaptationParams, OutlierParams, PlaneParams, PreprocessParams,
                                      RansacParams, UprightParams, VoxelGridParams)
from rovi_vision.depth.params import from_dict as params_from_dict
from rovi_vision.depth.params import replace as replace_params
from rovi_vision.depth.params import to_dict as params_to_dict
from rovi_vision.depth.symmetry import canonical_pose, canonical_yaw, tilt_of, yaw_error, yaw_of

__all__ = [
    "AcceptanceParams", "as_cloud", "canonical_pose", "canonical_yaw", "ClusterParams", "CropBoxParams",
    "DepthPoseParams", "estimate_pose", "FeatureParams", "IcpParams", "kabsch", "NoiseAdaptationParams",
    "OutlierParams", "params_from_dict", "params_to_dict", "PlaneParams", "PoseEstimate", "PoseEstimator",
    "preprocess", "PreprocessParams", "RansacParams", "replace_params", "RoviModelsSource", "SYMMETRY_ORDER",
    "SyntheticModelSource", "tilt_of", "UprightParams", "VoxelGridParams", "yaw_error", "yaw_of",
]
