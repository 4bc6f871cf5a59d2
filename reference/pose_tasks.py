"""The legs' pose task: hip centre, torso orientation and swing-foot pose, as many of their components as
a robot's legs have joints, with the residual and the Jacobian of Newton's method.

Two inverse kinematics share it: the optimal gait's double-support configuration from its geometric
parameters (:mod:`reference.optimal.geometry`, Tlalolini et al. 2008 §3.1, §4.2) and the task-space gaits'
joint motion (:mod:`reference.task_space`, Al-Shuka et al. 2019 Remarks 1-8; Cuevas et al. 2004 §3.4).

* The *hip centre* is the midpoint of the two hip joints on the pelvis (origins of the frames of the
  torso link and of the next link); the torso orientation is the torso link's.
* Components imposed (R0 axes: x0 up, y0 lateral, z0 forward), per robot: SPEJBL's six-joint legs all
  six of each pose; Dany Walker's five-joint legs (no hip yaw) leave the yaws (about x0) free; planar7's
  three-joint legs impose the sagittal ones (x, z and the rotation about y0).
* Both legs are solved at once: the stance leg carries the pelvis, both legs carry the swing foot, so the
  Jacobian is block triangular.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .kinematics import forward_kinematics


@dataclass(frozen=True)
class GeometryLayout:
    """The pose components a robot's legs impose, and the double-support parameters that fix them."""

    names: tuple
    """Names of the double-support geometric parameters (Tlalolini §3.1: x_h, y_h, z_h, theta_h of the hip
    centre, y_lf, z_lf, phi_lf of the swing foot), in order."""
    position_components: tuple
    """Components of the position errors imposed (R0 axes)."""
    rotation_components: tuple
    """Components of the rotation errors imposed (R0 axes: 0 about the vertical x0)."""


@lru_cache(maxsize=None)
def _layout(planar: bool, leg_joints: int) -> GeometryLayout:
    if planar:
        return GeometryLayout(("x_h", "z_h", "theta_h", "z_lf"), (0, 2), (1,))
    if leg_joints == 6:
        return GeometryLayout(("x_h", "y_h", "z_h", "theta_h", "y_lf", "z_lf", "phi_lf"), (0, 1, 2), (0, 1, 2))
    if leg_joints == 5:
        return GeometryLayout(("x_h", "y_h", "z_h", "theta_h", "y_lf", "z_lf"), (0, 1, 2), (1, 2))
    raise ValueError(f"no pose task for legs of {leg_joints} joints (3 planar, 5 or 6 spatial)")


def layout(robot) -> GeometryLayout:
    """The pose task of ``robot``'s legs (its number of leg joints and whether it is planar)."""
    return _layout(robot.planar, robot.n_joints // 2)


def hip_centre_pose(robot, frames):
    """Hip centre (..., 3) [m] and torso-link orientation (..., 3, 3) from link frames (..., N, 4, 4)."""
    k = robot.torso_link
    centre = 0.5 * (frames[..., k, :3, 3] + frames[..., k + 1, :3, 3])
    return centre, frames[..., k, :3, :3]


def rotation_error(R, R_des):
    """Rotation vector (approx.) [rad] from R_des to R, R0 axes: vee(R R_des^T - R_des R^T) / 2."""
    M = R @ np.swapaxes(R_des, -1, -2)
    return 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]], -1)


def pose_residual_jacobian(robot, q, targets=None, jacobian: bool = True):
    """Pose-task residual (K, m) [m, rad] and Jacobian (K, m, n) [m/rad, 1] at configurations q (K, n).

    Args:
        targets: (hip centre (K, 3) [m], torso orientation (K, 3, 3), swing-foot tip position (K, 3) [m],
            swing-foot tip orientation (K, 3, 3)) in R0; None computes no residual.
        jacobian: False computes no Jacobian.

    Returns:
        (residual or None, Jacobian or None); the rows are the imposed components of the hip-centre
        position, the torso rotation, the swing-foot position and rotation, in that order.
    """
    lay = layout(robot)
    pos, rot = list(lay.position_components), list(lay.rotation_components)
    frames = forward_kinematics(robot, q)  # (K, N, 4, 4)
    centre, R_torso = hip_centre_pose(robot, frames)
    foot = frames[:, -1] @ robot.swing_foot_frame
    r = J = None
    if targets is not None:
        centre_des, R_torso_des, foot_des, R_foot_des = targets
        r = np.concatenate([(centre - centre_des)[:, pos], rotation_error(R_torso, R_torso_des)[:, rot],
                            (foot[:, :3, 3] - foot_des)[:, pos], rotation_error(foot[:, :3, :3], R_foot_des)[:, rot]],
                           axis=1)
    if jacobian:
        # revolute joint j about z_j through o_j: a point p moves by z_j x (p - o_j), a frame turns by z_j;
        # the joints beyond the torso link do not carry the pelvis
        axes = frames[:, 1:, :3, 2]  # z_j (K, n, 3)
        origins = frames[:, 1:, :3, 3]
        k = robot.torso_link
        J_centre = np.cross(axes, centre[:, None, :] - origins)  # (K, n, 3)
        J_centre[:, k:] = 0.0
        J_torso = axes.copy()
        J_torso[:, k:] = 0.0
        J_foot = np.cross(axes, foot[:, None, :3, 3] - origins)
        J = np.swapaxes(np.concatenate([J_centre[..., pos], J_torso[..., rot], J_foot[..., pos], axes[..., rot]],
                                       axis=2), 1, 2)
    return r, J
