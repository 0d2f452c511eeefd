"""Helpers shared by the experiment modules: the software version stamp, JSON-safe values, atomic writes."""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from rovi_system.atomic_file import write_bytes_atomic


def software_version() -> str:
    """``git describe --always --dirty`` of the checkout holding this file, or "unknown"."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=Path(__file__).resolve().parent,
                             capture_output=True, text=True, timeout=5, check=True)
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def finite_or_none(value):
    """NaN and infinities become None (JSON null), recursively through dicts, lists and tuples."""
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    return value



def write_text_atomic(path, text: str) -> None:
    """``path`` holds either its old content or all of ``text``, never a part (``atomic_file``)."""
    write_bytes_atomic(path, text.encode())
