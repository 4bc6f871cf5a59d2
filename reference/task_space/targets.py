"""The task motion of a half step (hip centre, swing ankle and foot pitch, torso and stance-foot pitch in
the stance ground frame G of :mod:`.frames`) and the poses it asks of the robot in R0.

Tasks imposed, per robot, as many as its legs have joints (:mod:`reference.pose_tasks`):

* planar7 (3-joint legs): hip centre (forward, up), torso pitch, swing-foot tip (forward, up), pitch;
* Dany Walker (5-joint legs, no hip yaw): hip centre (3), torso roll and pitch, swing-foot tip (3),
  its roll and pitch (the yaws follow);
* SPEJBL (6-joint legs): hip centre, torso orientation, swing-foot pose (all six each).

The swing foot is given by its ankle point and its pitch phi about the lateral axis (positive: toe
down); the torso stays upright unless a torso pitch is given.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .frames import leg_geometry, pitch_rotation_in_R0, task_frames


@dataclass(frozen=True)
class Targets:
    """Task-space motion of a half step at K instants, in the stance ground frame G (see module doc).

    Each field has a value, its rate and its second derivative: shapes (3, K, 3) for points and (3, K)
    for angles, stacked as [value, rate, acceleration].
    """

    hip: np.ndarray
    """Hip centre (midpoint of the hip joints) [m, m/s, m/s^2]."""
    ankle: np.ndarray
    """Swing ankle point [m, m/s, m/s^2]."""
    pitch: np.ndarray
    """Swing-foot pitch about the lateral axis, toe down positive [rad, rad/s, rad/s^2]."""
    stance_pitch: np.ndarray | None = None
    """Stance-foot pitch (toe down positive) [rad, rad/s, rad/s^2] about its heel, which stays on the
    ground at (stance_pivot, 0, 0): a front foot turning flat after heel strike (Al-Shuka cases 3, 4).
    None: the stance foot is flat."""
    stance_pivot: float = 0.0
    """x of the stance heel in G [m] (used with ``stance_pitch``)."""

    def in_stance_foot(self) -> "Targets":
        """The same motion seen from the (turning) stance foot: G carried along by the stance foot, so the
        stance foot is flat in it. Points p: r = p - o about the pivot o (fixed), rel = R^T r,
        rel' = R^T (v - w x r), rel'' = R^T (a - wd x r - 2 w x v + w x (w x r)); angles minus the
        stance pitch (all rotations are about the same lateral axis)."""
        if self.stance_pitch is None:
            return self
        th, thd, thdd = self.stance_pitch
        c, s = np.cos(th), np.sin(th)
        K = th.shape
        R = np.zeros(K + (3, 3))  # rotation by th about y_G (left): x -> (c, 0, -s)
        R[..., 0, 0], R[..., 0, 2], R[..., 1, 1], R[..., 2, 0], R[..., 2, 2] = c, s, 1.0, -s, c
        w = np.zeros(K + (3,))
        wd = np.zeros(K + (3,))
        w[..., 1], wd[..., 1] = thd, thdd
        o = np.array([self.stance_pivot, 0.0, 0.0])

        def carried(point):
            r, v, a = point[0] - o, point[1], point[2]
            RT = np.swapaxes(R, -1, -2)
            rel = np.einsum("...ab,...b->...a", RT, r) + o
            rel_v = np.einsum("...ab,...b->...a", RT, v - np.cross(w, r))
            rel_a = np.einsum("...ab,...b->...a", RT, a - np.cross(wd, r) - 2 * np.cross(w, v)
                              + np.cross(w, np.cross(w, r)))
            return np.stack([rel, rel_v, rel_a])

        torso = -self.stance_pitch if self.torso_pitch is None else self.torso_pitch - self.stance_pitch
        return Targets(carried(self.hip), carried(self.ankle), self.pitch - self.stance_pitch, None, 0.0, torso)

    torso_pitch: np.ndarray | None = None
    """Torso pitch from upright, forward positive, in G [rad, rad/s, rad/s^2]; None: upright."""


def desired_poses(robot, targets: Targets):
    """Hip centre, torso orientation, swing-tip pose and their velocities/accelerations in R0: a dict of
    hip (3, K, 3) [m, m/s, m/s^2], R_torso (K, 3, 3), tip (3, K, 3), R_tip (K, 3, 3), torso_w and tip_w
    (2, K, 3) angular velocity and acceleration [rad/s, rad/s^2]."""
    geo = task_frames(robot)
    targets = targets.in_stance_foot()
    R = geo.R0_from_G
    hip = targets.hip @ R.T
    hip[0] += geo.G_origin_in_R0
    ankle = targets.ankle @ R.T
    ankle[0] += geo.G_origin_in_R0
    phi, phid, phidd = targets.pitch
    Rp = pitch_rotation_in_R0(phi)  # (K, 3, 3)
    r = Rp @ (R @ geo.tip_from_ankle_in_G)  # tip - ankle, R0
    axis = np.array([0.0, -1.0, 0.0])  # G's left axis in R0
    w = phid[:, None] * axis
    wd = phidd[:, None] * axis
    tip = ankle[0] + r
    tip_v = ankle[1] + np.cross(w, r)
    tip_a = ankle[2] + np.cross(wd, r) + np.cross(w, np.cross(w, r))
    R_tip = Rp @ geo.R_tip0
    K = phi.shape[0]
    if targets.torso_pitch is None:
        R_torso = np.broadcast_to(geo.R_torso0, (K, 3, 3))
        torso_w = np.zeros((2, K, 3))
    else:
        R_torso = pitch_rotation_in_R0(targets.torso_pitch[0]) @ geo.R_torso0
        torso_w = targets.torso_pitch[1:, :, None] * axis
    return dict(hip=hip, R_torso=R_torso, tip=np.stack([tip, tip_v, tip_a]), R_tip=R_tip,
                torso_w=torso_w, tip_w=np.stack([w, wd]))


def flat_foot_swing(gait, t_step, x, z) -> np.ndarray:
    """Swing-ankle targets (3, ..., 3) of a flat-foot walk: on its footprint (-S, W, ankle height) in the
    double support, then (x(t, k), W, ankle height + z(t, k)) over the single support, t from its start;
    x, z callables giving the k-th derivative."""
    t_step = np.asarray(t_step, dtype=float)
    geo = leg_geometry(gait.robot)
    Td, Ts, S = gait.double_support_duration, gait.single_support_duration, gait.step_length
    ankle = np.zeros((3,) + t_step.shape + (3,))
    swing = t_step >= Td
    t = np.clip(t_step - Td, 0.0, Ts)
    for k in range(3):
        ankle[k, ..., 0] = np.where(swing, x(t, k), -S if k == 0 else 0.0)
        ankle[k, ..., 2] = np.where(swing, z(t, k), 0.0)
    ankle[0, ..., 2] += geo.ankle_height
    ankle[0, ..., 1] = geo.width
    return ankle


