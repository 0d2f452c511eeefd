"""Where model clouds come from. A model source is any object with ``list_models() -> list[str]``
and ``model_cloud(name) -> (N,3)`` (object frame: z up, origin at the bottom centre), so tests and
tools can inject their own. The default is ``rovi_models`` (the project's model package)."""
from __future__ import annotations

import dataclasses
from typing import Dict, Protocol

import numpy as np

from rovi_vision.depth import synthetic
from rovi_vision.exceptions import ModelSourceError, UnknownModelError

#: Rotational symmetry order about z of the models (1: none, 0: continuous), as their model.yaml says; the coffee
#: can, a static obstacle the pipeline never picks, keeps 1 as before.
SYMMETRY_ORDER: Dict[str, int] = {"milk": 2, "bottle": 0, "package": 2, "can": 0, "coffecan": 1, "mug": 1}


class ModelSource(Protocol):
    def list_models(self) -> list: ...

    def model_cloud(self, name: str) -> np.ndarray: ...


class RoviModelsSource:
    """Model clouds from the rovi_models package (``models/<name>/<name>.pcd``)."""

    def __init__(self):
        try:
            import rovi_models
        except ImportError as error:
            raise ModelSourceError(
                "rovi_models is not importable, so no model clouds are available; build rovi_models or pass "
                "model_source= (e.g. rovi_vision.depth.models.SyntheticModelSource())") from error
        self._models = rovi_models

    def list_models(self) -> list:
        return list(self._models.list_models())

    def model_cloud(self, name: str) -> np.ndarray:
        return np.asarray(self._models.model_cloud(name), dtype=float)

    def graspable_models(self) -> list:
        """The movable objects with a cloud (model.yaml: kind object, static false, a cloud file)."""
        out = []
        for name in self.list_models():
            info = self._models.model_info(name)
            if info.get("kind") == "object" and not info.get("static", True) and info.get("cloud"):
                out.append(name)
        return out


@dataclasses.dataclass
class SyntheticModelSource:
    """Clouds sampled from analytic shapes: the milk carton (71 x 71 x 220.5 mm gable-top box) and a
    bottle-sized cylinder. For tests, and until rovi_models provides the real clouds."""

    spacing_m: float = 0.002
    seed: int = 0

    SHAPES = {"milk": synthetic.MILK, "bottle": synthetic.Cylinder()}

    def list_models(self) -> list:
        return sorted(self.SHAPES)

    def model_cloud(self, name: str) -> np.ndarray:
        if name not in self.SHAPES:
            raise UnknownModelError(name, self.list_models())
        return self.SHAPES[name].sample_surface(self.spacing_m, self.seed)


def graspable_models(source: ModelSource) -> list:
    """The source's graspable models: its own ``graspable_models()`` where it has one, else all its models."""
    method = getattr(source, "graspable_models", None)
    return list(method()) if callable(method) else list(source.list_models())


def load_model_cloud(source: ModelSource, name: str) -> np.ndarray:
    """The model's (N,3) float64 cloud, UnknownModelError (listing the known models) for a bad name."""
    known = list(source.list_models())
    if name not in known:
        raise UnknownModelError(name, known)
    cloud = np.asarray(source.model_cloud(name), dtype=float)
    if cloud.ndim != 2 or cloud.shape[1] != 3 or cloud.shape[0] == 0:
        raise ModelSourceError(f"model {name!r}: the source returned a cloud of shape {cloud.shape}, expected (N,3)")
    if not np.all(np.isfinite(cloud)):
        raise ModelSourceError(f"model {name!r}: the source returned a cloud with NaN or infinite values")
    return cloud
