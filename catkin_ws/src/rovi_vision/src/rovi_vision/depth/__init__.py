"""Depth-based pose estimation: preprocessing, descriptors, RANSAC and ICP (C++ core on PCL)."""
from rovi_vision.depth.estimator import PoseEstimate, PoseEstimator, as_cloud, estimate_pose, kabsch, preprocess
from rovi_vision.depth.models import SYMMETRY_ORDER, RoviModelsSource, SyntheticModelSource
from rovi_vision.depth.params import (AcceptanceParams, ClusterParams, CropBoxParams, DepthPoseParams, FeatureParams,
                                      IcpParams, NoiseAdaptationParams, OutlierParams, PlaneParams, PreprocessParams,
                                      RansacParams, UprightParams, VoxelGridParams)
from rovi_vision.depth.symmetry import canonical_pose, canonical_yaw, tilt_of, yaw_error, yaw_of

__all__ = [
    "AcceptanceParams", "ClusterParams", "CropBoxParams", "DepthPoseParams", "FeatureParams", "IcpParams",
    "NoiseAdaptationParams", "OutlierParams", "PlaneParams", "PoseEstimate", "PoseEstimator", "PreprocessParams",
    "RansacParams", "RoviModelsSource", "SYMMETRY_ORDER", "SyntheticModelSource", "UprightParams", "VoxelGridParams",
    "as_cloud", "canonical_pose", "canonical_yaw", "estimate_pose", "kabsch", "preprocess", "tilt_of", "yaw_error",
    "yaw_of",
]
