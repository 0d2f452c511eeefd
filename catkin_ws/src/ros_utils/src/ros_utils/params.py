"""Typed, validated configuration from dicts, YAML files and the ROS parameter server.

A component declares one dataclass with defaults; ``load_config(Config, mapping, where)`` fills it
from a mapping, rejecting unknown keys and values of the wrong type with a ``ConfigError`` that names
the key and where it came from (like an OMPL ParamSet). Nested dataclasses load from nested mappings.
A dataclass may define ``validate(self)`` that raises ``ValueError`` for out-of-range values.

Only nodes call ``from_ros_params``; libraries receive the loaded dataclass.
"""
from __future__ import annotations

import dataclasses
import math
import typing
from pathlib import Path

import yaml


class ConfigError(ValueError):
    """A configuration value that is missing, unknown, of the wrong type or out of range."""


def _check_value(value, annotation, key: str, where: str):
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if annotation is typing.Any:
        return value
    if origin is typing.Union:  # Optional[X] and unions
        if value is None and type(None) in args:
            return None
        errors = []
        for option in args:
            if option is type(None):
                continue
            try:
                return _check_value(value, option, key, where)
            except ConfigError as error:
                errors.append(str(error))
        raise ConfigError(errors[0] if errors else f"{where}: '{key}' has an invalid value {value!r}")
    if dataclasses.is_dataclass(annotation):
        if isinstance(value, annotation):
            return value
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: '{key}' must be a mapping, got {type(value).__name__}")
        return load_config(annotation, value, f"{where}/{key}")
    if origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: '{key}' must be a list, got {type(value).__name__} {value!r}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise ConfigError(f"{where}: '{key}' must have {len(args)} elements, got {len(value)}")
            return tuple(_check_value(v, a, f"{key}[{i}]", where) for i, (v, a) in enumerate(zip(value, args)))
        item_type = args[0] if args else typing.Any
        items = [_check_value(v, item_type, f"{key}[{i}]", where) for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: '{key}' must be a mapping, got {type(value).__name__}")
        return dict(value)
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: '{key}' must be a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"{where}: '{key}' must be finite, got {value!r}")
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: '{key}' must be an integer, got {type(value).__name__} {value!r}")
        return value
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: '{key}' must be true or false, got {value!r}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: '{key}' must be a string, got {type(value).__name__} {value!r}")
        return value
    if isinstance(annotation, type) and not isinstance(value, annotation):
        raise ConfigError(f"{where}: '{key}' must be {annotation.__name__}, got {type(value).__name__}")
    return value


def load_config(config_type, mapping=None, where: str = "config"):
    """An instance of the dataclass ``config_type`` filled from ``mapping`` (missing keys keep defaults)."""
    if not dataclasses.is_dataclass(config_type):
        raise TypeError(f"load_config: {config_type!r} is not a dataclass type")
    mapping = {} if mapping is None else mapping
    if not isinstance(mapping, dict):
        raise ConfigError(f"{where}: expected a mapping, got {type(mapping).__name__}")
    hints = typing.get_type_hints(config_type)
    fields = {f.name: f for f in dataclasses.fields(config_type) if f.init}
    unknown = sorted(set(mapping) - set(fields))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; valid keys are {sorted(fields)}")
    values = {}
    for name, field in fields.items():
        if name in mapping:
            values[name] = _check_value(mapping[name], hints[name], name, where)
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ConfigError(f"{where}: required key '{name}' is missing")
    config = config_type(**values)
    validate = getattr(config, "validate", None)
    if callable(validate):
        try:
            validate()
        except ConfigError:
            raise
        except ValueError as error:
            raise ConfigError(f"{where}: {error}") from error
    return config


def load_yaml_config(config_type, path, section: str | None = None):
    """Load a dataclass from a YAML file (optionally one top-level section of it)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except FileNotFoundError as error:
        raise ConfigError(f"{path}: no such file") from error
    except yaml.YAMLError as error:
        raise ConfigError(f"{path}: invalid YAML: {error}") from error
    where = str(path)
    if section is not None:
        if section not in data:
            raise ConfigError(f"{path}: missing section '{section}'")
        data, where = data[section], f"{path}:{section}"
    return load_config(config_type, data, where)


def to_dict(config) -> dict:
    """A plain dict of a config dataclass (for saving the resolved config next to results)."""
    return dataclasses.asdict(config)


def from_ros_params(config_type, namespace: str = "~"):
    """Load a dataclass from the ROS parameter server namespace (private by default).

    Only the keys that the dataclass declares are read, so other parameters in the namespace
    (e.g. remappings) are ignored; unknown sub-keys of nested mappings are still rejected.
    """
    import rospy  # nodes only

    # rospy resolves "~key" (private) but not "~/key".
    prefix = namespace if namespace.endswith(("/", "~")) else namespace + "/"
    mapping = {}
    for field in dataclasses.fields(config_type):
        if rospy.has_param(prefix + field.name):
            mapping[field.name] = rospy.get_param(prefix + field.name)
    return load_config(config_type, mapping, where=rospy.resolve_name(namespace))
