"""Aggregates of learning results over seeds: the interquartile mean and its bootstrap interval.

Agarwal et al. (2021, "Deep RL at the edge of the statistical precipice", the rliable library) report
the interquartile mean (IQM: the mean of the middle 50 % of the runs) with a stratified bootstrap
confidence interval. With one task per table row, the strata are one: the interval is scipy's
percentile bootstrap of the IQM over the seeds (:func:`scipy.stats.bootstrap`), seeded so that a
report is reproducible.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
RESAMPLES = 2000


def iqm(values, axis=-1) -> np.ndarray:
    """The interquartile mean: the mean of the values between the 25th and 75th percentiles, the
    quartiles' runs counted by the fraction of them inside (scipy's ``trim_mean`` at 25 %, which for a
    sample of n drops floor(n / 4) from each end)."""
    return stats.trim_mean(np.asarray(values, dtype=float), 0.25, axis=axis)


@dataclass(frozen=True)
class Aggregate:
    """One metric over seeds."""

    iqm: float
    low: float
    high: float
    """The bounds of the 95 % bootstrap confidence interval of the IQM (equal to it with one seed)."""
    n: int
    """Seeds (finite values) aggregated."""

    def __str__(self) -> str:
        if self.n == 0:  # no seed measured it (a metric newer than some runs): a table says so
            return "—"
        return f"{self.iqm:.4g} [{self.low:.4g}, {self.high:.4g}]" if self.n > 1 else f"{self.iqm:.4g}"


def aggregate(values, seed: int = 0, confidence: float = CONFIDENCE, resamples: int = RESAMPLES) -> Aggregate:
    """IQM and its percentile-bootstrap interval over ``values`` (one per seed; NaN ones are left out, and
    an all-NaN sample gives NaN)."""
    values = np.asarray(values, dtype=float).ravel()
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return Aggregate(float("nan"), float("nan"), float("nan"), 0)
    centre = float(iqm(finite))
    if finite.size == 1 or np.all(finite == finite[0]):
        return Aggregate(centre, centre, centre, int(finite.size))
    result = stats.bootstrap((finite,), iqm, confidence_level=confidence, n_resamples=resamples,
                             method="percentile", random_state=np.random.default_rng(seed), vectorized=True)
    ci = result.confidence_interval
    return Aggregate(centre, float(ci.low), float(ci.high), int(finite.size))


def band(curves, seed: int = 0) -> tuple:
    """(IQM, low, high) per column of ``curves`` (seeds, points): a learning curve's band."""
    curves = np.asarray(curves, dtype=float)
    rows = [aggregate(curves[:, j], seed) for j in range(curves.shape[1])]
    return tuple(np.array([getattr(r, name) for r in rows]) for name in ("iqm", "low", "high"))
