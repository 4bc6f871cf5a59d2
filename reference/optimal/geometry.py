"""The double-support boundary configuration from geometric parameters (Tlalolini et al. §3.1, §4.2).

The paper fixes the initial double-support configuration q0 by the situation of the middle of the
hips (x_h, y_h, z_h, theta_h) and of the swing (left) foot (y_lf, z_lf, phi_lf), all in R0, the two
other hip angles being zero, and solves the inverse kinematics of each leg. Here, with the pose task of
:mod:`reference.pose_tasks`:

* the hip centre's height above the stance sole is x_h, its lateral position y_h, its forward position
  z_h (R0: x up, y lateral, z forward);
* theta_h is the pitch of the torso link from upright, positive leaning forward; its roll and yaw are
  zero;
* the swing foot is flat on the ground, its toe at (0, y_lf, z_lf), turned by phi_lf about the vertical.

A robot's legs have as many joints as pose components can be imposed: SPEJBL's six-joint legs take all
seven parameters; Dany Walker's five-joint legs (no hip yaw) leave the yaws free, so phi_lf is not a
parameter; planar7's three-joint legs take (x_h, z_h, theta_h, z_lf). Both legs are solved at once by
damped Newton iterations on the stacked pose errors.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..kinematics import flat_foot_pose, forward_kinematics
from ..pose_tasks import hip_centre_pose, layout, pose_residual_jacobian
from ..spatial import rot_y


@lru_cache(maxsize=None)
def _zero_pose(robot):
    frames = forward_kinematics(robot, np.zeros(robot.n_joints))
    centre, R = hip_centre_pose(robot, frames)
    foot = frames[-1] @ robot.swing_foot_frame
    return centre, R, foot


def targets(robot, p):
    """Desired hip centre, torso orientation and swing-foot pose for geometric parameters p (K, n_geo)."""
    p = np.atleast_2d(np.asarray(p, dtype=float))
    names = layout(robot).names
    value = {name: p[:, i] for i, name in enumerate(names)}
    centre0, R0_torso, foot0 = _zero_pose(robot)
    K = p.shape[0]
    y_h = value.get("y_h", np.full(K, centre0[1]))
    y_lf = value.get("y_lf", np.full(K, foot0[1, 3]))
    phi = value.get("phi_lf", np.zeros(K))
    centre = np.stack([value["x_h"], y_h, value["z_h"]], axis=-1)
    # pitch forward = rotation about the left axis -y0
    R_torso = rot_y(-value["theta_h"]) @ R0_torso
    foot = np.stack([flat_foot_pose(y, z, f) for y, z, f in zip(y_lf, value["z_lf"], phi)])
    return centre, R_torso, foot


def _target_rates(robot, names):
    """(n_geo, 4, 3): per unit of each parameter, how the targets move — the hip centre's velocity, the
    torso's angular velocity, the swing foot's velocity and angular velocity, R0 axes (the targets are
    affine in the positions and a turn about a fixed axis in each angle)."""
    rates = np.zeros((len(names), 4, 3))
    for i, name in enumerate(names):
        if name in ("x_h", "y_h", "z_h"):
            rates[i, 0, "xyz".index(name[0])] = 1.0
        elif name == "theta_h":
            rates[i, 1, 1] = -1.0  # R = rot_y(-theta_h) R0: turning about -y0
        elif name in ("y_lf", "z_lf"):
            rates[i, 2, "xyz".index(name[0])] = 1.0
        elif name == "phi_lf":
            rates[i, 3, 0] = 1.0  # R = rot_x(phi_lf) R0: turning about x0
    return rates


def _rotation_error_rates(M):
    """(3, 3) maps of the rotation error e = vee(M - M^T) / 2, M = R R_des^T (pose_tasks.rotation_error):
    de = G w + H w_des when R turns at w and R_des at w_des (dM = [w]x M - M [w_des]x)."""
    def vee_skew(A):
        return 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])

    basis = [np.array([np.cross(np.eye(3)[k], np.eye(3)[c]) for c in range(3)]).T for k in range(3)]
    G = np.stack([vee_skew(S @ M) for S in basis], axis=1)
    H = np.stack([vee_skew(-M @ S) for S in basis], axis=1)
    return G, H


def configuration_rates(robot, q, p):
    """dq0/dp (n, n_geo) of the double-support configuration q (n,) that meets the targets of p (n_geo,):
    the implicit-function theorem on the imposed pose residual r(q, p) = 0, J_q dq = -J_p dp, with the
    exact derivatives of the rotation errors (a robot whose legs leave a yaw free meets R_des only in the
    imposed components). Only where the inverse kinematics closed."""
    lay = layout(robot)
    pos, rot = list(lay.position_components), list(lay.rotation_components)
    centre_des, R_des, foot_des = (t[0] for t in targets(robot, p))
    frames = forward_kinematics(robot, np.asarray(q, dtype=float))
    centre, R_torso = hip_centre_pose(robot, frames)
    foot = frames[-1] @ robot.swing_foot_frame
    axes, origins = frames[1:, :3, 2], frames[1:, :3, 3]  # z_j, o_j (n, 3)
    k = robot.torso_link  # the joints beyond it do not carry the pelvis
    carries = (np.arange(robot.n_joints) < k)[:, None]
    J_centre = np.cross(axes, centre - origins) * carries  # (n, 3): rows per joint
    J_torso = axes * carries
    J_foot = np.cross(axes, foot[:3, 3] - origins)
    G_t, H_t = _rotation_error_rates(R_torso @ R_des.T)
    G_f, H_f = _rotation_error_rates(foot[:3, :3] @ foot_des[:3, :3].T)
    J_q = np.concatenate([J_centre[:, pos], (J_torso @ G_t.T)[:, rot], J_foot[:, pos], (axes @ G_f.T)[:, rot]],
                         axis=1).T  # (m, n)
    rates = _target_rates(robot, lay.names)  # (n_geo, 4, 3)
    J_p = np.concatenate([-rates[:, 0][:, pos], (rates[:, 1] @ H_t.T)[:, rot], -rates[:, 2][:, pos],
                          (rates[:, 3] @ H_f.T)[:, rot]], axis=1).T  # (m, n_geo)
    if J_q.shape[0] == J_q.shape[1]:
        return -np.linalg.solve(J_q, J_p)
    return -np.linalg.lstsq(J_q, J_p, rcond=None)[0]


STALL_ITERATIONS = 5
"""An inverse-kinematics row whose residual has not fallen by 1 % in this many Newton iterations is out of
reach (it stays at its least-squares point): it stops there instead of running to ``max_iter``."""


def double_support_configuration(robot, p, q_guess, tol: float = 1e-12, max_iter: int = 60):
    """q0 (K, n) in double support for geometric parameters p (K, n_geo), by Newton's method.

    Returns:
        q: (K, n) configurations [rad].
        residual: (K,) max-norm of the final pose error [m, rad]; > tol where the target is out of reach
            (the caller turns it into the named constraint ``double_support_closure``).
    """
    centre_des, R_des, foot_des = targets(robot, p)
    q = np.array(q_guess, dtype=float, copy=True).reshape(-1, robot.n_joints)
    if q.shape[0] == 1 and centre_des.shape[0] > 1:
        q = np.repeat(q, centre_des.shape[0], axis=0)
    active = np.ones(q.shape[0], dtype=bool)
    r_norm = np.full(q.shape[0], np.inf)
    best, stalled_for = np.full(q.shape[0], np.inf), np.zeros(q.shape[0], dtype=int)
    for _ in range(max_iter):
        r, J = pose_residual_jacobian(robot, q[active], (centre_des[active], R_des[active], foot_des[active, :3, 3],
                                                         foot_des[active, :3, :3]))
        r_norm[active] = np.abs(r).max(axis=1)
        improved = r_norm < 0.99 * best
        best = np.where(improved, r_norm, best)
        stalled_for = np.where(improved, 0, stalled_for + active)
        still = (r_norm[active] > tol) & (stalled_for[active] < STALL_ITERATIONS)
        if not np.any(still):
            break
        idx = np.flatnonzero(active)[still]
        r, J = r[still], J[still]
        # damped least squares: robust near singular legs (straight knees), Newton when well posed
        lam = 1e-10 + 1e-3 * np.minimum(np.abs(r).max(axis=1), 1.0) ** 2
        JT = np.swapaxes(J, 1, 2)
        step = -np.linalg.solve(JT @ J + lam[:, None, None] * np.eye(robot.n_joints), (JT @ r[..., None]))[..., 0]
        scale = np.minimum(1.0, 0.3 / np.maximum(np.abs(step).max(axis=1), 1e-300))
        q[idx] += step * scale[:, None]
        active = np.zeros_like(active)
        active[idx] = True
    r, _ = pose_residual_jacobian(robot, q, (centre_des, R_des, foot_des[:, :3, 3], foot_des[:, :3, :3]),
                                  jacobian=False)
    return q, np.abs(r).max(axis=1)
