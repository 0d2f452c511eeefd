"""Image-based pose estimation with LineMod (OpenCV rgbd ColorGradient) for the top camera.

No ROS imports: usable without a roscore. See linemod.py for the pipeline.
"""
from .camera import PinholeCamera, look_at, top_camera
from .exceptions import LinemodError, LinemodParamError, TemplateCacheError
from .identify import MultiLinemod, MultiLinemodParams
from .linemod import (Detection, DetectorParams, LinemodDetector, LinemodModel, LinemodTrainer, PoseEstimate,
                      TrainerParams)
from .objects import ObjectModel, bottle_model, milk_model, object_model
from .pad_foreground import PadForeground, PadForegroundParams
from .render import (ObjectRenderer, PybulletObjectRenderer, PybulletWorkcellCamera, RenderParams, SceneCamera,
                     add_gaussian_noise)
from .silhouette import ForegroundParams, RefineParams
from .templates import (GridParams, TemplateSet, ViewSphereParams, cache_key, cached_templates, generate_offline,
                        generate_online, load_template_set, save_template_set)

__all__ = [
    "PinholeCamera", "look_at", "top_camera", "LinemodError", "LinemodParamError", "TemplateCacheError", "Detection",
    "DetectorParams", "LinemodDetector", "LinemodModel", "LinemodTrainer", "PoseEstimate", "TrainerParams",
    "ObjectModel", "bottle_model", "milk_model", "object_model", "ObjectRenderer", "PybulletObjectRenderer",
    "PybulletWorkcellCamera", "PadForeground", "PadForegroundParams",
    "RenderParams", "SceneCamera", "add_gaussian_noise", "ForegroundParams", "RefineParams", "GridParams",
    "TemplateSet", "ViewSphereParams", "cache_key", "cached_templates", "generate_offline", "generate_online",
    "load_template_set", "save_template_set", "MultiLinemod", "MultiLinemodParams",
]
