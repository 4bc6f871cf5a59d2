"""The reference's hip centre and torso upright axis in the world, tabulated over one cycle.

The fall check and the torso tracking term compare the robot with them at every control step; the
planner's gait gives joint motion only, so they come from the forward kinematics of the placed
reference, computed once for the whole cycle (one vectorised call, a few milliseconds) on a uniform
grid about every physics step and read linearly between rows. A gait whose cycles differ (a speed
ladder) is tabulated per half step it may walk, on its stance footprint, and placed on each half
step's footprint when read.
"""
from __future__ import annotations

import math

import numpy as np

from reference.kinematics import forward_kinematics
from reference.pose_tasks import hip_centre_pose

from .gait_tables import gait_table
from .simulation import body_points


class ReferenceTorso:
    """Rows (hip height [m], upright axis (3,)) of the reference, world frame.

    Args:
        gait: any :class:`~reference.gait.ReferenceGait` (a cyclic one, or a ladder's: ``periodic`` False).
        timestep: the table's approximate spacing [s] (the physics step).
        up_in_torso: the torso's upright axis in its own link frame (3,).
    """

    def __init__(self, gait, timestep: float, up_in_torso):
        self.gait = gait
        up = tuple(float(v) for v in up_in_torso)
        if gait.periodic:
            self.spacing, self.table = gait_table(gait, ("torso", float(timestep), up),
                                                  lambda: self._build(gait, timestep, up))
            """(m, 4) rows at times i x spacing, i = 0..m-1, over one period."""
        else:
            self.spacing, self.local = gait_table(gait, ("torso on footprint", float(timestep), up),
                                                  lambda: self._build_local(gait, timestep, up))
            """(P, 2, m, 6): per piece and stance leg, rows (hip centre (3) [m], upright axis (3)) in the
            stance footprint's frame at half-step times i x spacing, i = 0..m-1 (m - 1 = Ts / spacing)."""

    @staticmethod
    def _build(gait, timestep, up_in_torso):
        robot = gait.robot
        times = np.linspace(0.0, gait.period, int(np.ceil(gait.period / timestep)) + 1)
        q = gait.sample(times)[0]
        frames = gait.root_pose(times, q)[:, None] @ forward_kinematics(robot, q)
        hip, torso = hip_centre_pose(robot, frames)
        up = torso @ np.asarray(up_in_torso, dtype=float)
        table = np.concatenate([hip[:, 2:3], up], axis=1)
        table.setflags(write=False)
        return times[1] - times[0], table

    @staticmethod
    def _ladder_table(gait, spacing, rows_of_frames):
        """(spacing, (P, 2, m, d)) for a gait whose cycles differ (a speed ladder): per piece and stance
        leg (right, left), ``rows_of_frames(frames)`` (m, d) of the link frames (m, n+1, 4, 4) on the
        stance footprint, at half-step times i x spacing, i = 0..m-1 (m - 1 = Ts / spacing)."""
        robot, Ts = gait.robot, gait.half_period
        times = np.linspace(0.0, Ts, int(np.ceil(Ts / spacing)) + 1)
        E = np.asarray(robot.leg_exchange, dtype=float)
        tables = []
        for piece in gait.pieces:
            q = piece.half_step(np.minimum(times, np.nextafter(Ts, 0)))[0]
            legs = []
            for leg, q_physical in enumerate((q, q @ E.T)):  # right stance, left stance
                frames = forward_kinematics(robot, q_physical)
                if leg == 1:  # the left foot's tip frame on its footprint: the root moves
                    tip = frames[:, -1] @ robot.swing_foot_frame
                    frames = np.linalg.inv(tip)[:, None] @ frames
                legs.append(rows_of_frames(frames))
            tables.append(legs)
        table = np.array(tables)
        table.setflags(write=False)
        return times[1] - times[0], table

    @classmethod
    def _build_local(cls, gait, timestep, up_in_torso):
        """A gait whose cycles differ (a speed ladder): the reference on each piece's footprint, placed
        at each time by that half step's footprint (:meth:`at`)."""
        up = np.asarray(up_in_torso, dtype=float)

        def rows(frames):
            hip, torso = hip_centre_pose(gait.robot, frames)
            return np.concatenate([hip, torso @ up], axis=1)

        return cls._ladder_table(gait, timestep, rows)

    def at(self, times) -> np.ndarray:
        """(k, 4) rows (hip height [m], upright axis (3,)) at reference times (k,) [s], linear between
        the table's rows."""
        if not self.gait.periodic:
            return self._placed(np.asarray(times, dtype=float))
        x = np.mod(times, self.gait.period) / self.spacing
        i = np.minimum(x.astype(np.int64), len(self.table) - 2)
        a = (x - i)[:, None]
        return (1.0 - a) * self.table[i] + a * self.table[i + 1]

    def _placed(self, times) -> np.ndarray:
        local, F = self._ladder_rows(self.local, self.spacing, times)  # F: each half step's stance footprint
        height = np.einsum("kj,kj->k", F[:, 2, :3], local[:, :3]) + F[:, 2, 3]
        up = np.einsum("kij,kj->ki", F[:, :3, :3], local[:, 3:])
        return np.concatenate([height[:, None], up], axis=1)

    def _ladder_rows(self, local, spacing, times):
        """A ladder's table (P, 2, m, d) — per piece and stance leg, rows at half-step times i x spacing —
        read at reference times (k,) [s], linear between rows; and each time's stance footprint (k, 4, 4)."""
        gait = self.gait
        k, t_step = gait.split(times)
        x = t_step / spacing
        i = np.minimum(x.astype(np.int64), local.shape[2] - 2)
        a = (x - i)[:, None]
        p, leg = gait.piece_of(k), k % 2
        rows = (1.0 - a) * local[p, leg, i] + a * local[p, leg, i + 1]
        unique, where = np.unique(k, return_inverse=True)
        return rows, np.array([gait.footprint(j) for j in unique])[where]

    def _cycle_rows(self, table, spacing, times, points: bool) -> np.ndarray:
        """A periodic gait's first-cycle table (m, 3) read at reference times (k,) [s], linear between
        rows, moved by the rigid move of the cycle each time is in (footprint(2c) footprint(0)^-1): points
        are turned and shifted, vectors (``points`` False) only turned."""
        cycle = np.floor(times / self.gait.period)
        x = (times - cycle * self.gait.period) / spacing
        i = np.minimum(x.astype(np.int64), len(table) - 2)
        a = (x - i)[:, None]
        rows = (1.0 - a) * table[i] + a * table[i + 1]
        out = np.empty_like(rows)
        for c in np.unique(cycle):
            M = self._cycle_move(int(c))
            chosen = cycle == c
            turned = rows[chosen] @ M[:3, :3].T
            out[chosen] = turned + M[:3, 3] if points else turned
        return out

    def hip_position(self, times) -> np.ndarray:
        """(k, 3) the reference hip centre in the world [m] at reference times (k,) [s], linear between
        rows about every physics step (a periodic gait: its first cycle's table, moved by the footprint
        transform of the cycle each time is in; a ladder's: each half step's row placed on its footprint)."""
        times = np.asarray(times, dtype=float)
        gait = self.gait
        if not gait.periodic:
            local, F = self._ladder_rows(self.local[..., :3], self.spacing, times)
            return np.einsum("kij,kj->ki", F[:, :3, :3], local) + F[:, :3, 3]
        spacing, table = gait_table(gait, ("hip centre", self.spacing), lambda: self._build_hips(gait, self.spacing))
        return self._cycle_rows(table, spacing, times, points=True)

    def _cycle_move(self, c: int) -> np.ndarray:
        moves = self.__dict__.setdefault("_moves", {})
        if c not in moves:
            first = self.gait.footprint(0)
            moves[c] = self.gait.footprint(2 * c) @ np.linalg.inv(first)
        return moves[c]

    @staticmethod
    def _first_cycle(gait, spacing, rows_of_frames):
        """(spacing, (m, d)) ``rows_of_frames(frames)`` of the placed link frames (m, n+1, 4, 4) over the
        first cycle, at the torso table's times."""
        times = np.linspace(0.0, gait.period, int(round(gait.period / spacing)) + 1)
        q = gait.sample(times)[0]
        table = rows_of_frames(gait.root_pose(times, q)[:, None] @ forward_kinematics(gait.robot, q))
        table.setflags(write=False)
        return times[1] - times[0], table

    @classmethod
    def _build_hips(cls, gait, spacing):
        """(spacing, (m, 3)) the hip centre over the first cycle, at the torso table's times."""
        return cls._first_cycle(gait, spacing, lambda frames: hip_centre_pose(gait.robot, frames)[0])

    def hip_over_feet(self, times) -> np.ndarray:
        """(k, 3) the reference hip centre minus the midpoint of its two soles' centres, world axes [m],
        at reference times (k,) [s], linear between rows about every physics step: where the hip is over
        the feet, whatever the footprints (a periodic gait: its first cycle's table turned by the
        rotation of the cycle each time is in; a ladder's: each half step's row turned by its footprint's)."""
        times = np.asarray(times, dtype=float)
        gait = self.gait
        if not gait.periodic:
            spacing, local = gait_table(gait, ("hip over feet on footprint", self.spacing),
                                        lambda: self._build_hip_over_feet_local(gait, self.spacing))
            rows, F = self._ladder_rows(local, spacing, times)
            return np.einsum("kij,kj->ki", F[:, :3, :3], rows)
        spacing, table = gait_table(gait, ("hip over feet", self.spacing),
                                    lambda: self._build_hip_over_feet(gait, self.spacing))
        return self._cycle_rows(table, spacing, times, points=False)

    @staticmethod
    def _hip_minus_feet(robot, frames):
        """(..., 3) hip centre minus the soles' centres' midpoint, from link frames (..., n+1, 4, 4) in
        one frame (link 0 the right foot, link n the left)."""
        right, left = (np.asarray(c, dtype=float).mean(axis=0) for c in body_points(robot).sole_corners)
        hip = hip_centre_pose(robot, frames)[0]
        sole_right = frames[..., 0, :3, :3] @ right + frames[..., 0, :3, 3]
        sole_left = frames[..., -1, :3, :3] @ left + frames[..., -1, :3, 3]
        return hip - 0.5 * (sole_right + sole_left)

    @classmethod
    def _build_hip_over_feet(cls, gait, spacing):
        return cls._first_cycle(gait, spacing, lambda frames: cls._hip_minus_feet(gait.robot, frames))

    @classmethod
    def _build_hip_over_feet_local(cls, gait, spacing):
        """(spacing, (P, 2, m, 3)): per piece and stance leg, the vector in the stance footprint's axes."""
        return cls._ladder_table(gait, spacing, lambda frames: cls._hip_minus_feet(gait.robot, frames))

    def hip_height(self, t) -> float:
        """The reference hip centre's height at time t [s] [m]."""
        return float(self.at(np.array([float(t)]))[0, 0])

    def up(self, t) -> np.ndarray:
        """The reference torso's upright axis in the world at time t [s] (unit vector)."""
        up = self.at(np.array([float(t)]))[0, 1:]
        return up / math.sqrt(up @ up)
