"""The campaign manifest DIR/campaign.json: what made a campaign's rows, written before its first trial, so that
``--resume`` continues only the same campaign.

``COMPARED`` fields, in the order ``check`` compares them (the first difference is named, as a dotted path):
format, experiment, seed, scenarios (name and sha256 of each scenario file's bytes, from the experiment's
``manifest`` hook; [] for an experiment without scenarios), flags (every command-line option that can change a row:
argparse's dests less ``NOT_FLAGS`` and the experiment's ``manifest_ignore``; a path option is its file's sha256),
estimator (hook; "" if none), config (the resolved experiment config, as in summary.json), config_sha256 (its
hash), fieldnames (the trials.csv header). plan_size and plan_sha256 (the trial keys) are written beside them but
not compared: the plan follows from the flags and the config, which are, and a mode that plans only the recorded
rows (planning_sampling --summarize-only of a stopped run) must still match.

``info`` is recorded, not compared: software_version (``git describe --dirty`` names no edit of a dirty tree, so it
cannot tell two versions apart, and refusing on it would refuse every resume after a commit; the header and the
resolved config catch the changes that reach the rows), the argv, the paths given and when the file was written.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import time
from pathlib import Path
from typing import Any, Iterable, List, Optional, Sequence, Tuple

from rovi_system.experiments.common import finite_or_none, write_text_atomic

FORMAT = 1
FILE_NAME = "campaign.json"
#: argparse dests that do not change a row: where results go, how they are shown; the seed and the config are
#: compared as fields of their own (the config resolved, not its path)
NOT_FLAGS = ("out", "resume", "trial", "no_plots", "no_progress", "quiet", "verbose", "seed", "config")
COMPARED = ("format", "experiment", "seed", "scenarios", "flags", "estimator", "config", "config_sha256", "fieldnames")
_QUOTE_CHARS = 120


class ManifestMismatch(ValueError):
    """campaign.json and this command line describe different campaigns; ``field`` is the first difference."""

    def __init__(self, message: str, field: str):
        super().__init__(message)
        self.field = field


def sha256_file(path) -> str:
    digest = hashlib.sha256()
    with Path(path).open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def canonical(value: Any) -> Any:
    """``value`` as JSON would read it back (tuples as lists, NaN as null, other objects as str)."""
    return json.loads(json.dumps(finite_or_none(value), sort_keys=True, default=str))


def sha256_of(value: Any) -> str:
    return hashlib.sha256(json.dumps(canonical(value), sort_keys=True).encode()).hexdigest()


def _flag_value(value: Any) -> Any:
    if isinstance(value, Path):                   # a path option: its content matters, not how it was spelt
        return {"sha256": sha256_file(value)} if value.is_file() else {"missing": str(value)}
    if isinstance(value, (list, tuple)):
        return [_flag_value(v) for v in value]
    return value


def flag_values(args: argparse.Namespace, ignore: Iterable[str] = ()) -> dict:
    """The options that can change a row, by dest (see the module docstring)."""
    skip = set(NOT_FLAGS) | set(ignore)
    return {dest: _flag_value(value) for dest, value in sorted(vars(args).items()) if dest not in skip}


def build(experiment: str, seed: int, config: dict, flags: dict, keys: Sequence[dict], fieldnames: Sequence[str],
          hook: Optional[dict] = None, info: Optional[dict] = None) -> dict:
    """The manifest of a campaign (``hook``: the experiment's scenarios, estimator and info)."""
    hook = dict(hook or {})
    unknown = set(hook) - {"scenarios", "estimator", "info"}
    if unknown:
        raise ValueError(f"the experiment's manifest hook returned unknown fields {sorted(unknown)}")
    manifest = {"format": FORMAT, "experiment": experiment, "seed": int(seed),
                "scenarios": hook.get("scenarios", []), "flags": flags, "estimator": hook.get("estimator", ""),
                "config": config, "config_sha256": sha256_of(config), "plan_size": len(keys),
                "plan_sha256": sha256_of(list(keys)), "fieldnames": list(fieldnames)}
    manifest["info"] = dict(info or {}, **hook.get("info", {}),
                            written_utc=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
    return canonical(manifest)


def first_difference(recorded: Any, now: Any, path: str = "") -> Optional[Tuple[str, Any, Any]]:
    """``(dotted path, recorded value, current value)`` of the first difference, None if equal."""
    if isinstance(recorded, dict) and isinstance(now, dict):
        for key in list(recorded) + [k for k in now if k not in recorded]:
            sub = f"{path}.{key}" if path else str(key)
            if key not in recorded or key not in now:
                return sub, recorded.get(key, "<absent>"), now.get(key, "<absent>")
            found = first_difference(recorded[key], now[key], sub)
            if found:
                return found
        return None
    if isinstance(recorded, list) and isinstance(now, list) and len(recorded) == len(now):
        for i, (a, b) in enumerate(zip(recorded, now)):
            found = first_difference(a, b, f"{path}[{i}]")
            if found:
                return found
        return None
    return None if recorded == now else (path, recorded, now)


def _quote(value: Any) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= _QUOTE_CHARS else text[:_QUOTE_CHARS] + "..."


def differences(recorded: dict, now: dict) -> List[Tuple[str, Any, Any]]:
    """The first difference of each compared field, in ``COMPARED`` order."""
    found = [first_difference(recorded.get(f, "<absent>"), now.get(f, "<absent>"), f) for f in COMPARED]
    return [d for d in found if d is not None]


def describe(difference: Tuple[str, Any, Any]) -> str:
    field, was, is_now = difference
    return f"field '{field}' is {_quote(was)} in {FILE_NAME} but {_quote(is_now)} now"


def check(recorded: dict, now: dict, out_dir: Path) -> None:
    """Raise ManifestMismatch naming the first compared field in which the campaigns differ."""
    found = differences(recorded, now)
    if found:
        raise ManifestMismatch(f"cannot resume {out_dir}: {describe(found[0])}", found[0][0])


def read(path: Path) -> dict:
    """A campaign.json; ValueError naming the file if it is not a manifest."""
    try:
        manifest = json.loads(Path(path).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"{path}: not a readable campaign manifest ({error})") from error
    if not isinstance(manifest, dict) or "format" not in manifest:
        raise ValueError(f"{path}: not a campaign manifest (no 'format' field)")
    return manifest


def write(path: Path, manifest: dict) -> None:
    """Atomically (``common.write_text_atomic``)."""
    write_text_atomic(path, json.dumps(manifest, indent=2) + "\n")
