"""Typed, validated configuration from dicts, YAML files and the ROS parameter server.

A component declares one dataclass with defaults; ``load_config(Config, mapping, where)`` fills it
from a mapping, rejecting unknown keys and values of the wrong type with a ``ConfigError`` that names
the key and where it came from (like an OMPL ParamSet). Nested dataclasses load from nested mappings.
A dataclass may define ``validate(self)`` that raises ``ValueError`` for out-of-range values.

Every YAML file (configs, scenarios, model metadata) is read by ``load_yaml_file``, which refuses what would
hang or exhaust the process before it starts (issue 12): anything but a regular file, more than ``MAX_YAML_BYTES``,
nesting deeper than ``MAX_YAML_DEPTH``, aliases that expand to more than ``MAX_YAML_ALIAS_NODES`` nodes (the
"billion laughs"). Error messages quote at most ~200 characters of a value (``short_repr``). User-given names
(scenarios, model instances) are ``check_name``'s plain identifiers.

Only nodes call ``from_ros_params``; libraries receive the loaded dataclass.
"""
from __future__ import annotations

import dataclasses
import math
import os
import re
import reprlib
import stat
import typing
from pathlib import Path

import yaml

# libyaml's loader when PyYAML was built with it: ~9x faster than the pure-Python one (230 kB: 0.31 vs 2.8 s CPU)
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
MAX_YAML_BYTES = 1 << 20          # our largest config is 8 kB
# libyaml's scanner costs O(depth) per token (quadratic on "[[[[..."), and the C composer recurses once per level
# (a segfault at ~100 000); ours nest 5 deep
MAX_YAML_DEPTH = 64
MAX_YAML_ALIAS_NODES = 100_000    # nodes that aliases may add, each alias counted with its anchor's whole subtree
SHORT_REPR_LIMIT = 200
NAME_PATTERN = re.compile(r"[A-Za-z0-9_]{1,64}")
SEED_LIMIT = 2 ** 32              # numpy's SeedSequence entropy and pybullet's seeds are uint32

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother, _REPR.maxlong = 3, 120, 120, 60
_REPR.maxdict = _REPR.maxlist = _REPR.maxtuple = _REPR.maxset = _REPR.maxfrozenset = 8


class ConfigError(ValueError):
    """A configuration value that is missing, unknown, of the wrong type or out of range."""


def short_repr(value, limit: int = SHORT_REPR_LIMIT) -> str:
    """repr(value) for an error message: at most ``limit`` characters, however large or deep the value (reprlib
    stops early, so a huge or self-referencing value costs nothing)."""
    try:
        text = _REPR.repr(value)
    except Exception:  # a repr that raises (e.g. an int over Python's 4300-digit str limit): name the type only
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[:max(limit - 3, 0)] + "..."


def short_text(text, limit: int = SHORT_REPR_LIMIT) -> str:
    """str(text) cut to ``limit`` characters (for paths and names in messages)."""
    text = str(text)
    return text if len(text) <= limit else text[:max(limit - 3, 0)] + "..."


def check_name(value, field: str, where: str) -> str:
    """``value`` if it is a plain name, 1 to 64 of [A-Za-z0-9_] (no path separators, dots or spaces: it becomes a
    model name in the simulator, a CSV cell and a file name); else a ConfigError naming ``where`` and ``field``."""
    if not isinstance(value, str) or NAME_PATTERN.fullmatch(value) is None:
        shown = f"{type(value).__name__} {short_repr(value)}" if not isinstance(value, str) else short_repr(value)
        length = f" ({len(value)} characters)" if isinstance(value, str) else ""
        raise ConfigError(f"{where}: field '{field}': {shown}{length} is not a valid name: 1 to 64 characters "
                          f"from A-Z, a-z, 0-9 and _")
    return value


def check_seed(value, field: str, where: str) -> int:
    """``value`` if it is an integer seed in [0, 2**32); else a ConfigError naming ``where`` and ``field``."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < SEED_LIMIT:
        raise ConfigError(f"{where}: field '{field}': seed must be an integer in [0, 2**32), got {short_repr(value)}")
    return value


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
        raise ConfigError(errors[0] if errors else f"{where}: '{key}' has an invalid value {short_repr(value)}")
    if dataclasses.is_dataclass(annotation):
        if isinstance(value, annotation):
            return value
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: '{key}' must be a mapping, got {type(value).__name__}")
        return load_config(annotation, value, f"{where}/{key}")
    if origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: '{key}' must be a list, got {type(value).__name__} {short_repr(value)}")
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
            raise ConfigError(f"{where}: '{key}' must be a number, got {type(value).__name__} {short_repr(value)}")
        if not math.isfinite(value):
            raise ConfigError(f"{where}: '{key}' must be finite, got {short_repr(value)}")
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: '{key}' must be an integer, got {type(value).__name__} {short_repr(value)}")
        return value
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: '{key}' must be true or false, got {short_repr(value)}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: '{key}' must be a string, got {type(value).__name__} {short_repr(value)}")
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
    unknown = sorted(set(mapping) - set(fields), key=repr)    # YAML keys need not be strings, nor comparable
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {short_repr(unknown)}; valid keys are {sorted(fields)}")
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


def _read_bounded(path: Path, max_bytes: int, what: str) -> str:
    """The text of the regular file ``path``: its type and size checked before a byte is read."""
    shown = short_text(path)

    def check(status: os.stat_result):
        if not stat.S_ISREG(status.st_mode):
            kind = "a directory" if stat.S_ISDIR(status.st_mode) else "a FIFO" if stat.S_ISFIFO(status.st_mode) \
                else "a device" if stat.S_ISCHR(status.st_mode) or stat.S_ISBLK(status.st_mode) else "not a file"
            raise ConfigError(f"{shown}: the {what} is {kind}, not a regular file")
        if status.st_size > max_bytes:
            raise ConfigError(f"{shown}: the {what} has {status.st_size} bytes, more than the limit of {max_bytes}")

    try:
        check(os.stat(path))        # a FIFO or a device is never opened, a 50 MB file never read
        # O_NONBLOCK: should the path turn into a FIFO after the stat, open does not wait for a writer
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except (FileNotFoundError, NotADirectoryError) as error:
        raise ConfigError(f"{shown}: no such {what}") from error
    except ConfigError:
        raise
    except OSError as error:
        raise ConfigError(f"{shown}: cannot open the {what}: {error.strerror}") from error
    with os.fdopen(fd, "rb") as handle:
        try:
            check(os.fstat(fd))     # the file opened is the one checked
            data = handle.read(max_bytes + 1)
        except OSError as error:
            raise ConfigError(f"{shown}: cannot read the {what}: {error.strerror}") from error
    if len(data) > max_bytes:       # it grew after the stat
        raise ConfigError(f"{shown}: the {what} has more than {max_bytes} bytes, the limit")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ConfigError(f"{shown}: the {what} is not UTF-8 text (byte {error.start})") from error


def _check_structure(text: str, shown: str, max_depth: int, max_alias_nodes: int) -> None:
    """Walk the YAML events (libyaml parses lazily, so this stops at the first excess): nesting depth, and the
    nodes that aliases add, each alias counting its anchor's whole subtree (shared references counted each time)."""
    sizes = {}                      # anchor -> node count of its subtree, aliases expanded
    stack = []                      # [anchor, node count so far] per open collection
    added = 0
    for event in yaml.parse(text, Loader=SAFE_LOADER):
        if isinstance(event, yaml.CollectionStartEvent):
            stack.append([event.anchor, 1])
            if len(stack) > max_depth:
                raise ConfigError(f"{shown}: YAML nested deeper than {max_depth} levels "
                                  f"(line {event.start_mark.line + 1})")
            continue
        if isinstance(event, yaml.CollectionEndEvent):
            anchor, count = stack.pop()
        elif isinstance(event, yaml.ScalarEvent):
            anchor, count = event.anchor, 1
        elif isinstance(event, yaml.AliasEvent):
            if any(entry[0] == event.anchor for entry in stack):    # inside its own anchor: endless
                raise ConfigError(f"{shown}: recursive YAML alias *{short_text(event.anchor, 64)} "
                                  f"(line {event.start_mark.line + 1})")
            if event.anchor not in sizes:   # undefined: the loader says so
                continue
            anchor, count = None, sizes[event.anchor]
            added += count
            if added > max_alias_nodes:
                raise ConfigError(f"{shown}: YAML aliases expand to more than {max_alias_nodes} nodes "
                                  f"(line {event.start_mark.line + 1}); write the values out")
        else:                       # stream and document events
            continue
        if anchor is not None:
            sizes[anchor] = count
        if stack:
            stack[-1][1] += count


def load_yaml_file(path, max_bytes: int = MAX_YAML_BYTES, what: str = "file", max_depth: int = MAX_YAML_DEPTH,
                   max_alias_nodes: int = MAX_YAML_ALIAS_NODES):
    """The YAML document in ``path`` (None if empty), safely: plain types only (a safe loader, libyaml's if built),
    a regular file of at most ``max_bytes``, nesting and alias expansion bounded. Anything else raises a
    ConfigError naming the path (``what`` names the kind of file in the message, e.g. "scenario file")."""
    path = Path(path)
    shown = short_text(path)
    text = _read_bounded(path, max_bytes, what)
    try:
        _check_structure(text, shown, max_depth, max_alias_nodes)
        return yaml.load(text, Loader=SAFE_LOADER)
    except yaml.YAMLError as error:
        raise ConfigError(f"{shown}: invalid YAML: {short_text(error, 400)}") from error
    except (ValueError, OverflowError) as error:   # a constructor's: an int over 4300 digits, a bad date
        if isinstance(error, ConfigError):
            raise
        raise ConfigError(f"{shown}: invalid YAML value: {short_text(error, 400)}") from error


def load_yaml_config(config_type, path, section: str | None = None):
    """Load a dataclass from a YAML file (optionally one top-level section of it), read by ``load_yaml_file``."""
    path = Path(path)
    data = load_yaml_file(path)
    data = {} if data is None else data
    where = short_text(path)
    if section is not None:
        if not isinstance(data, dict):
            raise ConfigError(f"{where}: expected a mapping at the top level, got {type(data).__name__}")
        if section not in data:
            raise ConfigError(f"{where}: missing section '{section}'")
        data, where = data[section], f"{where}:{section}"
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
