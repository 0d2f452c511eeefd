"""rovi_models: the ROVI workcell models and world.

- ``list_models()``: the model names; ``model_path(name)`` (folder, Path), ``model_urdf(name)`` (str),
  ``model_cloud(name)`` ((N, 3) float64 [m], model frame), ``model_info(name)`` (model.yaml as a dict),
  ``model_visual_mesh(name)`` ((vertices, faces) of its visual OBJs, model frame);
- ``load_world(path=None) -> World`` (models/worlds/workcell.world by default);
- ``rovi_models.generate``: the generator (``rosrun rovi_models generate_models --help``).
A model name is a plain name from list_models(); anything else raises UnknownModelError (a ValueError).
"""
from .exceptions import ModelFileError, RoviModelsError, UnknownModelError, WorldFormatError
from .models import model_cloud, model_info, model_visual_mesh
from .paths import MODEL_NAMES, default_models_dir, list_models, model_path, model_urdf
from .world import Model, Robot, Sensor, SensorNoise, World, load_world

__all__ = ["ModelFileError", "RoviModelsError", "UnknownModelError", "WorldFormatError", "MODEL_NAMES",
           "default_models_dir", "list_models", "model_path", "model_urdf", "model_cloud", "model_info",
           "model_visual_mesh", "Model", "Robot", "Sensor", "SensorNoise", "World", "load_world"]
