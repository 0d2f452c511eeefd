"""Where a process's wall time goes, by what spent it: simulation stepping, rendering, planning, vision.

The code that spends the time says so at its boundary, ``with charged("planning"): ...``, and the process-wide
totals (``totals()``) grow by the wall time inside. Charges nest: an inner charge counts for its own category only
and is taken out of the enclosing one (a cloud rendered inside the estimator is rendering, not vision), so the
categories never add up to more than the wall time that passed. Callers take ``totals()`` before and after a span
(a trial's phase) and subtract: ``spent_since(before)``; whatever the span spent outside any charge is "other".

Each thread has its own stack of open charges; the totals are shared (a lock), so the charges of a sensor thread
count too. The cost of a charge is two clock reads and a dict update (about 1 us): charge calls, not inner loops.
"""
from __future__ import annotations

import contextlib
import functools
import threading
import time
from typing import Dict, Iterator

#: The categories a charge may name, in report order.
CATEGORIES = ("sim_step", "render", "planning", "vision")

_lock = threading.Lock()
_totals: Dict[str, float] = dict.fromkeys(CATEGORIES, 0.0)
_local = threading.local()


def _stack() -> list:
    stack = getattr(_local, "stack", None)
    if stack is None:
        stack = _local.stack = []
    return stack


@contextlib.contextmanager
def charged(category: str) -> Iterator[None]:
    """Charge the wall time of the block to ``category`` (one of ``CATEGORIES``), less that of nested charges."""
    if category not in _totals:
        raise ValueError(f"unknown wall-time category {category!r}; categories: {list(CATEGORIES)}")
    stack = _stack()
    frame = [0.0]                      # wall time of the charges nested in this one
    stack.append(frame)
    t0 = time.perf_counter()
    try:
        yield
    finally:
        elapsed_s = time.perf_counter() - t0
        stack.pop()
        if stack:
            stack[-1][0] += elapsed_s
        with _lock:
            _totals[category] += elapsed_s - frame[0]


def totals() -> Dict[str, float]:
    """The wall time [s] charged to each category since the process started (a copy)."""
    with _lock:
        return dict(_totals)


def spent_since(before: Dict[str, float]) -> Dict[str, float]:
    """The wall time [s] charged to each category since ``before`` (an earlier ``totals()``)."""
    now = totals()
    return {name: now[name] - before.get(name, 0.0) for name in CATEGORIES}


def charging(category: str):
    """Decorator: every call of the function is ``charged(category)``."""
    if category not in _totals:
        raise ValueError(f"unknown wall-time category {category!r}; categories: {list(CATEGORIES)}")

    def decorate(function):
        @functools.wraps(function)
        def charged_call(*args, **kwargs):
            with charged(category):
                return function(*args, **kwargs)
        return charged_call
    return decorate
