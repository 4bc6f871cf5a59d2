"""A speed ladder: a sequence of half steps that follows grid-speed commands through a gait library.

Given a library (:mod:`reference.optimal.library`) and a schedule — the grid speed of each half step,
moving at most one grid step between consecutive half steps — half step k is the library's gait at its
speed when the speed holds, and the optimal transition (:mod:`reference.optimal.transition`) from the
previous speed's gait to the new one when it changes. Every half step then starts where the previous
one's impact and leg exchange (Tlalolini eqs 15-19, 23-24) leave the robot: the whole sequence is one
dynamically consistent reference (:meth:`SpeedLadder.boundary_residual` measures it).

Half steps are in the stance convention of the dynamics (link 0 the stance foot), as
:meth:`reference.gait.ReferenceGait.half_step`; all of them last the library's Ts.
"""
from __future__ import annotations

import numpy as np

from .transition import impact_gap


class SpeedLadder:
    """The half steps of a grid-speed schedule through ``library``.

    Args:
        library: a :class:`~reference.optimal.library.GaitLibrary`.
        schedule: (K,) indices into ``library.feasible`` (its feasible grid speeds, ascending), one per half
            step; consecutive entries differ by at most 1.

    Raises:
        ValueError: an index out of range, a jump of more than one grid step, or a transition the
            library does not have (named by its speeds).
    """

    def __init__(self, library, schedule):
        feasible = library.feasible
        schedule = np.asarray(schedule)
        if schedule.ndim != 1 or len(schedule) == 0 or not np.issubdtype(schedule.dtype, np.integer):
            raise ValueError(f"schedule must be a non-empty 1-D array of grid indices, got {schedule!r}")
        if schedule.min() < 0 or schedule.max() >= len(feasible):
            raise ValueError(f"schedule indices must lie in [0, {len(feasible) - 1}] (the library's feasible "
                             f"speeds), got {schedule.min()}..{schedule.max()}")
        jumps = np.flatnonzero(np.abs(np.diff(schedule)) > 1)
        if len(jumps):
            k = int(jumps[0])
            raise ValueError(f"schedule moves more than one grid step between half steps {k} and {k + 1} "
                             f"({schedule[k]} -> {schedule[k + 1]})")
        self.library, self.schedule = library, schedule
        self.step_duration = library.step_duration
        speeds = [p.speed for p in feasible]
        self.pieces = []
        for k, i in enumerate(schedule):
            if k == 0 or i == schedule[k - 1]:
                self.pieces.append(feasible[i].gait)
            else:
                self.pieces.append(library.transition(speeds[schedule[k - 1]], speeds[i]))
        self.commanded_speeds = np.array([speeds[i] for i in schedule])
        """[m/s] the grid speed each half step is commanded to (its gait's, or its transition's target)."""

    def __len__(self) -> int:
        return len(self.pieces)

    @property
    def step_lengths(self) -> np.ndarray:
        """d [m] of each half step (a transition's: half the distance between its two footprints)."""
        return np.array([p.step_length for p in self.pieces])

    @property
    def speeds(self) -> np.ndarray:
        """[m/s] each half step's own mean speed, d / Ts."""
        return self.step_lengths / self.step_duration

    def half_step(self, k: int, t_step):
        """q [rad], qd [rad/s], qdd [rad/s^2] (len(t), n) of half step k at times t_step in [0, Ts] [s]."""
        if not 0 <= k < len(self.pieces):
            raise ValueError(f"half step k must lie in [0, {len(self.pieces) - 1}], got {k}")
        return self.pieces[k].half_step(np.atleast_1d(np.asarray(t_step, dtype=float)))

    def boundary_residual(self) -> float:
        """max over consecutive half steps of |the impact and leg exchange at the end of half step k - the
        start of half step k + 1| [rad, rad/s] (eqs 15-19, 23-24)."""
        return max((impact_gap(a, b) for a, b in zip(self.pieces[:-1], self.pieces[1:])), default=0.0)


def random_schedule(count: int, grid_size: int, rng, hold=(2, 6), start: int | None = None) -> np.ndarray:
    """A random grid-speed schedule of ``count`` half steps over ``grid_size`` speeds: a target speed is
    drawn, walked towards one grid step per half step, held for a uniform ``hold`` (low, high) half steps,
    then the next target is drawn."""
    if count < 1 or grid_size < 1:
        raise ValueError(f"count and grid_size must be >= 1, got {count}, {grid_size}")
    low, high = hold
    if not 1 <= low <= high:
        raise ValueError(f"hold must be (low, high) half steps with 1 <= low <= high, got {hold!r}")
    i = int(rng.integers(grid_size)) if start is None else int(start)
    out = []
    while len(out) < count:
        target = int(rng.integers(grid_size))
        while i != target and len(out) < count:
            i += 1 if target > i else -1
            out.append(i)
        out.extend([i] * int(rng.integers(low, high + 1)))
    return np.array(out[:count])
