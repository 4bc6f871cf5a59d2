"""Exact directional derivatives (tangents) of the Newton–Euler recursion (Tlalolini et al. 2008, §2.3).

For D directions (dq, dqd, dqdd) at a batch of samples (q, qd, qdd), :func:`inverse_dynamics_tangents`
returns the derivatives of the joint torques and of the ground wrench along each direction — the
forward-mode linearisation of :mod:`reference.dynamics.newton_euler`, line by line, in the same
component-first arrays (a tangent has one more axis, the direction: (3, D, N, B)).

One identity does the geometry. A change dq of the joint angles turns link j (and every vector fixed
in it) by the small rotation

    theta_j = sum_{l <= j} dq_l z_l           (the angular velocity's recursion, eq 2, with qd -> dq)

so dR_j = [theta_j]x R_j, a vector u fixed in link j changes by theta_j x u, and a frame origin by
dO_j = sum_{l <= j} theta_{l-1} x P_l. Everything else is the product rule on eqs 2–10. Directions in
qd only or qdd only skip the geometric terms (pass ``dq=None``), which makes the 3 n unit directions of a
Jacobian cost about 2 n tangents of the full kind.
"""
from __future__ import annotations

import numpy as np

from ..chain import chain_arrays
from .newton_euler import _backward_c, _cross, _matTvec, _matvec, _wrenches_c, link_motion


def _x(a, b):
    """a x b, None when either is None (a zero tangent)."""
    return None if a is None or b is None else _cross(a, b)


def _sum(*terms):
    """The sum of the terms that are not None (None if all are)."""
    out = None
    for t in terms:
        if t is not None:
            out = t if out is None else out + t
    return out


def _chain_sum(terms, D, N, B):
    """(3, D, N, B): row 0 = 0 (the fixed stance foot), row j = sum_{l <= j} terms_l (terms (3, D, n, B))."""
    if terms is None:
        return None
    out = np.zeros((3, D, N, B), dtype=terms.dtype)
    np.cumsum(terms, axis=2, out=out[:, :, 1:])
    return out


class _Primal:
    """The recursion's values at the samples, shaped (3, 1, ., B) to broadcast against tangents."""

    def __init__(self, robot, q, qd, qdd):
        ch = self.ch = chain_arrays(robot)
        self.q, self.qd, self.qdd = q, qd, qdd
        motion = self.motion = link_motion(robot, q, qd, qdd)
        self.force, self.moment = _wrenches_c(robot, motion)
        self.tau, self.wrench = _backward_c(motion, self.force, self.moment)
        Rc = motion.Rc
        self.step = _matvec(Rc[:, :, :-1], ch.t.T[:, :, None])[:, None]  # R_{j-1} t_j = P_j
        self.lever = _matvec(Rc, ch.com.T[:, :, None])[:, None]  # c_j - O_j
        self.z = motion.axis_c[:, None]
        self.omega, self.omega_dot = motion.omega_c[:, None], motion.omega_dot_c[:, None]
        self.spin = qd.T[None, None] * self.z
        self.w_x_step = _cross(self.omega[:, :, :-1], self.step)
        self.w_x_lever = _cross(self.omega, self.lever)
        self.R = Rc[:, :, None]  # (3, 3, 1, N, B)
        self.diagonal = np.diagonal(ch.inertia, axis1=1, axis2=2).T[:, None, :, None]  # (3, 1, N, 1)
        self.I_w, self.I_wd = self.inertia(self.omega), self.inertia(self.omega_dot)
        self.f = np.cumsum(self.force[:, ::-1], axis=1)[:, ::-1][:, None]
        about = self.moment + _cross(motion.com_c, self.force)
        self.m0 = np.cumsum(about[:, ::-1], axis=1)[:, ::-1][:, None]
        self.origin = motion.origin_c[:, None]
        self.m = self.m0[:, :, 1:] - _cross(self.origin[:, :, 1:], self.f[:, :, 1:])

    def inertia(self, v):
        """I v in R0 axes (I = R J R^T), v (3, ., N, B)."""
        local = _matTvec(self.R, v)
        local = local * self.diagonal if self.ch.inertia_is_diagonal else \
            _matvec(self.ch.inertia.transpose(1, 2, 0)[:, :, None, :, None], local)
        return _matvec(self.R, local)


def inverse_dynamics_tangents(robot, q, qd, qdd, dq=None, dqd=None, dqdd=None, primal=None):
    """Torques, ground wrench and their derivatives along D directions, stance foot fixed, gravity on.

    Args:
        robot: a :class:`reference.robots.Robot`.
        q, qd, qdd: (B, n) joint positions [rad], rates [rad/s], accelerations [rad/s^2].
        dq, dqd, dqdd: (D, B, n) the directions' components (None: zero), same units.
        primal: the recursion's values at (q, qd, qdd) from an earlier call (internal reuse).

    Returns:
        tau (B, n) [N m], wrench (B, 6) [N, N m] (as ``_inverse_dynamics_flat``), and their directional
        derivatives dtau (D, B, n), dwrench (D, B, 6) (units per unit of the direction).
    """
    given = [t for t in (dq, dqd, dqdd) if t is not None]
    if not given:
        raise ValueError("inverse_dynamics_tangents needs at least one of dq, dqd, dqdd")
    D = given[0].shape[0]
    B, n = q.shape
    for name, t in (("dq", dq), ("dqd", dqd), ("dqdd", dqdd)):
        if t is not None and t.shape != (D, B, n):
            raise ValueError(f"{name} must have shape ({D}, {B}, {n}), got {t.shape}")
    N = n + 1
    pr = primal if primal is not None else _Primal(robot, q, qd, qdd)
    ch, motion, force = pr.ch, pr.motion, pr.force
    step, lever, z, omega, omega_dot, spin = pr.step, pr.lever, pr.z, pr.omega, pr.omega_dot, pr.spin
    w_prev, wd_prev = omega[:, :, :-1], omega_dot[:, :, :-1]
    w_x_step, w_x_lever = pr.w_x_step, pr.w_x_lever

    def joints(t):  # (D, B, n) -> (1, D, n, B)
        return None if t is None else np.moveaxis(t, 2, 1)[None]

    dq_, dqd_, dqdd_ = joints(dq), joints(dqd), joints(dqdd)
    # geometry: the links' small rotations theta_j and what they move
    if dq_ is not None:
        theta = _chain_sum(dq_ * z, D, N, B)
        theta_prev = theta[:, :, :-1]
        d_step = _cross(theta_prev, step)
        d_origin = _chain_sum(d_step, D, N, B)
        d_z = _cross(theta_prev, z)  # theta_j x z_j = theta_{j-1} x z_j
        d_lever = _cross(theta, lever)
    else:
        theta = theta_prev = d_step = d_origin = d_z = d_lever = None
    # eq 2: angular velocities
    d_spin = _sum(None if dqd_ is None else dqd_ * z, None if d_z is None else qd.T[None, None] * d_z)
    d_omega = _chain_sum(d_spin, D, N, B)
    d_w_prev = None if d_omega is None else d_omega[:, :, :-1]
    # eq 4: angular accelerations
    d_omega_dot = _chain_sum(_sum(None if dqdd_ is None else dqdd_ * z,
                                  None if d_z is None else qdd.T[None, None] * d_z,
                                  _x(d_w_prev, spin), _x(w_prev, d_spin)), D, N, B)
    d_wd_prev = None if d_omega_dot is None else d_omega_dot[:, :, :-1]
    # eqs 3 and 5: the frame origins' accelerations
    d_w_x_step = _sum(_x(d_w_prev, step), _x(w_prev, d_step))
    d_a_origin = _chain_sum(_sum(_x(d_wd_prev, step), _x(wd_prev, d_step), _x(d_w_prev, w_x_step),
                                 _x(w_prev, d_w_x_step)), D, N, B)
    # the centres of mass
    d_w_x_lever = _sum(_x(d_omega, lever), _x(omega, d_lever))
    d_a_com = _sum(d_a_origin, _x(d_omega_dot, lever), _x(omega_dot, d_lever), _x(d_omega, w_x_lever),
                   _x(omega, d_w_x_lever))
    # eqs 6 and 8: F = m a_c;  N = I wd + w x I w with I = R J R^T, dI v = theta x I v - I (theta x v)
    inertia, I_w, I_wd = pr.inertia, pr.I_w, pr.I_wd
    d_I_w = _sum(_x(theta, I_w), None if d_omega is None and theta is None else
                 inertia(_sum(d_omega, None if theta is None else -_cross(theta, omega))))
    d_I_wd = _sum(_x(theta, I_wd), None if d_omega_dot is None and theta is None else
                  inertia(_sum(d_omega_dot, None if theta is None else -_cross(theta, omega_dot))))
    d_moment = _sum(d_I_wd, _x(d_omega, I_w), _x(omega, d_I_w))
    d_force = None if d_a_com is None else ch.mass[None, None, :, None] * d_a_com
    # eqs 7-10: backward sums; about_origin = N + c x F with c = O + lever
    com, F = motion.com_c[:, None], force[:, None]
    d_com = _sum(d_origin, d_lever)
    d_about = _sum(d_moment, _x(d_com, F), _x(com, d_force))
    zeros = np.zeros((3, D, N, B))
    d_force = zeros if d_force is None else d_force
    d_about = zeros if d_about is None else d_about
    d_f = np.cumsum(d_force[:, :, ::-1], axis=2)[:, :, ::-1]
    d_m0 = np.cumsum(d_about[:, :, ::-1], axis=2)[:, :, ::-1]
    f, origin, m = pr.f, pr.origin, pr.m
    d_m = _sum(d_m0[:, :, 1:], None if d_origin is None else -_cross(d_origin[:, :, 1:], f[:, :, 1:]),
               -_cross(origin[:, :, 1:], d_f[:, :, 1:]))
    d_tau = (d_m * z).sum(axis=0)
    if d_z is not None:
        d_tau = d_tau + (m * d_z).sum(axis=0)
    d_wrench = np.concatenate([d_f[:, :, 0], d_m0[:, :, 0]], axis=0)  # (6, D, B)
    return pr.tau, pr.wrench, np.swapaxes(d_tau, 1, 2), np.moveaxis(d_wrench, 0, -1)


def inverse_dynamics_jacobians(robot, q, qd, qdd):
    """Torques, ground wrench and their Jacobians with respect to q, qd and qdd at B samples:
    tau (B, n), wrench (B, 6) and (B, n + 6, 3 n) = d[tau; wrench] / d[q, qd, qdd]."""
    B, n = q.shape
    eye = np.broadcast_to(np.eye(n)[:, None, :], (n, B, n))
    primal = _Primal(robot, q, qd, qdd)
    tau, wrench, t_q, w_q = inverse_dynamics_tangents(robot, q, qd, qdd, dq=eye, primal=primal)
    _, _, t_qd, w_qd = inverse_dynamics_tangents(robot, q, qd, qdd, dqd=eye, primal=primal)
    _, _, t_qdd, w_qdd = inverse_dynamics_tangents(robot, q, qd, qdd, dqdd=eye, primal=primal)
    out = np.concatenate([np.concatenate([t, w], axis=-1) for t, w in ((t_q, w_q), (t_qd, w_qd), (t_qdd, w_qdd))],
                         axis=0)  # (3 n, B, n + 6)
    return tau, wrench, np.moveaxis(out, 0, -1)
