"""The floating model of the instantaneous double support (Tlalolini et al. 2008, §2.4).

Generalised coordinates X = [X0, alpha0, q] in R^(6+n), velocities V = [0V0, 0w0, qd]: the linear
velocity of the origin of R0 and the angular velocity of link 0, both in R0 axes, then the joint rates.
"""
from __future__ import annotations

import numpy as np

from ..chain import chain_arrays
from ..kinematics import forward_kinematics
from ..validation import check_configuration, resolve_robot
from .newton_euler import generalized_forces


def mass_matrix(robot, q) -> np.ndarray:
    """Inertia matrix D(X) of eq 13, shape (..., 6+n, 6+n), by the method of Walker & Orin (eq 25).

    Column i is the Newton–Euler output [R_FR; Gamma] for V = 0, g = 0 and acceleration e_i; all the
    columns of all the samples are one vectorised Newton–Euler call. D depends on q only (everything is
    written in R0 axes).
    """
    robot = resolve_robot(robot)
    q = check_configuration(robot, q)
    batch = q.shape[:-1]
    n = robot.n_joints
    dof = n + 6
    qf = q.reshape(-1, n)
    B = qf.shape[0]
    eye = np.eye(dof)
    q_rep = np.repeat(qf, dof, axis=0)  # (B * dof, n)
    acc = np.tile(eye, (B, 1))  # row b*dof + i is e_i
    zeros_n = np.zeros_like(q_rep)
    cols = generalized_forces(robot, q_rep, zeros_n, acc[:, 6:], base_velocity=None,
                              base_acceleration=acc[:, :6], gravity=False)
    D = cols.reshape(B, dof, dof).transpose(0, 2, 1)
    return D.reshape(batch + (dof, dof))


def _skew(v):
    out = np.zeros(v.shape[:-1] + (3, 3), v.dtype)
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def swing_foot_jacobian(robot, q, frame: str = "sole") -> np.ndarray:
    """Jacobian of the swing foot's twist with respect to V (eqs 20–21), shape (..., 6, 6+n).

    The twist is [v; w]: the velocity of a reference point of the swing foot and its angular velocity.

    Args:
        frame: ``"sole"`` — the origin of the swing-foot tip frame R_{n+1} (on the sole), R0 axes: the
            form the impact model uses, so its impulse is the ground's impulse at the sole, with x0
            vertical. ``"link"`` — the origin of the last link's frame R_n, in R_n axes: eq 21 as printed
            (R_12 for SPEJBL).
    """
    robot = resolve_robot(robot)
    q = check_configuration(robot, q)
    T = forward_kinematics(robot, q)  # (..., N, 4, 4)
    n = robot.n_joints
    axis = T[..., 1:, :3, 2]  # (..., n, 3)
    origins = T[..., 1:, :3, 3]
    if frame == "sole":
        point = (T[..., -1, :, :] @ chain_arrays(robot).swing_tip)[..., :3, 3]
    elif frame == "link":
        point = T[..., -1, :3, 3]
    else:
        raise ValueError(f"frame must be 'sole' or 'link', got {frame!r}")
    J = np.zeros(q.shape[:-1] + (6, 6 + n), q.dtype)
    J[..., :3, :3] = np.eye(3)
    J[..., :3, 3:6] = -_skew(point)  # w0 x P = -P x w0  (eq 20)
    J[..., 3:, 3:6] = np.eye(3)
    J[..., :3, 6:] = np.swapaxes(np.cross(axis, point[..., None, :] - origins), -1, -2)
    J[..., 3:, 6:] = np.swapaxes(axis, -1, -2)
    if frame == "link":
        Rt = np.swapaxes(T[..., -1, :3, :3], -1, -2)  # 12A0 of eq 21
        J[..., :3, :] = Rt @ J[..., :3, :]
        J[..., 3:, :] = Rt @ J[..., 3:, :]
    return J
