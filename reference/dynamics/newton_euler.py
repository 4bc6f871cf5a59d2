"""Recursive Newton–Euler inverse dynamics with the stance foot as the base (Tlalolini et al. 2008, §2.3).

The paper writes the recursion in each link's own frame (eqs 2–10). Here the same recursion is written
with every vector projected on the axes of R0 at the current instant, which turns each sum of the
forward and backward passes into a cumulative sum over the chain and makes the whole computation one
vectorised pass over any batch of samples (no Python loop over samples):

* forward (eqs 2–5):  w_j = w_{j-1} + qd_j z_j,
  wd_j = wd_{j-1} + qdd_j z_j + w_{j-1} x qd_j z_j,
  a_j = a_{j-1} + wd_{j-1} x P_j + w_{j-1} x (w_{j-1} x P_j),   with w_0, wd_0 and a_0 = Vd_0 - g;
* link wrenches (eqs 6, 8) about each link's centre of mass c_j:
  F_j = M_j a_cj,  N_j = J_j wd_j + w_j x (J_j w_j);
* backward (eqs 7–9): f_j = sum_{k>=j} F_k,  m_j = sum_{k>=j} (N_k + (c_k - O_j) x F_k);
* torques (eq 10): Gamma_j = m_j . z_j;  the ground wrench on link 0 is (f_0, m_0) at O_0.

Gravity enters as the paper's initial condition Vd_0 = -g (eq 2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..chain import chain_arrays
from ..validation import check_array, resolve_robot

# Internally every vector is stored component-first and link-major, (3, N, B), and every rotation
# (3, 3, N, B): each arithmetic step is one numpy operation on a contiguous (N, B) slab, and the sums
# over the chain are cumulative sums over whole B-long rows. That is what makes the batched recursion
# fast (benchmarks/bench_dynamics.py).


def _cross(a, b):
    """Cross product of component-first vectors (3, ...) (in-place arithmetic: fewer temporaries)."""
    shape = np.broadcast_shapes(a.shape, b.shape)
    dtype = np.result_type(a, b)
    out = np.empty(shape, dtype)
    tmp = np.empty(shape[1:], dtype)
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        np.multiply(a[j], b[k], out=out[i])
        np.multiply(a[k], b[j], out=tmp)
        out[i] -= tmp
    return out


def _matvec(R, v, transpose=False):
    """R v (or R^T v) for component-first R (3, 3, ...) and v (3, ...)."""
    shape = np.broadcast_shapes(R.shape[2:], v.shape[1:])
    dtype = np.result_type(R, v)
    out = np.empty((3,) + shape, dtype)
    tmp = np.empty(shape, dtype)
    for i in range(3):
        row = R[:, i] if transpose else R[i]
        np.multiply(row[0], v[0], out=out[i])
        np.multiply(row[1], v[1], out=tmp)
        out[i] += tmp
        np.multiply(row[2], v[2], out=tmp)
        out[i] += tmp
    return out


def _matTvec(R, v):
    """R^T v for component-first R (3, 3, ...) and v (3, ...)."""
    return _matvec(R, v, transpose=True)


@dataclass(frozen=True, eq=False)
class LinkMotion:
    """Kinematics of every link, all in R0 axes, stored component-first; N = n + 1 links, B samples.

    The properties give the usual layout, (B, N, 3) and (B, N, 3, 3), as views.
    """

    Rc: np.ndarray
    """(3, 3, N, B) link orientations."""
    origin_c: np.ndarray
    """(3, N, B) frame origins O_j [m]."""
    com_c: np.ndarray
    """(3, N, B) centres of mass [m]."""
    omega_c: np.ndarray
    """(3, N, B) angular velocities [rad/s]."""
    omega_dot_c: np.ndarray
    """(3, N, B) angular accelerations [rad/s^2]."""
    com_velocity_c: np.ndarray
    """(3, N, B) CoM velocities [m/s]."""
    com_acceleration_c: np.ndarray
    """(3, N, B) CoM accelerations [m/s^2] (minus g when gravity was folded in)."""
    axis_c: np.ndarray
    """(3, n, B) joint axes z_j."""

    R = property(lambda self: self.Rc.transpose(3, 2, 0, 1))
    origin = property(lambda self: self.origin_c.transpose(2, 1, 0))
    com = property(lambda self: self.com_c.transpose(2, 1, 0))
    omega = property(lambda self: self.omega_c.transpose(2, 1, 0))
    omega_dot = property(lambda self: self.omega_dot_c.transpose(2, 1, 0))
    com_velocity = property(lambda self: self.com_velocity_c.transpose(2, 1, 0))
    com_acceleration = property(lambda self: self.com_acceleration_c.transpose(2, 1, 0))
    axis = property(lambda self: self.axis_c.transpose(2, 1, 0))


def link_motion(robot, q, qd, qdd, base_velocity=None, base_acceleration=None, gravity=True) -> LinkMotion:
    """Forward recursion (Tlalolini eqs 2–5) for flattened inputs q, qd, qdd of shape (B, n).

    Args:
        base_velocity: (B, 6) [V0 (m/s), w0 (rad/s)] of link 0 in R0 axes; default zero (flat stance foot).
        base_acceleration: (B, 6) [Vd0 (m/s^2), wd0 (rad/s^2)]: the acceleration of O_0 and the angular
            acceleration of link 0, in R0 axes; default zero.
        gravity: fold gravity in as Vd_0 - g (eq 2); accelerations then read "minus g".
    """
    ch = chain_arrays(robot)
    B, n = q.shape
    N = n + 1
    # A_j = P_j Rz(q_j), column by column: (c P0 + s P1, -s P0 + c P1, P2)
    c, s = np.cos(q)[..., None], np.sin(q)[..., None]
    dtype = np.result_type(q, qd, qdd)  # complex-safe (complex-step derivatives)
    A = np.empty((B, n, 3, 3), q.dtype)
    P0, P1 = ch.P[None, :, :, 0], ch.P[None, :, :, 1]
    A[..., 0] = c * P0 + s * P1
    A[..., 1] = c * P1 - s * P0
    A[..., 2] = ch.P[None, :, :, 2]
    R = np.empty((B, N, 3, 3), q.dtype)
    R[:, 0] = np.eye(3)
    for j in range(n):
        np.matmul(R[:, j], A[:, j], out=R[:, j + 1])
    Rc = np.ascontiguousarray(R.transpose(2, 3, 1, 0))  # (3, 3, N, B)

    # O_{j-1} -> O_j in R0 axes: R_{j-1} t_j
    t = ch.t.T[:, :, None]  # (3, n, 1)
    Rp = Rc[:, :, :-1]
    step = _matvec(Rp, t)  # (3, n, B)
    origin = np.zeros((3, N, B), q.dtype)
    np.cumsum(step, axis=1, out=origin[:, 1:])
    axis = Rc[:, 2, 1:]  # z_j, (3, n, B)

    def base(vec, part):
        if vec is None:
            return np.zeros((3, 1, B))
        return np.ascontiguousarray(vec[:, part].T)[:, None, :]

    w0, v0 = base(base_velocity, slice(3, 6)), base(base_velocity, slice(0, 3))
    wd0, a0 = base(base_acceleration, slice(3, 6)), base(base_acceleration, slice(0, 3))
    if gravity:
        a0 = a0 - ch.gravity[:, None, None]

    qd_t, qdd_t = qd.T[None], qdd.T[None]  # (1, n, B)
    # eq 2: angular velocities
    spin = qd_t * axis  # qd_j z_j
    omega = np.empty((3, N, B), dtype)
    omega[:, :1] = w0
    omega[:, 1:] = w0 + np.cumsum(spin, axis=1)
    w_prev = omega[:, :-1]
    # eq 4: angular accelerations
    omega_dot = np.empty((3, N, B), dtype)
    omega_dot[:, :1] = wd0
    omega_dot[:, 1:] = wd0 + np.cumsum(qdd_t * axis + _cross(w_prev, spin), axis=1)
    wd_prev = omega_dot[:, :-1]
    # eqs 3 and 5: velocity and acceleration of the frame origins (revolute joints: sigma_j = 0)
    w_x_step = _cross(w_prev, step)
    v_origin = np.empty((3, N, B), dtype)
    v_origin[:, :1] = v0
    v_origin[:, 1:] = v0 + np.cumsum(w_x_step, axis=1)
    a_origin = np.empty((3, N, B), dtype)
    a_origin[:, :1] = a0
    a_origin[:, 1:] = a0 + np.cumsum(_cross(np.stack([wd_prev, w_prev], axis=1),
                                            np.stack([step, w_x_step], axis=1)).sum(axis=1), axis=1)
    # centres of mass
    lever = _matvec(Rc, ch.com.T[:, :, None])
    com = origin + lever
    w_x_lever = _cross(omega, lever)
    com_velocity = v_origin + w_x_lever
    com_acceleration = a_origin + _cross(np.stack([omega_dot, omega], axis=1),
                                         np.stack([lever, w_x_lever], axis=1)).sum(axis=1)
    return LinkMotion(Rc, origin, com, omega, omega_dot, com_velocity, com_acceleration, axis)


def _wrenches_c(robot, motion: LinkMotion):
    """Component-first inertial force F_j (eq 6) and moment N_j about the CoM (eq 8), (3, N, B)."""
    ch = chain_arrays(robot)
    J_link = ch.inertia.transpose(1, 2, 0)[..., None]  # (3, 3, N, 1)
    R = motion.Rc[:, :, None]  # (3, 3, 1, N, B)
    # N_j = R J (R^T wd) + w x R J (R^T w): the inertia is applied in the link frame, to w and wd at once
    W = np.stack([motion.omega_c, motion.omega_dot_c], axis=1)  # (3, 2, N, B)
    local = _matTvec(R, W)
    if ch.inertia_is_diagonal:
        local *= np.diagonal(ch.inertia, axis1=1, axis2=2).T[:, None, :, None]
    else:
        local = _matvec(J_link[:, :, None], local)
    Jw, Jwd = np.moveaxis(_matvec(R, local), 1, 0)
    force = ch.mass[:, None] * motion.com_acceleration_c
    moment = Jwd + _cross(motion.omega_c, Jw)
    return force, moment


def link_wrenches(robot, motion: LinkMotion):
    """Inertial force F_j (eq 6) and moment N_j about the CoM (eq 8) of every link, R0 axes, (B, N, 3)."""
    force, moment = _wrenches_c(robot, motion)
    return force.transpose(2, 1, 0), moment.transpose(2, 1, 0)


def _backward_c(motion: LinkMotion, force, moment):
    """Backward recursion (eqs 7–10) on component-first wrenches: torques (B, n), wrench on link 0 (B, 6)."""
    about_origin = moment + _cross(motion.com_c, force)  # each link's inertial moment about O_0
    f = np.cumsum(force[:, ::-1], axis=1)[:, ::-1]  # f_j = sum_{k >= j} F_k
    m0 = np.cumsum(about_origin[:, ::-1], axis=1)[:, ::-1]  # about O_0
    m = m0[:, 1:] - _cross(motion.origin_c[:, 1:], f[:, 1:])  # about O_j, j >= 1
    ax = motion.axis_c
    tau = (m[0] * ax[0] + m[1] * ax[1] + m[2] * ax[2]).T  # eq 10
    wrench = np.concatenate([f[:, 0].T, m0[:, 0].T], axis=-1)
    return tau, wrench


def backward_pass(robot, motion: LinkMotion, force, moment):
    """Backward recursion (eqs 7–10) from (B, N, 3) wrenches: joint torques (B, n) and the wrench on
    link 0 at O_0, (B, 6)."""
    return _backward_c(motion, force.transpose(2, 1, 0), moment.transpose(2, 1, 0))


def _prepare(robot, q, qd, qdd):
    n = robot.n_joints
    q = check_array(q, "q", n)
    qd = check_array(qd, "qd", n)
    qdd = check_array(qdd, "qdd", n)
    try:
        shape = np.broadcast_shapes(q.shape, qd.shape, qdd.shape)
    except ValueError as exc:
        raise ValueError(f"q, qd and qdd shapes do not broadcast: {q.shape}, {qd.shape}, {qdd.shape}") from exc
    flat = [(a if a.shape == shape else np.broadcast_to(a, shape)).reshape(-1, n) for a in (q, qd, qdd)]
    return shape[:-1], flat


PLANAR_WRENCH = (0, 2, 4)
"""Components (Fx, Fz, My) of a 6-D wrench kept for a planar robot (x0 vertical, z0 forward, y0 lateral)."""


def inverse_dynamics(robot, q, qd, qdd):
    """Joint torques and ground wrench in single support, stance foot flat (Tlalolini §2.3, eqs 1–10).

    Args:
        robot: a :class:`reference.robots.Robot`.
        q, qd, qdd: joint positions [rad], velocities [rad/s], accelerations [rad/s^2], each of shape
            (..., n) (broadcast together), in ``robot.joint_names`` order.

    Returns:
        tau: (..., n) joint torques Gamma [N m].
        wrench: the ground reaction on the stance foot at the origin of R0, in R0 axes:
            (..., 6) = (Fx, Fy, Fz, Mx, My, Mz) [N, N m] for a 3D robot, x0 vertical;
            (..., 3) = (Fx, Fz, My) for a planar robot.
    """
    robot = resolve_robot(robot)
    batch, (qf, qdf, qddf) = _prepare(robot, q, qd, qdd)
    tau, wrench = _inverse_dynamics_flat(robot, qf, qdf, qddf)
    if robot.planar:
        wrench = wrench[:, PLANAR_WRENCH]
    return tau.reshape(batch + (robot.n_joints,)), wrench.reshape(batch + (wrench.shape[-1],))


def _inverse_dynamics_flat(robot, q, qd, qdd, base_velocity=None, base_acceleration=None, gravity=True):
    motion = link_motion(robot, q, qd, qdd, base_velocity, base_acceleration, gravity)
    force, moment = _wrenches_c(robot, motion)
    return _backward_c(motion, force, moment)


def generalized_forces(robot, q, qd, qdd, base_velocity, base_acceleration, gravity=True):
    """[R_FR; Gamma] of eq 22 for the floating robot, (B, 6 + n): the wrench needed on link 0 (at O_0,
    R0 axes) and the joint torques, for given base motion. Inputs flattened (B, ·)."""
    tau, wrench = _inverse_dynamics_flat(robot, q, qd, qdd, base_velocity, base_acceleration, gravity)
    return np.concatenate([wrench, tau], axis=-1)
