"""Reading and writing PCL's PCD v0.7 point-cloud files (ascii and binary; float32 x y z fields).

binary_compressed (LZF) files are rejected with a clear error: rovi_models never writes them.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .exceptions import ModelFileError

_HEADER_KEYS = ("VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA")
_NUMPY_TYPE = {("F", 4): "<f4", ("F", 8): "<f8", ("I", 1): "<i1", ("I", 2): "<i2", ("I", 4): "<i4",
               ("I", 8): "<i8", ("U", 1): "<u1", ("U", 2): "<u2", ("U", 4): "<u4", ("U", 8): "<u8"}


def write_pcd(path, points_m, binary: bool = True) -> None:
    """Write an (N, 3) array of points [m] as an unorganised PCD v0.7 cloud of float32 x y z."""
    points = np.asarray(points_m, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ModelFileError(f"write_pcd({path}): expected an (N, 3) array, got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        raise ModelFileError(f"write_pcd({path}): points contain NaN or inf")
    n = len(points)
    header = ("# .PCD v0.7 - Point Cloud Data file format\n"
              "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\n"
              f"DATA {'binary' if binary else 'ascii'}\n")
    data32 = points.astype("<f4")
    with open(path, "wb") as stream:
        stream.write(header.encode("ascii"))
        if binary:
            stream.write(data32.tobytes())
        else:
            stream.write("".join(f"{x:.7g} {y:.7g} {z:.7g}\n" for x, y, z in data32).encode("ascii"))


def _parse_header(path: Path, raw: bytes):
    header = {}
    offset = 0
    while True:
        end = raw.find(b"\n", offset)
        if end < 0:
            raise ModelFileError(f"{path}: PCD header ends before its DATA line")
        line = raw[offset:end].decode("ascii", errors="replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        key, _, value = line.partition(" ")
        if key not in _HEADER_KEYS:
            raise ModelFileError(f"{path}: unknown PCD header key {key!r}")
        header[key] = value.split()
        if key == "DATA":
            return header, offset


def read_pcd(path, fields=("x", "y", "z")) -> np.ndarray:
    """Read the given fields of a PCD file (ascii or binary) as an (N, len(fields)) float64 array.

    Points with a NaN in any requested field are dropped (PCL marks invalid points that way).
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise ModelFileError(f"cannot read PCD file {path}: {error}") from error
    header, offset = _parse_header(path, raw)
    for key in ("FIELDS", "SIZE", "TYPE", "POINTS", "DATA"):
        if key not in header:
            raise ModelFileError(f"{path}: PCD header lacks {key}")
    names = header["FIELDS"]
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(names))]
    sizes = [int(s) for s in header["SIZE"]]
    types = header["TYPE"]
    if not len(names) == len(sizes) == len(types) == len(counts):
        raise ModelFileError(f"{path}: FIELDS, SIZE, TYPE and COUNT have different lengths")
    missing = [f for f in fields if f not in names]
    if missing:
        raise ModelFileError(f"{path}: PCD has fields {names}, lacks {missing}")
    n = int(header["POINTS"][0])
    kind = header["DATA"][0]
    columns = []  # (name, first column index, numpy type)
    col = 0
    for name, size, typ, count in zip(names, sizes, types, counts):
        if (typ, size) not in _NUMPY_TYPE:
            raise ModelFileError(f"{path}: unsupported PCD field type {typ}{size} for {name}")
        columns.append((name, col, _NUMPY_TYPE[(typ, size)], count))
        col += count
    if kind == "ascii":
        text = raw[offset:].decode("ascii").split()
        if len(text) < n * col:
            raise ModelFileError(f"{path}: ascii PCD has {len(text)} values, expected {n * col}")
        table = np.array(text[:n * col], dtype=float).reshape(n, col)
        out = np.column_stack([table[:, next(c for nm, c, _, _ in columns if nm == f)] for f in fields])
    elif kind == "binary":
        dtype = np.dtype([(name, typ, (count,)) if count > 1 else (name, typ)
                          for name, _, typ, count in columns])
        if len(raw) - offset < n * dtype.itemsize:
            raise ModelFileError(f"{path}: binary PCD is truncated ({len(raw) - offset} bytes for {n} points)")
        records = np.frombuffer(raw, dtype=dtype, count=n, offset=offset)
        out = np.column_stack([records[f].astype(float) for f in fields])
    else:
        raise ModelFileError(f"{path}: PCD DATA {kind!r} is not supported (ascii or binary only)")
    return out[np.all(np.isfinite(out), axis=1)].reshape(-1, len(fields))
