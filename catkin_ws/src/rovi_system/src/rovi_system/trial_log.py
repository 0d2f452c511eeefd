"""Append-only CSV of experiment trials: each row is flushed to disk as soon as its trial ends, so a
killed run loses only the trial in flight, and ``--resume`` continues where it stopped.

On resume every row is checked: a complete row ends with a line break, has one value per column and, for the typed
key fields (``key_types``, e.g. {"trial": int}), values that parse. A killed run can tear only the last row, so a bad
last row is dropped (the file rewritten without it, atomically, every other byte kept) and its trial runs again;
a bad row before it is damage of another kind: ``MalformedRowError`` names its line, and nothing is changed.
"""
from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from rovi_system.atomic_file import write_bytes_atomic


class MalformedRowError(ValueError):
    """A row of a trials.csv that is not the last one is malformed; ``line`` is its first line (1: the header)."""

    def __init__(self, message: str, line: int):
        super().__init__(message)
        self.line = line


def _records(data: bytes):
    """``(first line, byte offset, fields or None, complete, problem)`` of each CSV record of ``data``."""
    lines = data.splitlines(keepends=True)
    offsets = [0]
    for raw in lines:
        offsets.append(offsets[-1] + len(raw))
    bad_text = set()

    def decoded():
        for i, raw in enumerate(lines):
            try:
                yield raw.decode("utf-8")
            except UnicodeDecodeError:
                bad_text.add(i)
                yield raw.decode("utf-8", errors="replace")

    reader = csv.reader(decoded())
    done = 0                                     # physical lines consumed so far
    while done < len(lines):
        try:
            fields, problem = next(reader), ""
        except StopIteration:
            break
        except csv.Error as error:
            fields, problem = None, f"unreadable CSV ({error})"
        end = max(reader.line_num, done + 1)
        if not problem and any(i in bad_text for i in range(done, end)):
            problem = "not UTF-8 text"
        yield done + 1, offsets[done], fields, lines[end - 1].endswith((b"\n", b"\r")), problem
        done = end


def _problem(fields: Optional[List[str]], complete: bool, problem: str, fieldnames: List[str],
             key_types: Dict[str, type]) -> str:
    if problem:
        return problem
    if not complete:
        return "no line break at its end (a torn write)"
    if len(fields) != len(fieldnames):
        return f"{len(fields)} values for {len(fieldnames)} columns"
    for name, kind in key_types.items():
        if name in fieldnames:
            value = fields[fieldnames.index(name)]
            try:
                if value == "":
                    raise ValueError(name)
                if kind in (int, float):
                    kind(value)
            except ValueError:
                return f"its {name} {value[:40]!r} is not a{'n' if kind is int else ''} {kind.__name__}"
    return ""


class TrialLog:
    """A CSV file with a fixed header; ``append`` writes and fsyncs one row, ``append_rows`` several at once.

    ``dropped`` (after a resume): ``(line, why)`` of the torn last row removed from the file, or None.
    """

    def __init__(self, path, fieldnames: list[str], resume: bool = False,
                 key_types: Optional[Dict[str, type]] = None):
        self.path = Path(path)
        self.fieldnames = list(fieldnames)
        self.dropped: Optional[Tuple[int, str]] = None
        if self.path.exists() and resume and self.path.stat().st_size > 0:
            self.dropped = self._check_for_resume(dict(key_types or {}))
        elif self.path.exists() and self.has_rows(self.path):
            raise FileExistsError(f"{self.path} exists: pass --resume to continue it, or choose another --out")
        else:                                    # new, empty or header-only (a run that never finished a trial)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("w", newline="") as handle:
                csv.DictWriter(handle, self.fieldnames).writeheader()

    @staticmethod
    def has_rows(path) -> bool:
        """True if ``path`` holds anything beyond its first line (the header)."""
        with Path(path).open("rb") as handle:
            handle.readline()
            return bool(handle.read(1))

    def _check_for_resume(self, key_types: Dict[str, type]) -> Optional[Tuple[int, str]]:
        data = self.path.read_bytes()
        records = list(_records(data))
        header = records[0][2] if records else None
        if header != self.fieldnames or not records[0][3]:
            raise ValueError(f"{self.path}: cannot resume, its columns {header} differ from {self.fieldnames}")
        for index, (line, offset, fields, complete, problem) in enumerate(records[1:], start=1):
            why = _problem(fields, complete, problem, self.fieldnames, key_types)
            if not why:
                continue
            if index < len(records) - 1:
                raise MalformedRowError(f"{self.path}:{line}: malformed row ({why}); only a torn last row is "
                                        f"dropped on --resume: repair or delete line {line}, or start anew", line)
            self._truncate(data[:offset])
            return line, why
        return None

    def _truncate(self, kept: bytes) -> None:
        """Replace the file by its first ``len(kept)`` bytes, atomically."""
        write_bytes_atomic(self.path, kept)

    def rows(self) -> list[dict]:
        with self.path.open(newline="") as handle:
            return list(csv.DictReader(handle))

    def completed_trials(self, key: str = "trial") -> set[int]:
        return {int(row[key]) for row in self.rows() if row.get(key, "") != ""}

    def append(self, row: dict) -> None:
        self.append_rows([row])

    def append_rows(self, rows: List[dict]) -> None:
        """All of ``rows`` in one write and one fsync (one trial's rows)."""
        for row in rows:
            unknown = set(row) - set(self.fieldnames)
            if unknown:
                raise ValueError(f"{self.path}: row has unknown columns {sorted(unknown)}")
        with self.path.open("a", newline="") as handle:
            csv.DictWriter(handle, self.fieldnames).writerows(rows)
            handle.flush()
            os.fsync(handle.fileno())
