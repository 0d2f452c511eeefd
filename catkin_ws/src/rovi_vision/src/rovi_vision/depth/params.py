"""Parameters of the depth pose-estimation pipeline, one struct per stage.

The structs are the C++ core's (include/rovi_vision/depth/params.hpp), bound directly: their fields,
units and ranges are documented there and on each bound field, and ``validate()`` (C++) raises
ValueError naming section, field and value. Every length is derived from one voxel size,
``DepthPoseParams.voxel_m``: fields ending in ``_voxels`` are multiples of it; absolute quantities (the
crop box, the sensor viewpoint) are in metres in the world frame. ``to_core()`` resolves them into the
core's EstimatorParams (metres).

Only what must be Python lives here: loading a mapping (YAML, ROS parameters) into the structs with the
errors of ``ros_utils.params`` (unknown keys, wrong types), ``to_dict`` and ``replace``.
"""
from __future__ import annotations

import copy
import math
from typing import List

from ros_utils.params import ConfigError
from rovi_vision import _core

(CropBoxParams, VoxelGridParams, OutlierParams, PlaneParams, PreprocessParams, FeatureParams, RansacParams, IcpParams,
 UprightParams, ClusterParams, NoiseAdaptationParams, AcceptanceParams, DepthPoseParams) = (
    getattr(_core.config, name) for name in (
        "CropBoxParams", "VoxelGridParams", "OutlierParams", "PlaneParams", "PreprocessParams", "FeatureParams",
        "RansacParams", "IcpParams", "UprightParams", "ClusterParams", "NoiseAdaptationParams", "AcceptanceParams",
        "DepthPoseParams"))


def field_names(params_type) -> List[str]:
    """The bound fields of a parameter struct type, in declaration order."""
    return [name for name, value in vars(params_type).items() if isinstance(value, property)]


def is_params(value) -> bool:
    """Whether value is one of the bound parameter structs."""
    return type(value).__module__ == _core.config.__name__


def to_dict(params) -> dict:
    """A plain nested dict of a parameter struct (tuples as lists), for YAML/JSON next to results."""
    out = {}
    for name in field_names(type(params)):
        value = getattr(params, name)
        out[name] = to_dict(value) if is_params(value) else (list(value) if isinstance(value, (list, tuple))
                                                             else value)
    return out


def replace(params, **changes):
    """A copy of ``params`` with the given fields replaced (as ``dataclasses.replace``)."""
    out = copy.copy(params)
    for name, value in changes.items():
        if name not in field_names(type(params)):
            raise TypeError(f"{type(params).__name__} has no field {name!r}")
        setattr(out, name, value)
    return out


def _checked(value, current, key: str, where: str):
    """value type-checked against the field's current value (the type the core declares)."""
    def fail(expected):
        return ConfigError(f"{where}: '{key}' must be {expected}, got {type(value).__name__} {value!r}")

    if isinstance(current, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: '{key}' must be true or false, got {value!r}")
    elif current is None or isinstance(current, int):  # None: an optional integer (symmetry_order)
        if (value is not None or current is not None) and (isinstance(value, bool) or not isinstance(value, int)):
            raise fail("an integer")
    elif isinstance(current, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise fail("a number")
        if not math.isfinite(value):
            raise ConfigError(f"{where}: '{key}' must be finite, got {value!r}")
        value = float(value)
    elif isinstance(current, str):
        if not isinstance(value, str):
            raise fail("a string")
    elif isinstance(current, list):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: '{key}' must be a list, got {type(value).__name__} {value!r}")
        if current and not isinstance(current[0], str) and len(value) != len(current):
            raise ConfigError(f"{where}: '{key}' must have {len(current)} elements, got {len(value)}")
        item = current[0] if current else None
        value = [_checked(v, item, f"{key}[{i}]", where) for i, v in enumerate(value)] if current else list(value)
    return value


def from_dict(params_type=DepthPoseParams, mapping=None, where: str = "config"):
    """A ``params_type`` (default DepthPoseParams) with defaults overridden by ``mapping`` (nested keys for
    nested structs), validated. ConfigError names the key and ``where`` for unknown keys, wrong types and
    out-of-range values."""
    params = params_type()
    mapping = {} if mapping is None else mapping
    if not isinstance(mapping, dict):
        raise ConfigError(f"{where}: expected a mapping, got {type(mapping).__name__}")
    names = field_names(params_type)
    unknown = sorted(set(mapping) - set(names))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; valid keys are {sorted(names)}")
    for key, value in mapping.items():
        current = getattr(params, key)
        if is_params(current):
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: '{key}' must be a mapping, got {type(value).__name__}")
            value = from_dict(type(current), value, f"{where}/{key}")
        else:
            value = _checked(value, current, key, where)
        try:
            setattr(params, key, value)
        except TypeError as error:  # what the binding cannot convert
            raise ConfigError(f"{where}: '{key}' has an invalid value {value!r}: {error}") from error
    try:
        params.validate()
    except ValueError as error:
        raise ConfigError(f"{where}: {error}") from error
    return params
