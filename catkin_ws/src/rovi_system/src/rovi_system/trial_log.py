"""Append-only CSV of experiment trials: each row is flushed to disk as soon as its trial ends, so a
killed run loses nothing, and ``completed_trials`` lets ``--resume`` continue where it stopped."""
from __future__ import annotations

import csv
import os
from pathlib import Path


class TrialLog:
    """A CSV file with a fixed header; ``append`` writes and fsyncs one row."""

    def __init__(self, path, fieldnames: list[str], resume: bool = False):
        self.path = Path(path)
        self.fieldnames = list(fieldnames)
        if self.path.exists() and resume:
            with self.path.open(newline="") as handle:
                header = next(csv.reader(handle), None)
            if header != self.fieldnames:
                raise ValueError(f"{self.path}: cannot resume, its columns {header} differ from {self.fieldnames}")
        elif self.path.exists() and self.path.stat().st_size > 0:
            raise FileExistsError(f"{self.path} exists: pass --resume to continue it, or choose another --out")
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("w", newline="") as handle:
                csv.DictWriter(handle, self.fieldnames).writeheader()

    def rows(self) -> list[dict]:
        with self.path.open(newline="") as handle:
            return list(csv.DictReader(handle))

    def completed_trials(self, key: str = "trial") -> set[int]:
        return {int(row[key]) for row in self.rows() if row.get(key, "") != ""}

    def append(self, row: dict) -> None:
        unknown = set(row) - set(self.fieldnames)
        if unknown:
            raise ValueError(f"{self.path}: row has unknown columns {sorted(unknown)}")
        with self.path.open("a", newline="") as handle:
            csv.DictWriter(handle, self.fieldnames).writerow(row)
            handle.flush()
            os.fsync(handle.fileno())
