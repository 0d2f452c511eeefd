"""Atomic file replacement: a reader (or a killed run) sees a file's old content or its new one, never a part."""
from __future__ import annotations

import os
from pathlib import Path


def write_bytes_atomic(path, data: bytes) -> None:
    """Replace ``path`` by ``data``: a temporary file beside it, fsynced, renamed over it, then the folder fsynced."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    with tmp.open("wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
