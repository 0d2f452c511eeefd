"""Model files by name: the model cloud, the visual mesh and the metadata."""
from __future__ import annotations

from typing import Dict, Tuple

import numpy as np
from ros_utils.params import ConfigError, load_yaml_file

from .exceptions import ModelFileError, UnknownModelError
from .mesh import read_obj
from .paths import model_path
from .pcd import read_pcd


def model_info(name: str) -> Dict:
    """models/<name>/model.yaml as a dict (mass, inertia, friction, symmetry, dimensions, sensor data)."""
    path = model_path(name) / "model.yaml"
    try:
        info = load_yaml_file(path, what="model metadata file")
    except ConfigError as error:
        raise ModelFileError(str(error)) from error
    if not isinstance(info, dict) or info.get("name") != name:
        raise ModelFileError(f"{path}: not the metadata of model {name!r}")
    return info


def model_cloud(name: str) -> np.ndarray:
    """The model cloud of an object model, (N, 3) float64 [m] in the model frame (z up)."""
    info = model_info(name)
    if "cloud" not in info:
        raise UnknownModelError(f"model {name!r} is a {info.get('kind', '?')} and has no model cloud")
    return read_pcd(model_path(name) / info["cloud"]["file"])


def model_visual_mesh(name: str) -> Tuple[np.ndarray, np.ndarray]:
    """All visual OBJ meshes of a model (model.yaml's files.visuals, each in the model frame), concatenated:
    vertices (V, 3) [m] and triangle faces (F, 3) indexing them."""
    info = model_info(name)
    vertices, faces = [], []
    for rel in info["files"]["visuals"]:
        v, f = read_obj(model_path(name) / rel)
        faces.append(f + sum(len(x) for x in vertices))
        vertices.append(v)
    return np.vstack(vertices), np.vstack(faces)
