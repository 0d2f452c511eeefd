"""Statistics for experiment summaries: binomial confidence intervals and robust descriptive stats."""
from __future__ import annotations

import math

import numpy as np


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (better than the normal approximation near 0 or 1)."""
    if trials <= 0:
        raise ValueError(f"wilson_interval: trials must be positive, got {trials}")
    if not 0 <= successes <= trials:
        raise ValueError(f"wilson_interval: successes {successes} outside [0, {trials}]")
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half_width = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return max(0.0, centre - half_width), min(1.0, centre + half_width)


def describe(values) -> dict:
    """count, mean, std (ddof 1), median, min, max of the finite values; None fields when empty."""
    array = np.asarray([v for v in values if v is not None], dtype=float)
    array = array[np.isfinite(array)]
    if array.size == 0:
        return {"count": 0, "mean": None, "std": None, "median": None, "min": None, "max": None}
    return {
        "count": int(array.size),
        "mean": float(array.mean()),
        "std": float(array.std(ddof=1)) if array.size > 1 else 0.0,
        "median": float(np.median(array)),
        "min": float(array.min()),
        "max": float(array.max()),
    }
