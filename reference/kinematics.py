"""Forward kinematics of the serial chain from the stance foot (Tlalolini et al. 2008, section 2.2).

``forward_kinematics(robot, q)`` returns every link frame T_{0, j}, j = 0..n, in R0 (the stance-foot
tip frame), batched over any leading shape of ``q``.
"""
from __future__ import annotations

import numpy as np

from .chain import chain_arrays
from .spatial import inverse_transform, rot_x
from .validation import check_array, check_configuration, resolve_robot


def forward_kinematics(robot, q) -> np.ndarray:
    """Link frames in R0.

    Args:
        robot: a :class:`reference.robots.Robot`.
        q: joint angles [rad], shape (..., n) in ``robot.joint_names`` order.

    Returns:
        (..., n+1, 4, 4): element j is T_{0, j}, the frame of link j in R0 (link 0 = stance foot).
    """
    robot = resolve_robot(robot)
    q = check_configuration(robot, q, "q")
    ch = chain_arrays(robot)
    batch = q.shape[:-1]
    n = robot.n_joints
    qf = q.reshape(-1, n)
    # T_{j-1, j} = [P_j Rz(q_j), t_j]: the rotation column by column, (c P0 + s P1, c P1 - s P0, P2)
    c, s = np.cos(qf)[..., None], np.sin(qf)[..., None]
    A = np.empty(qf.shape + (4, 4), dtype=qf.dtype)  # complex-safe (complex-step derivatives)
    A[..., :3, 0] = c * ch.P[None, :, :, 0] + s * ch.P[None, :, :, 1]
    A[..., :3, 1] = c * ch.P[None, :, :, 1] - s * ch.P[None, :, :, 0]
    A[..., :3, 2] = ch.P[None, :, :, 2]
    A[..., :3, 3] = ch.t[None]
    A[..., 3, :3] = 0.0
    A[..., 3, 3] = 1.0
    out = np.empty((qf.shape[0], robot.n_links, 4, 4), dtype=qf.dtype)
    out[:, 0] = np.eye(4)
    for j in range(n):
        np.matmul(out[:, j], A[:, j], out=out[:, j + 1])
    return out.reshape(batch + (robot.n_links, 4, 4))


def swing_foot_pose(robot, q) -> np.ndarray:
    """T_{0, n+1}: the swing-foot tip frame in R0, shape (..., 4, 4)."""
    robot = resolve_robot(robot)
    return forward_kinematics(robot, q)[..., -1, :, :] @ robot.swing_foot_frame


def link_com_positions(robot, q) -> np.ndarray:
    """Centre of mass of every link in R0, shape (..., n+1, 3) [m]."""
    robot = resolve_robot(robot)
    frames = forward_kinematics(robot, q)
    coms = np.stack([link.com for link in robot.links])  # (n+1, 3)
    return np.einsum("...jab,jb->...ja", frames[..., :3, :3], coms) + frames[..., :3, 3]


def center_of_mass(robot, q) -> np.ndarray:
    """Whole-robot centre of mass in R0, shape (..., 3) [m]."""
    robot = resolve_robot(robot)
    masses = np.array([link.mass for link in robot.links])
    return np.einsum("j,...ja->...a", masses, link_com_positions(robot, q)) / masses.sum()


def mirror_view(robot, q) -> np.ndarray:
    """The frame in which a configuration looks mirrored: R_{n+1} turned to x up, y right (4, 4)...

    For a configuration q, ``mirror_view`` returns T_{0, F'} where F' is the swing-foot tip frame with
    its x and y axes reversed, i.e. the swing-foot twin of R0 as seen from the other side. A point p
    of the robot seen from F' and reflected laterally (y -> -y) is where the mirrored robot E q has
    its corresponding point in R0 (the property the tests check).
    """
    robot = resolve_robot(robot)
    F = swing_foot_pose(robot, q)
    flip = np.diag([-1.0, -1.0, 1.0, 1.0])
    return F @ flip


def mirror_points(robot, q, points_in_base) -> np.ndarray:
    """Reflect points given in R0 for configuration q into the R0 of the exchanged configuration E q."""
    robot = resolve_robot(robot)
    points_in_base = check_array(points_in_base, "points_in_base", 3)
    T = inverse_transform(mirror_view(robot, q))
    p = np.einsum("...ab,...kb->...ka", T[..., :3, :3], points_in_base) + T[..., None, :3, 3]
    p[..., 1] = -p[..., 1]
    return p


def flat_foot_pose(lateral: float, forward: float, yaw: float = 0.0) -> np.ndarray:
    """T_{0, n+1} of a swing foot flat on the ground (Tlalolini section 3.1's (y_lf, z_lf, phi_lf)).

    Args:
        lateral: y of the swing-foot tip in R0 [m] (negative: to the left of the stance foot).
        forward: z of the swing-foot tip in R0 [m].
        yaw: rotation of the swing foot about the vertical x0 [rad].
    """
    T = np.eye(4)
    T[:3, :3] = rot_x(yaw) @ np.diag([-1.0, -1.0, 1.0])
    T[:3, 3] = [0.0, lateral, forward]
    return T


class KinematicsError(ValueError):
    """An inverse-kinematics problem without a solution within tolerance."""


def solve_swing_leg(robot, q, target, tol: float = 1e-10) -> np.ndarray:
    """Swing-leg joints that put the swing-foot tip frame at ``target`` (double support).

    The stance-leg half of ``q`` (the first n/2 joints) is kept; the second half is solved within the
    joint limits by scipy's trust-region least squares on the pose error, starting from ``q``. A leg matches
    as many pose components as it has joints: six for SPEJBL; five for a leg without hip yaw (Dany
    Walker: position and flatness, the yaw follows); three for a planar robot (x, z, pitch).

    Args:
        q: (n,) initial configuration [rad].
        target: (4, 4) desired T_{0, n+1}.
        tol: accepted residual norm [m, rad].

    Returns:
        (n,) configuration [rad].

    Raises:
        KinematicsError: when the residual stays above ``tol`` (target out of reach).
    """
    robot = resolve_robot(robot)
    from scipy.optimize import least_squares

    q = check_configuration(robot, q).astype(float).copy()
    if q.ndim != 1:
        raise ValueError(f"q must be one configuration of shape ({robot.n_joints},), got shape {q.shape}")
    target = check_array(target, "target")
    if target.shape != (4, 4):
        raise ValueError(f"target must be a (4, 4) homogeneous transform, got shape {target.shape}")
    half = robot.n_joints // 2

    def residual(x):
        qq = q.copy()
        qq[half:] = x
        T = swing_foot_pose(robot, qq)
        dR = target[:3, :3].T @ T[:3, :3]
        rot = 0.5 * np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]])
        res = np.concatenate([T[:3, 3] - target[:3, 3], rot])
        if robot.planar:
            return res[[0, 2, 4]]  # x, z and the rotation about the lateral axis
        if half == 5:
            return res[[0, 1, 2, 4, 5]]  # all but the rotation about the target's (vertical) x axis
        return res

    lo, hi = robot.lower_limits[half:], robot.upper_limits[half:]
    x0 = np.clip(q[half:], lo, hi)
    sol = least_squares(residual, x0, bounds=(lo, hi), method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        max_nfev=500)
    err = float(np.linalg.norm(residual(sol.x)))
    if err > tol:
        raise KinematicsError(f"swing-leg IK: residual {err:.3g} > tol {tol:.3g} for target position "
                              f"{target[:3, 3]} (out of reach within the joint limits?)")
    q[half:] = sol.x
    return q


def crouch(robot, knee: float, legs: str = "both") -> np.ndarray:
    """A bent-knee pose: the knees flexed by ``knee`` [rad], the ankle and hip pitch joints by knee/2 the
    other way, so the torso stays upright above flat feet.

    Args:
        legs: ``"both"`` (the two legs mirror images, q = E q), ``"stance"`` or ``"swing"`` (the other
            leg's joints left at zero).
    """
    robot = resolve_robot(robot)
    n, half = robot.n_joints, robot.n_joints // 2
    stance = np.zeros(n)
    stance[robot.joint_index("knee")] = -knee  # stance-chain flexion is negative
    stance[robot.joint_index("ankle_pitch")] = knee / 2
    stance[robot.joint_index("hip_pitch")] = knee / 2
    swing = np.zeros(n)
    swing[half:] = (np.asarray(robot.leg_exchange) @ stance)[half:]
    if legs not in ("both", "stance", "swing"):
        raise ValueError(f"legs must be 'both', 'stance' or 'swing', got {legs!r}")
    return {"both": stance + swing, "stance": stance, "swing": swing}[legs]
