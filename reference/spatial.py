"""Rigid-body transforms used by the robot descriptions, the URDF writer and the kinematics.

Conventions
-----------
* Homogeneous transforms are (..., 4, 4) arrays; ``T_a_b`` maps coordinates in frame b to frame a.
* Rotations are (..., 3, 3) arrays.
* The Khalil–Kleinfinger (1985) modified Denavit–Hartenberg transform of Tlalolini et al. (2008),
  Table 1, extended with the two tree parameters (gamma, b) of the same notation::

      T_{a(j), j} = Rot(z, gamma_j) Trans(z, b_j) Rot(x, alpha_j) Trans(x, d_j) Rot(z, theta_j) Trans(z, r_j)

  With gamma = b = 0 this is exactly the four-parameter form of the paper's Table 1.
* URDF ``rpy`` angles are fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
"""
from __future__ import annotations

import numpy as np


def rot_x(angle):
    """Rotation about x by ``angle`` [rad]; broadcasts over the shape of ``angle``."""
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    out[..., 0, 0] = 1.0
    out[..., 1, 1] = c
    out[..., 1, 2] = -s
    out[..., 2, 1] = s
    out[..., 2, 2] = c
    return out


def rot_y(angle):
    """Rotation about y by ``angle`` [rad]; broadcasts over the shape of ``angle``."""
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    out[..., 1, 1] = 1.0
    out[..., 0, 0] = c
    out[..., 0, 2] = s
    out[..., 2, 0] = -s
    out[..., 2, 2] = c
    return out


def rot_z(angle):
    """Rotation about z by ``angle`` [rad]; broadcasts over the shape of ``angle``."""
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    out[..., 2, 2] = 1.0
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    return out


def homogeneous(rotation=None, translation=None):
    """4x4 transform from a rotation (3, 3) and a translation (3,) [m]."""
    out = np.eye(4)
    if rotation is not None:
        out[:3, :3] = rotation
    if translation is not None:
        out[:3, 3] = translation
    return out


def inverse_transform(T):
    """Inverse of (..., 4, 4) rigid transforms."""
    T = np.asarray(T, dtype=float)
    R = T[..., :3, :3]
    p = T[..., :3, 3]
    out = np.zeros_like(T)
    Rt = np.swapaxes(R, -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, p)
    out[..., 3, 3] = 1.0
    return out


def kk_transform(alpha, d, theta, r, gamma=0.0, b=0.0):
    """Khalil–Kleinfinger transform T_{a(j), j} (see module docstring); angles [rad], lengths [m].

    ``theta`` may be an array (the joint angle plus its offset); the result has shape theta.shape + (4, 4).
    """
    theta = np.asarray(theta, dtype=float)
    pre = fixed_kk_prefix(alpha, d, gamma, b)
    Rz = rot_z(theta)
    out = np.zeros(theta.shape + (4, 4))
    out[..., :3, :3] = pre[:3, :3] @ Rz
    out[..., :3, 3] = pre[:3, :3] @ np.array([0.0, 0.0, r]) + pre[:3, 3]
    out[..., 3, 3] = 1.0
    return out


def fixed_kk_prefix(alpha, d, gamma=0.0, b=0.0):
    """The joint-independent part Rot(z, gamma) Trans(z, b) Rot(x, alpha) Trans(x, d) as a 4x4."""
    A = homogeneous(rot_z(gamma), [0.0, 0.0, b])
    B = homogeneous(rot_x(alpha), None)
    C = homogeneous(None, [d, 0.0, 0.0])
    return A @ B @ C


def matrix_from_rpy(rpy):
    """URDF rotation R = Rz(yaw) Ry(pitch) Rx(roll) from ``rpy`` = (roll, pitch, yaw) [rad]."""
    roll, pitch, yaw = rpy
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def rpy_from_matrix(R):
    """URDF (roll, pitch, yaw) [rad] of a rotation matrix; exact also at pitch = ±pi/2 (gimbal lock)."""
    R = np.asarray(R, dtype=float)
    sy = np.hypot(R[0, 0], R[1, 0])
    if sy > 1e-12:
        roll = np.arctan2(R[2, 1], R[2, 2])
        pitch = np.arctan2(-R[2, 0], sy)
        yaw = np.arctan2(R[1, 0], R[0, 0])
    else:
        # cos(pitch) = 0: only roll -/+ yaw is defined; put it all in roll.
        yaw = 0.0
        pitch = np.pi / 2 if R[2, 0] < 0 else -np.pi / 2
        roll = np.arctan2(R[0, 1], R[1, 1]) if R[2, 0] < 0 else np.arctan2(-R[0, 1], R[1, 1])
    return np.array([roll, pitch, yaw])


def quaternion_xyzw_from_matrix(R):
    """Unit quaternion (x, y, z, w) of a rotation matrix (PyBullet's order)."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        w = 0.25 * s
        x = (R[2, 1] - R[1, 2]) / s
        y = (R[0, 2] - R[2, 0]) / s
        z = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        w = (R[2, 1] - R[1, 2]) / s
        x = 0.25 * s
        y = (R[0, 1] + R[1, 0]) / s
        z = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        w = (R[0, 2] - R[2, 0]) / s
        x = (R[0, 1] + R[1, 0]) / s
        y = 0.25 * s
        z = (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        w = (R[1, 0] - R[0, 1]) / s
        x = (R[0, 2] + R[2, 0]) / s
        y = (R[1, 2] + R[2, 1]) / s
        z = 0.25 * s
    q = np.array([x, y, z, w])
    return q / np.linalg.norm(q)


def quaternion_xyzw_product(a, b) -> tuple:
    """The product a b of quaternions (x, y, z, w), as a tuple of floats (plain arithmetic: the envs
    call it every step)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def matrix_from_quaternion_xyzw(q):
    """Rotation matrix of a quaternion (x, y, z, w)."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def box_inertia(mass, size):
    """Principal moments [kg m^2] of a solid box of ``mass`` [kg] and edge lengths ``size`` (3,) [m]."""
    a, b, c = size
    return mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def cylinder_inertia(mass, radius, length, axis):
    """Principal moments [kg m^2] of a solid cylinder along coordinate ``axis`` (0, 1 or 2)."""
    axial = 0.5 * mass * radius ** 2
    transverse = mass * (3 * radius ** 2 + length ** 2) / 12.0
    out = np.full(3, transverse)
    out[axis] = axial
    return out


def rotation_angle(R):
    """Angle [rad] of a rotation matrix, robust near 0 (used to compare frames)."""
    R = np.asarray(R, dtype=float)
    # The skew part gives sin precisely for small angles, the trace gives cos.
    s = 0.5 * np.linalg.norm(np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                                       R[..., 1, 0] - R[..., 0, 1]], axis=-1), axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(s, c)
