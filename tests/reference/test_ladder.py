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


# ---------------------------------------------------------------------- the ladder as a reference gait
from reference.kinematics import forward_kinematics  # noqa: E402
from reference.optimal.ladder import LadderGait, approach, random_commands  # noqa: E402


@pytest.mark.parametrize("index", [0, 5])
def test_a_ladder_that_holds_one_speed_is_that_cyclic_gait(library, index):
    gait = library.feasible[index].gait
    ladder = LadderGait(library, [index] * 7)
    t = np.linspace(0.0, 7 * gait.half_period - 1e-6, 901)
    for a, b in zip(gait.sample(t), ladder.sample(t)):
        assert np.abs(a - b).max() <= 1e-12
    assert np.abs(gait.torques(t) - ladder.torques(t)).max() <= 1e-9
    assert np.abs(gait.ground_wrench(t) - ladder.ground_wrench(t)).max() <= 1e-9
    assert np.abs(gait.root_pose(t) - ladder.root_pose(t)).max() <= 1e-12
    assert ladder.half_step_speed(3) == pytest.approx(gait.speed, rel=1e-12)


def test_every_link_is_where_the_last_half_step_left_it_when_the_next_begins(library):
    """The placement: each half step's stance footprint is where the previous one's swing foot landed,
    so the robot's links (in the world) are continuous across every boundary of a speed-changing walk."""
    grid = _joined_speeds(library)
    schedule = random_schedule(24, grid, np.random.default_rng(3))
    ladder = LadderGait(library, schedule)
    Ts, robot = ladder.half_period, library.robot
    for k in range(1, 24):
        t = np.array([k * Ts - 1e-9, k * Ts])
        q = ladder.sample(t)[0]
        links = ladder.root_pose(t, q)[:, None] @ forward_kinematics(robot, q)
        assert np.abs(links[0, :, :3, 3] - links[1, :, :3, 3]).max() <= 1e-7, k
    # it walks forward, and where a speed holds (half steps k - 1 and k of one gait) by a stride of twice
    # that gait's step length, from footprint k - 1 to k + 1, whatever the transitions before
    lengths = ladder.ladder.step_lengths
    held = 0
    for k in range(1, 23):
        stride = ladder.footprint(k + 1)[:2, 3] - ladder.footprint(k - 1)[:2, 3]
        assert stride[0] > 0
        if ladder.piece_of(k - 1) == ladder.piece_of(k):
            held += 1
            assert np.hypot(*stride) == pytest.approx(2 * lengths[k], rel=1e-9), k
    assert held >= 5


def test_beyond_its_schedule_a_ladder_walks_its_last_speed(library):
    ladder = LadderGait(library, [2, 3])
    assert ladder.pieces[int(ladder.piece_of(7))] is library.feasible[3].gait
    assert type(ladder.pieces[int(ladder.piece_of(1))]).__name__ == "Transition"
    with pytest.raises(ValueError, match="half step 0"):
        ladder.sample(np.array([-0.1]))
    with pytest.raises(ValueError, match="half steps differ"):
        ladder.half_step(np.array([0.1]))


def test_random_commands_are_walked_towards_one_grid_step_at_a_time_and_held():
    rng = np.random.default_rng(5)
    targets, schedule = random_commands(200, 9, rng, hold=(2, 4))
    assert np.abs(np.diff(schedule)).max() == 1
    # every half step that starts off its target moves one grid step towards it
    off = schedule[:-1] != targets[1:]
    assert np.all(np.abs(schedule[1:] - targets[1:])[off] == np.abs(schedule[:-1] - targets[1:])[off] - 1)
    # every run at a reached target lasts 2..4 half steps (the last one may be cut by the end)
    reached = schedule == targets
    runs, count = [], 0
    for k in range(200):
        if reached[k] and (k == 0 or (targets[k] == targets[k - 1] and reached[k - 1])):
            count += 1
        else:
            if count:
                runs.append(count)
            count = 1 if reached[k] else 0
    # the arriving half step, then 2..4 more (a target drawn equal to the last one holds it longer)
    assert runs and min(runs[1:-1]) >= 3 and runs[0] >= 2
    assert list(approach([4, 4, 4, 0, 0], 1)) == [2, 3, 4, 3, 2]
    with pytest.raises(ValueError, match="hold"):
        random_commands(5, 3, rng, hold=(0, 2))
    with pytest.raises(ValueError, match="hold"):
        random_commands(5, 3, rng, hold=(2,))
    assert len(random_commands(7, 3, rng, hold=(10 ** 9, 10 ** 9))[0]) == 7  # a long hold is cut at the end


def test_a_ladder_that_follows_a_new_schedule_is_a_new_ladder(library):
    """An env's ladder follows each episode's schedule in place: nothing of the last one stays."""
    a, b = random_schedule(12, 6, np.random.default_rng(1)), random_schedule(12, 6, np.random.default_rng(2))
    reused = LadderGait(library, a)
    t = np.linspace(0.0, 12 * reused.half_period - 1e-6, 257)
    reused.root_pose(t)  # placed on a's footprints first
    reused.follow(b)
    fresh = LadderGait(library, b)
    assert np.array_equal(reused.root_pose(t), fresh.root_pose(t))
    assert all(np.array_equal(reused.footprint(k), fresh.footprint(k)) for k in range(14))


def test_joined_speeds_are_those_transitions_join_both_ways(library):
    assert library.joined() == range(0, _joined_speeds(library))
    spejbl = GaitLibrary.load(GAITS / "spejbl_library.npz")
    assert spejbl.joined() == range(0, len(spejbl.feasible) - 1)  # its fastest speed cannot be left
