"""A speed ladder through a shipped library: any schedule that moves one grid step per half step is one
dynamically consistent reference (each half step starts where the last one's impact leaves the robot)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reference.optimal.ladder import SpeedLadder, random_schedule
from reference.optimal.library import GaitLibrary

GAITS = Path(__file__).resolve().parents[2] / "biped_envs" / "assets" / "gaits"


@pytest.fixture(scope="module")
def library():
    return GaitLibrary.load(GAITS / "dany_walker_library.npz")


def _joined_speeds(library) -> int:
    """How many of the slowest feasible speeds are joined by feasible transitions both ways."""
    speeds = [p.speed for p in library.feasible]
    count = 1
    while count < len(speeds) and all(library.transitions[pair].feasible for pair in
                                      ((speeds[count - 1], speeds[count]), (speeds[count], speeds[count - 1]))):
        count += 1
    return count


def test_a_random_schedule_of_40_half_steps_is_one_consistent_reference(library):
    grid = _joined_speeds(library)
    assert grid >= 8
    schedule = random_schedule(40, grid, np.random.default_rng(0))
    assert np.abs(np.diff(schedule)).max() == 1 and len(set(schedule)) > 3  # it does change speed
    ladder = SpeedLadder(library, schedule)
    assert len(ladder) == 40
    assert ladder.boundary_residual() <= 1e-8
    # the half steps that hold a speed are its gait, those that change it a transition
    changes = np.flatnonzero(np.diff(schedule)) + 1
    assert all(type(ladder.pieces[k]).__name__ == "Transition" for k in changes)
    held = [k for k in range(1, 40) if schedule[k] == schedule[k - 1]]
    assert all(ladder.speeds[k] == pytest.approx(ladder.commanded_speeds[k], rel=1e-6) for k in held)


def test_a_jump_of_two_grid_steps_or_a_missing_transition_is_refused(library):
    with pytest.raises(ValueError, match="more than one grid step"):
        SpeedLadder(library, [2, 4])
    with pytest.raises(ValueError, match="indices must lie"):
        SpeedLadder(library, [0, 99])
    spejbl = GaitLibrary.load(GAITS / "spejbl_library.npz")
    top = len(spejbl.feasible) - 1  # 0.342 <-> 0.383 m/s has no feasible transition
    with pytest.raises(ValueError, match="no transition"):
        SpeedLadder(spejbl, [top - 1, top])
