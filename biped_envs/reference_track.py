"""The reference gait sampled on one episode's physics-step grid, in chunks.

An env step needs the reference at each of its ``frame_skip`` physics substeps and at two later
instants; asking the planner for twelve samples every step costs more than the physics. The track asks
for a few hundred physics steps at once (one vectorised call) and serves windows of them. The values
are exactly the planner's at the grid times ``t0 + i dt`` — nothing is interpolated.
"""
from __future__ import annotations

import numpy as np

from .gait_tables import gait_table


class ReferenceTrack:
    """Reference q [rad], qd [rad/s] (and the planned torques [N m] if asked) at t0 + i * timestep.

    Args:
        gait: any :class:`~reference.gait.ReferenceGait`.
        timestep: the physics step [s].
        chunk: physics steps sampled per planner call.
        torques: also serve the planner's torques (``gait.torques``), linear between the samples of a
            table made once per half step at the physics step (the inverse dynamics costs more than
            an env step). Exact at the samples; between them the error is second order, except on a
            step across a jump of the planned torque (the optimal gait's spline knots).
        extras: optional {name: function of times (k,) -> array (k, ...)} of derived reference
            quantities, served alongside (the env's reference torso, its PD gain rows).
    """

    def __init__(self, gait, timestep: float, chunk: int = 640, torques: bool = False, extras=None):
        self.gait, self.timestep, self.chunk = gait, float(timestep), int(chunk)
        self.extras = dict(extras or {})
        self.with_torques = bool(torques)
        if self.with_torques:
            # one table per distinct half step (a cyclic gait has one)
            self._grid, self._torque_table = gait_table(gait, ("torques", self.timestep),
                                                         lambda: _torque_tables(gait, self.timestep))
        self.start(0.0)

    def start(self, t0: float) -> None:
        """Begin an episode at reference time t0 [s] (tick 0)."""
        self.t0 = float(t0)
        self._first, self._q = 0, None

    def time(self, tick: int) -> float:
        """Reference time [s] of a physics tick."""
        return self.t0 + tick * self.timestep

    def window(self, tick: int, count: int):
        """(q, qd, tau or None) (count, n) at ticks tick .. tick + count - 1."""
        self._fill(tick, count)
        i = tick - self._first
        tau = None if self._tau is None else self._tau[i:i + count]
        return self._q[i:i + count], self._qd[i:i + count], tau

    def torques(self, times) -> np.ndarray:
        """Planned torques (k, n) [N m] at times (k,), physical joint order, from the half-step table."""
        gait = self.gait
        k, t_step = gait.split(times)
        x = t_step / gait.half_period * (len(self._grid) - 1)
        i = np.minimum(x.astype(np.int64), len(self._grid) - 2)
        a = (x - i)[:, None]
        if gait.periodic:
            table = self._torque_table[0]
            stance = (1.0 - a) * table[i] + a * table[i + 1]
        else:  # each time's own piece (indexing a (P, m, n) table by piece and row: no copy of it)
            p = gait.piece_of(k)
            stance = (1.0 - a) * self._torque_table[p, i] + a * self._torque_table[p, i + 1]
        return gait.to_physical(k % 2, stance)[0]

    def extra(self, name: str, tick: int, count: int = 1):
        """The extra quantity ``name`` at ticks tick .. tick + count - 1."""
        self._fill(tick, count)
        i = tick - self._first
        return self._extras[name][i:i + count]

    def chunk_size(self, tick: int, count: int) -> int:
        """Physics steps a refill at ``tick`` for a window of ``count`` takes: short first chunks (many
        episodes end early), then up to ``chunk`` at a time."""
        return max(min(self.chunk, 64 + 2 * (tick + count)), count)

    def values(self, times) -> dict:
        """{"q", "qd", "tau" (with torques), each extra by its name}: the track's values at ``times`` (k,) [s]."""
        q, qd, _ = self.gait.sample(times)
        out = {"q": q, "qd": qd}
        if self.with_torques:
            out["tau"] = self.torques(times)
        out.update({name: f(times) for name, f in self.extras.items()})
        return out

    def _fill(self, tick, count):
        if self._q is None or tick < self._first or tick + count > self._first + self._q.shape[0]:
            size = self.chunk_size(tick, count)
            values = self.values(self.t0 + self.timestep * np.arange(tick, tick + size))
            self._q, self._qd, self._tau = values["q"], values["qd"], values.get("tau")
            self._extras = {name: values[name] for name in self.extras}
            self._first = tick


def _torque_tables(gait, timestep):
    """(grid (m,) [s], planned torques (P, m, n) [N m]) over a half step, about one sample per physics
    step, for each of the gait's P distinct half steps (``gait.pieces``)."""
    count = max(int(np.ceil(gait.half_period / timestep)), 2)
    grid = gait.half_period * np.arange(count + 1) / count
    # the end point is the half step's last instant, before the impact
    ends = np.minimum(grid, np.nextafter(gait.half_period, 0))
    table = np.stack([piece.half_step_dynamics(ends)[0] for piece in gait.pieces])
    for a in (grid, table):
        a.setflags(write=False)
    return grid, table


class BatchTrack:
    """A :class:`ReferenceTrack` for each of N robots, each with its own episode start and tick, served
    as arrays (N, count, ...) by one gather: the batched env's reference. Every value is exactly the
    one robot's track's (the planner's at its grid times t0 + i dt, its torque table's, its extras');
    chunks are refilled for the robots that need them, all in one planner call.

    Where each robot has a gait of its own (``tracks``: a speed ladder each, following its robot's command
    schedule) a robot's chunks are its own track's: refilled when and as its single env's track refills
    them (:meth:`ReferenceTrack._fill`'s ticks and sizes), one planner call per refilled robot. The same
    times must go to the planner in the same calls: a transition half step's values depend in their last
    bits on the batch they are computed in (BLAS blocking; up to 9e-14 rad measured), which the cyclic
    gaits' do not.

    Args:
        track: the single env's :class:`ReferenceTrack` (its gait, timestep, torques and extras).
        count: N, the robots. chunk: physics steps held per robot (one gait).
        tracks: None (every robot's reference is ``track``'s gait), or N :class:`ReferenceTrack` (one per
            robot, of its own gait, with ``track``'s timestep, torques and extras), each robot's values
            then its own track's, in its chunks.
    """

    def __init__(self, track: ReferenceTrack, count: int, chunk: int = 320, tracks=None):
        self.track, self.count, self.chunk = track, int(count), int(chunk)
        if tracks is not None:
            tracks = list(tracks)
            if len(tracks) != self.count or any(t.timestep != track.timestep or t.with_torques != track.with_torques
                                                or set(t.extras) != set(track.extras) for t in tracks):
                raise ValueError(f"tracks must be {self.count} ReferenceTracks of the timestep, torques and extras "
                                 f"of track, got {len(tracks)}")
        self.tracks = tracks
        self.timestep = track.timestep
        self.t0 = np.zeros(self.count)
        self._first = np.zeros(self.count, dtype=np.int64)
        self._size = np.zeros(self.count, dtype=np.int64)
        """Each robot's chunk length (``tracks``: its own track's rule; else ``chunk``)."""
        self._valid = np.zeros(self.count, dtype=bool)
        self._buffers = None

    def start(self, ids, t0s) -> None:
        """Begin robots ``ids``' episodes at reference times ``t0s`` [s] (their tick 0)."""
        self.t0[ids] = t0s
        self._valid[ids] = False

    def time(self, ticks) -> np.ndarray:
        """Reference time [s] of each robot's physics tick (N,)."""
        return self.t0 + ticks * self.timestep

    def window(self, ticks, count: int, counts=None) -> dict:
        """{"q", "qd" (N, count, n), "tau" (N, count, n) or absent, and each extra (N, count, ...)} at each
        robot's ticks tick_i .. tick_i + count - 1. ``counts`` (N,) <= count: with ``tracks``, the ticks each
        robot reads (its single env's request: its chunks are refilled for these; beyond them its entries are
        undefined); None: ``count`` each."""
        ticks = np.asarray(ticks, dtype=np.int64)
        if self.tracks is not None:
            return self._window_each(ticks, count, counts)
        if count > self.chunk:  # longer chunks for every robot (each refilled now: the buffers are new)
            self.chunk, self._buffers = int(count), None
            self._valid[:] = False
        stale = ~self._valid | (ticks < self._first) | (ticks + count > self._first + self.chunk)
        if stale.any():
            self._fill(np.flatnonzero(stale), ticks[stale])
        index = (ticks - self._first)[:, None] + np.arange(count)
        rows = np.arange(self.count)[:, None]
        return {name: buffer[rows, index] for name, buffer in self._buffers.items()}

    def _fill(self, ids, ticks) -> None:
        """One gait: robots ``ids``' chunks from ``ticks``, in one planner call."""
        size = self.chunk  # >= count (window)
        times = (self.t0[ids, None] + self.timestep * (ticks[:, None] + np.arange(size))).ravel()
        self._store(ids, self.track.values(times), size, size)
        self._first[ids], self._size[ids] = ticks, size
        self._valid[ids] = True

    def _window_each(self, ticks, count, counts) -> dict:
        """:meth:`window` with a track per robot: each robot's chunk refilled as its own track would be."""
        needs = np.full(self.count, count, dtype=np.int64) if counts is None else np.asarray(counts, dtype=np.int64)
        stale = ~self._valid | (ticks < self._first) | (ticks + needs > self._first + self._size)
        # a loop over the robots refilled only (one planner call each, on its own gait), amortised over its
        # chunk: up to ``track.chunk`` physics steps (640: 64 control steps at 10 substeps)
        for i in np.flatnonzero(stale).tolist():
            track, tick, need = self.tracks[i], int(ticks[i]), int(needs[i])
            size = track.chunk_size(tick, need)  # as its single env's track refills
            times = self.t0[i] + self.timestep * np.arange(tick, tick + size)
            capacity = max(self.chunk, track.chunk, size, count)
            self._store(np.array([i]), track.values(times), size, capacity)
            self._first[i], self._size[i], self._valid[i] = tick, size, True
        capacity = next(iter(self._buffers.values())).shape[1]
        index = np.minimum((ticks - self._first)[:, None] + np.arange(count), capacity - 1)
        rows = np.arange(self.count)[:, None]
        return {name: buffer[rows, index] for name, buffer in self._buffers.items()}

    def _store(self, ids, values, size, capacity) -> None:
        """Robots ``ids``' chunks (``values``, (len(ids) size, ...) each) into the buffers, made (or grown) to
        hold ``capacity`` ticks per robot."""
        if self._buffers is None or next(iter(self._buffers.values())).shape[1] < capacity:
            old = self._buffers
            self._buffers = {name: np.zeros((self.count, capacity) + v.shape[1:], dtype=v.dtype)
                             for name, v in values.items()}
            if old is not None:
                for name, buffer in old.items():
                    self._buffers[name][:, :buffer.shape[1]] = buffer
        for name, v in values.items():
            self._buffers[name][ids, :size] = v.reshape((len(ids), size) + v.shape[1:])
