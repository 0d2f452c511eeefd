"""Where the generated models live, and name -> file resolution (plain names only)."""
from __future__ import annotations

import os
from pathlib import Path
from typing import List

from .exceptions import UnknownModelError

# the one list of the models (the generator builds exactly these; test_generator checks it)
OBJECT_MODEL_NAMES = ("table", "milk", "bottle", "mug", "coffecan", "crate", "package", "can")
SENSOR_MODEL_NAMES = ("camera", "kinect", "stereo_camera", "projector")
MODEL_NAMES = OBJECT_MODEL_NAMES + SENSOR_MODEL_NAMES
MODELS_DIR_ENV = "ROVI_MODELS_DIR"


def default_models_dir() -> Path:
    """The models folder: $ROVI_MODELS_DIR if set, else $ROVI_ROOT/models, else the repository's
    models/ folder found from this source file (catkin_ws/src/rovi_models/src/rovi_models/)."""
    if os.environ.get(MODELS_DIR_ENV):
        return Path(os.environ[MODELS_DIR_ENV])
    if os.environ.get("ROVI_ROOT"):
        return Path(os.environ["ROVI_ROOT"]) / "models"
    return Path(__file__).resolve().parents[5] / "models"


def check_name(name) -> str:
    """Return name if it is a known plain model name, else raise UnknownModelError (a ValueError)."""
    known = ", ".join(MODEL_NAMES)
    if not isinstance(name, str):
        raise UnknownModelError(f"model name must be a string, got {type(name).__name__}; known models: {known}")
    if "/" in name or "\\" in name or os.sep in name or ".." in name or name in ("", "."):
        raise UnknownModelError(f"model name {name!r} is not a plain name (no path separators or '..'); "
                                f"known models: {known}")
    if name not in MODEL_NAMES:
        raise UnknownModelError(f"unknown model {name!r}; known models: {known}")
    return name


def list_models() -> List[str]:
    """The names of all models (objects first, then sensors)."""
    return list(MODEL_NAMES)


def model_path(name: str) -> Path:
    """The folder of a model, models/<name>/ (checked to exist)."""
    folder = default_models_dir() / check_name(name)
    if not folder.is_dir():
        raise UnknownModelError(f"model {name!r} has no folder {folder}; run `rosrun rovi_models generate_models`")
    return folder


def model_urdf(name: str) -> str:
    """The path of models/<name>/model.urdf as a str (ready for pybullet.loadURDF)."""
    return str(model_path(name) / "model.urdf")
