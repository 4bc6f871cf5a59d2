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

from ..gait import ReferenceGait, landing_transforms
from ..spatial import inverse_transform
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


def approach(targets, start: int) -> np.ndarray:
    """The grid index of each half step when the reference walks from grid index ``start`` towards
    ``targets[k]`` (grid indices per half step), one grid step per half step at most: a schedule
    :class:`SpeedLadder` takes."""
    out, i = [], int(start)
    for target in np.asarray(targets, dtype=np.int64):
        i += int(np.sign(target - i))
        out.append(i)
    return np.array(out, dtype=np.int64)


def random_commands(count: int, grid_size: int, rng, hold=(2, 6), start: int | None = None):
    """(targets, schedule) of ``count`` half steps over ``grid_size`` speeds: a target speed is drawn and
    commanded; the reference walks towards it one grid step per half step (``schedule``); once there the
    target holds a uniform ``hold`` (low, high) half steps more, then the next target is drawn. Both
    (count,) grid indices; the first target is the start (drawn unless given)."""
    if count < 1 or grid_size < 1:
        raise ValueError(f"count and grid_size must be >= 1, got {count}, {grid_size}")
    if np.ndim(hold) != 1 or len(hold) != 2:
        raise ValueError(f"hold must be (low, high) half steps with 1 <= low <= high, got {hold!r}")
    low, high = (int(h) for h in hold)
    if not 1 <= low <= high:
        raise ValueError(f"hold must be (low, high) half steps with 1 <= low <= high, got {hold!r}")
    i = int(rng.integers(grid_size)) if start is None else int(start)
    if not 0 <= i < grid_size:
        raise ValueError(f"start must lie in [0, {grid_size - 1}], got {start!r}")
    targets, schedule = [], []
    target = i
    while len(schedule) < count:
        for _ in range(min(int(rng.integers(low, high + 1)), count - len(schedule))):
            targets.append(target)
            schedule.append(i)
        target = int(rng.integers(grid_size))
        while i != target:
            i += 1 if target > i else -1
            targets.append(target)
            schedule.append(i)
    return np.array(targets[:count]), np.array(schedule[:count])


def random_schedule(count: int, grid_size: int, rng, hold=(2, 6), start: int | None = None) -> np.ndarray:
    """The reference's grid index per half step of :func:`random_commands`."""
    return random_commands(count, grid_size, rng, hold, start)[1]


class LadderGait(ReferenceGait):
    """The reference-gait interface (:mod:`reference.gait`) of a speed ladder: half step k is the gait or
    the transition the schedule puts there, placed on the footprints its predecessors leave — the
    reference of a walk whose speed changes.

    The pieces are every feasible gait of ``library`` then every feasible transition, in a fixed order, so
    tables made per piece serve every schedule (:meth:`follow` changes the schedule in place, e.g. at
    an episode's reset). Half steps beyond the schedule's end repeat its last speed's gait. Times t >= 0
    [s] from the start of half step 0; ``phase`` and ``period`` (2 Ts) keep their meaning of stance
    legs, but not every cycle is the same (``periodic`` is False).

    Args:
        library: a :class:`~reference.optimal.library.GaitLibrary`.
        schedule: grid indices into ``library.feasible`` per half step (:class:`SpeedLadder`); default:
            the speed of least J_r (the free optimum's neighbour), held.
    """

    planner = "library"

    def __init__(self, library, schedule=None):
        self.library, self.robot = library, library.robot
        feasible = library.feasible
        transitions = [t.transition for _, t in sorted(library.transitions.items()) if t.feasible]
        self._pieces = tuple(p.gait for p in feasible) + tuple(transitions)
        self._index_of = {id(piece): i for i, piece in enumerate(self._pieces)}
        self._steps = {}  # piece -> (footprint after a right-stance half step, after a left-stance one)
        if schedule is None:
            schedule = [int(np.argmin([p.cost for p in feasible]))]
        self.follow(schedule)

    # ------------------------------------------------------------------ the schedule
    def follow(self, schedule) -> None:
        """Walk ``schedule`` (grid indices per half step, :class:`SpeedLadder`'s rules) from now on."""
        ladder = SpeedLadder(self.library, schedule)
        self.ladder, self.schedule = ladder, ladder.schedule
        self._index = np.array([self._index_of[id(piece)] for piece in ladder.pieces], dtype=np.int64)
        self._footprints = [ladder.pieces[0]._footprint_transforms()[0]]

    @staticmethod
    def _half_steps(k) -> np.ndarray:
        """k as int64, refused where it is before the ladder's start."""
        k = np.asarray(k, dtype=np.int64)
        if np.any(k < 0):
            raise ValueError(f"a ladder starts at half step 0 (t = 0), got half step {int(k.min())}")
        return k

    def piece_of(self, k) -> np.ndarray:
        k = self._half_steps(k)
        last = int(self.schedule[-1])  # beyond the schedule: its last speed's gait
        return np.where(k < len(self._index), self._index[np.minimum(k, len(self._index) - 1)], last)

    def grid_index(self, k) -> np.ndarray:
        """The grid speed (index into ``library.feasible``) half step k walks at or towards."""
        k = self._half_steps(k)
        return self.schedule[np.minimum(k, len(self.schedule) - 1)]

    def half_step_speed(self, k) -> np.ndarray:
        """[m/s] half step k's own mean speed d / Ts (a transition's lies between its gaits')."""
        return np.array([self._pieces[p].speed for p in np.ravel(self.piece_of(k))]).reshape(np.shape(k))

    @property
    def pieces(self) -> tuple:
        return self._pieces

    @property
    def periodic(self) -> bool:
        return False

    @property
    def tables_owner(self):
        return self.library

    # ------------------------------------------------------------------ the interface
    @property
    def single_support_duration(self) -> float:
        return self.library.step_duration

    @property
    def step_length(self) -> float:
        """The longest half step of the library [m] (its half steps differ; see :meth:`half_step_speed`)."""
        return max(p.step_length for p in self._pieces)

    @property
    def speed(self) -> float:
        """[m/s] the fastest half step's, step_length / Ts (each half step's own: :meth:`half_step_speed`)."""
        return self.step_length / self.half_period

    def half_step(self, t_step):
        raise ValueError("a ladder's half steps differ: sample(t) knows which one t is in "
                         "(or use pieces[piece_of(k)].half_step)")

    def _by_piece(self, t, evaluate):
        """evaluate(piece, t_step) (tuple of (m, ...) arrays) over the half steps of times t, with k."""
        t = np.asarray(t, dtype=float)
        if t.size == 0:
            raise ValueError("t must hold at least one time [s]")
        k, t_step = self.split(t)
        flat_k, flat_t = k.ravel(), t_step.ravel()
        p = self.piece_of(flat_k)
        out = None
        for piece in np.unique(p):
            rows = p == piece
            values = evaluate(self._pieces[piece], flat_t[rows])
            if out is None:
                out = [np.empty((flat_t.size,) + v.shape[1:]) for v in values]
            for o, v in zip(out, values):
                o[rows] = v
        return k, [o.reshape(t.shape + o.shape[1:]) for o in out]

    def sample(self, t):
        k, arrays = self._by_piece(t, lambda piece, ts: piece.half_step(ts))
        return self.to_physical(k % 2, *arrays)

    def half_step_dynamics(self, t_step):
        raise ValueError("a ladder's half steps differ: use torques(t) / ground_wrench(t)")

    def torques(self, t):
        k, (tau, _) = self._by_piece(t, lambda piece, ts: piece.half_step_dynamics(ts))
        return self.to_physical(k % 2, tau)[0]

    def ground_wrench(self, t):
        return self._by_piece(t, lambda piece, ts: piece.half_step_dynamics(ts))[1][1]

    def end_configuration(self):
        raise ValueError("a ladder has no one end configuration: see pieces[piece_of(k)].end_configuration()")

    # ------------------------------------------------------------------ placement
    def _step(self, piece_index: int):
        """(right -> left, left -> right) footprint transforms of a piece's half step: where the swing
        foot lands, in the stance footprint's frame (as the cyclic gait's A and B^-1)."""
        if piece_index not in self._steps:
            A, B = landing_transforms(self.robot, self._pieces[piece_index].end_configuration())
            self._steps[piece_index] = (A, inverse_transform(B))
        return self._steps[piece_index]

    def footprint(self, k):
        """World pose (4, 4) of half step k's stance footprint (:meth:`ReferenceGait.footprint`, which
        :meth:`ReferenceGait.root_pose` places the robot on): each half step's landing, composed from the
        first footprint (placed as the first speed's gait)."""
        k = int(self._half_steps(k))
        while len(self._footprints) <= k:
            j = len(self._footprints) - 1
            self._footprints.append(self._footprints[j] @ self._step(int(self.piece_of(j)))[j % 2])
        return self._footprints[k]

    def save(self, path) -> None:
        raise ValueError("a ladder is its library and a schedule: save the library (GaitLibrary.save) and "
                         "keep the schedule")
