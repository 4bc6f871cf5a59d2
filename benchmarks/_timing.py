"""Shared timing helper for the benchmark scripts: medians over repeats, after a warm-up."""
from __future__ import annotations

import time

import numpy as np


def median_time(fn, repeats: int = 21) -> float:
    """Median wall time [s] of ``fn()`` over ``repeats`` calls, after one warm-up call."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))
