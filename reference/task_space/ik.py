"""Inverse kinematics of a task motion: damped Newton iterations on all instants at once, and exact joint
rates and accelerations (Al-Shuka et al. 2019, Remark 1-8; Cuevas et al. 2004, section 3.4).

qd = J^-1 xd, qdd = J^-1 (xdd - Jd qd), with Jd qd a central difference of J along qd: not differentiated
numerically from positions.
"""
from __future__ import annotations

import numpy as np

from ..kinematics import KinematicsError, forward_kinematics
from ..pose_tasks import hip_centre_pose, layout, pose_residual_jacobian
from .frames import pitch_rotation_in_R0, task_frames
from .targets import Targets, desired_poses


def _pose_targets(des):
    """The targets of :func:`reference.pose_tasks.pose_residual_jacobian` from :func:`.targets.desired_poses`."""
    return des["hip"][0], des["R_torso"], des["tip"][0], des["R_tip"]


def _task_rates(robot, des, order):
    """The imposed task components' rates (order 1) or accelerations (order 2), rows as the Jacobian's."""
    lay = layout(robot)
    pos, rot = list(lay.position_components), list(lay.rotation_components)
    return np.concatenate([des["hip"][order][:, pos], des["torso_w"][order - 1][:, rot],
                           des["tip"][order][:, pos], des["tip_w"][order - 1][:, rot]], axis=1)


def solve_inverse_kinematics(robot, targets: Targets, q_guess, tol: float = 1e-10, max_iter: int = 50,
                             rates: bool = True):
    """Joint motion (q, qd, qdd), each (K, n) in the stance convention, for the task motion ``targets``
    (qd, qdd None unless ``rates``).

    Damped Newton iterations on all K instants at once from ``q_guess`` ((n,) or (K, n) [rad]).

    Raises:
        KinematicsError: where the pose error stays above ``tol`` [m, rad] — the target is out of the
            legs' reach (a straight, singular knee; eqs 1-44/1-45) — naming the worst instant.
    """
    des = desired_poses(robot, targets)
    K = des["hip"].shape[1]
    q = np.array(q_guess, dtype=float).reshape(-1, robot.n_joints)
    q = np.repeat(q, K, axis=0) if q.shape[0] == 1 else q.copy()
    n = robot.n_joints
    for _ in range(max_iter):
        r, J = pose_residual_jacobian(robot, q, _pose_targets(des))
        err = np.abs(r).max(axis=1)
        if err.max() <= tol:
            break
        lam = 1e-12 + 1e-3 * np.minimum(err, 1.0) ** 2
        JT = np.swapaxes(J, 1, 2)
        step = -np.linalg.solve(JT @ J + lam[:, None, None] * np.eye(n), JT @ r[..., None])[..., 0]
        q += step * np.minimum(1.0, 0.3 / np.maximum(np.abs(step).max(axis=1), 1e-300))[:, None]
    else:
        r, J = pose_residual_jacobian(robot, q, _pose_targets(des))
        err = np.abs(r).max(axis=1)
    if err.max() > tol:
        i = int(np.argmax(err))
        cos_knee = knee_cosine(robot, targets)[i]
        raise KinematicsError(f"inverse kinematics: pose error {err[i]:.3g} > tol {tol:.3g} at sample {i} (hip "
                              f"{targets.hip[0, i].round(4).tolist()} m, swing ankle "
                              f"{targets.ankle[0, i].round(4).tolist()} m in the stance ground frame); "
                              f"knee cosines (eq 1-44) {cos_knee.round(4).tolist()}: the "
                              "legs cannot reach (eq 1-45 needs -1 < cos < 1)")
    if not rates:
        return q, None, None
    qd = np.linalg.solve(J, _task_rates(robot, des, 1)[..., None])[..., 0]
    eps = 1e-6
    _, Jp = pose_residual_jacobian(robot, q + eps * qd)
    _, Jm = pose_residual_jacobian(robot, q - eps * qd)
    Jd_qd = ((Jp - Jm) @ qd[..., None])[..., 0] / (2 * eps)
    qdd = np.linalg.solve(J, (_task_rates(robot, des, 2) - Jd_qd)[..., None])[..., 0]
    return q, qd, qdd


def knee_cosine(robot, targets: Targets) -> np.ndarray:
    """cos Omega of each leg (K, 2) = (Q1^2 + Q2^2 - D^2) / (2 Q1 Q2) (Al-Shuka eq 1-44 with thigh Q1 and
    shank Q2), D the hip-joint-to-ankle distance the targets ask for. Eq 1-45: the knee is regular only
    for -1 < cos Omega < 1; cos Omega -> -1 is the straight, singular knee."""
    geo = task_frames(robot)
    targets = targets.in_stance_foot()
    F = forward_kinematics(robot, np.zeros(robot.n_joints))
    centre0, _ = hip_centre_pose(robot, F[None])
    des = desired_poses(robot, targets)
    swing_ankle = des["tip"][0] - np.einsum("kab,b->ka", pitch_rotation_in_R0(targets.pitch[0]),
                                            geo.R0_from_G @ geo.tip_from_ankle_in_G)
    out = []
    for leg, ankle in zip(geo.leg_points, (np.broadcast_to(F[1, :3, 3], swing_ankle.shape), swing_ankle)):
        h, k, a = (F[i, :3, 3] for i in leg)
        Q1, Q2 = np.linalg.norm(h - k), np.linalg.norm(k - a)
        # the hip joint keeps its offset from the hip centre in the torso (turned with it)
        hip = des["hip"][0] + np.einsum("kab,b->ka", des["R_torso"] @ geo.R_torso0.T, h - centre0[0])
        D2 = np.sum((hip - ankle) ** 2, axis=-1)
        out.append((Q1 ** 2 + Q2 ** 2 - D2) / (2 * Q1 * Q2))
    return np.stack(out, axis=-1)


