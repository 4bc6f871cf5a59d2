"""Exact derivatives of the optimal half step's cost and constraints with respect to its parameters P.

:meth:`HalfStepProblem.evaluate` is a chain of maps (Tlalolini et al. 2008, §5 Steps 2–6), and each link
of the chain is differentiated where it is cheapest and exact:

* **q0(p)**, the double-support inverse kinematics: the implicit-function theorem on the pose residual
  (:func:`~reference.optimal.geometry.configuration_rates`), where the inverse kinematics closed;
* **the double supports** (q_Ts = E q0, the impact and leg exchange of eqs 15–19 and 24, the step length
  and the constraint groups fixed at Ts — eq 28, landing, eqs 33 and 35, take-off): one complex-step
  evaluation (Squire & Trapp 1998) of :meth:`HalfStepProblem.boundary` along each of the n + n_geo
  directions that move q0 or qd_Ts. For real-analytic code, Im f(x + i h v) / h is the directional
  derivative to rounding (no difference is taken, so no cancellation), with h = 1e-30;
* **the splines** (eqs 38–42): linear in their nodes, so their samples' tangents are the same basis maps;
  the joints' extrema by the envelope theorem (:func:`~reference.optimal.spline.extreme_value_tangents`);
* **Newton–Euler** on the time grid: the analytic forward-mode recursion of
  :mod:`reference.dynamics.tangents` (torques and ground wrench against q, qd, qdd, then the chain rule);
* **the swing sole's corners**: a point carried by joint i moves by z_i x (p - O_i) per radian.

Where the inverse kinematics did not close (an unreachable double support), q0 is a damped
least-squares point and has no derivative the solver could use: :class:`DerivativeUnavailable` is raised,
and the solver falls back to central differences there, counting it (``SolveReport.fallbacks``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.tangents import inverse_dynamics_jacobians
from ..kinematics import forward_kinematics
from .geometry import configuration_rates
from .problem import Evaluation, HalfStepProblem
from .spline import extreme_value_tangents

COMPLEX_STEP = 1e-30
"""h of the complex step: far below any rounding of the real part, so the derivative is exact to rounding."""

CLOSED = 1e-10
"""The inverse kinematics closed when its residual is at most this (the problem's own test)."""


class DerivativeUnavailable(ValueError):
    """The exact derivatives do not exist at this P (the double-support inverse kinematics did not close)."""


@dataclass
class Gradients:
    """The evaluation at one P and the derivatives of its cost and flat constraint vector."""

    evaluation: Evaluation
    cost_gradient: np.ndarray
    """(n_P,) dJ_r / dP."""
    jacobian: np.ndarray
    """(layout.size, n_P) d(constraint values) / dP, rows in the layout's order."""


def evaluate_with_gradients(problem: HalfStepProblem, P, evaluation: Evaluation | None = None) -> Gradients:
    """Cost, constraints and their exact derivatives at one parameter vector P (n_P,).

    Args:
        evaluation: ``problem.evaluate(P)`` if already at hand (one row), to be reused.

    Raises:
        DerivativeUnavailable: the double-support inverse kinematics of P did not close.
    """
    robot, s = problem.robot, problem.settings
    P = np.asarray(P, dtype=float).reshape(-1)
    if P.shape != (problem.n_params,):
        raise ValueError(f"P must have shape ({problem.n_params},), got {P.shape}")
    ev = problem.evaluate(P[None]) if evaluation is None else evaluation
    if ev.closure_residual[0] > CLOSED:
        raise DerivativeUnavailable(f"the double-support inverse kinematics did not close (residual "
                                    f"{ev.closure_residual[0]:.3g} > {CLOSED}): no derivative of q0")
    n, m, n_P, Ts = problem.n, s.segments, problem.n_params, s.step_duration
    if not problem.moves_double_supports:  # a transition (reference.optimal.transition)
        nodes, d_nodes, boundary_tangents, d_step = _fixed_double_supports(problem, P, ev)
    else:
        nodes, d_nodes, boundary_tangents, d_step = _double_support_tangents(problem, P, ev)

    # Newton-Euler on the grid, then the chain rule through the (linear) spline samples
    times = ev.times
    basis = problem.spline_basis(times)
    samples = [np.tensordot(M, d_nodes, axes=(1, 0)) for M in (basis.position, basis.velocity, basis.acceleration)]
    tau, wrench, J = inverse_dynamics_jacobians(robot, ev.q[:, 0], ev.qd[:, 0], ev.qdd[:, 0])
    d_out = J @ np.concatenate(samples, axis=1)  # (N, n + 6, n_P)
    d_tau, d_wrench = d_out[:, :n], d_out[:, n:]

    # the cost (eq 44): trapezoidal integral of |tau|^2 over max(d, d_min)
    power = np.sum(tau ** 2, axis=-1)
    d_power = 2.0 * np.einsum("tj,tjd->td", tau, d_tau)
    dt = np.diff(times)[:, None]
    integral = float(np.sum(0.5 * (power[1:] + power[:-1]) * dt[:, 0]))
    d_integral = np.sum(0.5 * (d_power[1:] + d_power[:-1]) * dt, axis=0)
    d = float(ev.step_length[0])
    length = max(d, s.min_step_length)
    cost_gradient = d_integral / length - (integral / length ** 2 * d_step if d > s.min_step_length else 0.0)

    lay = ev.layout
    jac = lay.empty(n_P)
    written = set()

    def put(name, values):
        lay.put(jac, name, values)
        written.add(name)

    tmax, vmax = robot.torque_limits, robot.velocity_limits
    d_tau_T = np.moveaxis(d_tau, -1, 0)  # (n_P, N, n)
    put("torque", np.stack([-d_tau_T / tmax, d_tau_T / tmax], axis=-2))
    d_q_k, d_qd_k = (np.moveaxis(x, -1, 0) for x in extreme_value_tangents(Ts, m, nodes, d_nodes))
    put("joint_velocity", np.stack([-d_qd_k / vmax, d_qd_k / vmax], axis=-2))
    span = robot.upper_limits - robot.lower_limits
    put("joint_limits", np.stack([d_q_k / span, -d_q_k / span], axis=-2))
    for name, values in boundary_tangents.items():
        put(name, values)

    # the swing sole's corners through the half step
    L, W = robot.foot_length, robot.foot_width
    foot_times, in_air = problem._foot_times(times, False)
    foot_basis = problem.spline_basis(foot_times)
    frames = forward_kinematics(robot, foot_basis.position @ nodes)  # (Nf, N, 4, 4)
    foot = frames[:, -1] @ robot.swing_foot_frame
    corners = np.einsum("fab,cb->fca", foot[:, :3, :3], robot.sole_corners()) + foot[:, None, :3, 3]
    axes, origins = frames[:, 1:, :3, 2], frames[:, 1:, :3, 3]
    arms = np.cross(axes[:, :, None, :], corners[:, None] - origins[:, :, None, :])  # (Nf, n, corner, 3)
    d_q_foot = np.tensordot(foot_basis.position, d_nodes, axes=(1, 0))  # (Nf, n, n_P)
    Nf, corners_n = arms.shape[0], arms.shape[2]
    d_corners = np.moveaxis(np.swapaxes(arms.reshape(Nf, n, -1), 1, 2) @ d_q_foot, 2, 0).reshape(
        n_P, Nf, corners_n, 3)  # (n_P, Nf, corner, 3), a batched matmul (einsum is 15 times slower here)
    if not robot.planar:
        put("lateral_foot_clearance", -d_corners[..., 1] / L)
    put("swing_foot_height", d_corners[:, in_air][..., 0] / L)

    # the ground wrench's groups (eqs 32, 34, 36-37)
    mg = problem.mg
    F = wrench[:, :3]
    dF, dM = d_wrench[:, :3], d_wrench[:, 3:]
    mu = problem.mu
    d_friction = 2.0 * (mu ** 2 * F[:, 0, None] * dF[:, 0] - F[:, 2, None] * dF[:, 2])
    if not robot.planar:
        d_friction -= 2.0 * F[:, 1, None] * dF[:, 1]
    put("friction", d_friction.T / mg ** 2)
    put("unilateral", dF[:, 0].T / mg)
    cop = [L * dF[:, 0] + dM[:, 1], -dM[:, 1]]
    if not robot.planar:
        cop += [W / 2 * dF[:, 0] + dM[:, 2], W / 2 * dF[:, 0] - dM[:, 2]]
    put("cop", np.moveaxis(np.stack(cop, axis=-1), 1, 0) / (mg * L))
    if "double_support_closure" in lay:  # the inverse kinematics closed: its residual stays at zero around P
        put("double_support_closure", np.zeros((n_P,)))
    missing = [g.name for g in lay if g.name not in written]
    if missing:
        raise RuntimeError(f"no derivative written for the constraint groups {missing}")
    return Gradients(ev, cost_gradient, jac.T)


def _interior_tangents(n, m, n_P):
    """(m + 3, n, n_P) node tangents with the interior configurations q_int (P's first (m - 1) n entries)
    moving themselves, and every other node zero."""
    d_nodes = np.zeros((m + 3, n, n_P))
    for k in range(m - 1):
        d_nodes[1 + k][:, k * n:(k + 1) * n] = np.eye(n)
    return d_nodes


def _fixed_double_supports(problem, P, ev):
    """A transition's nodes: only q_int moves (its double supports are its two gaits')."""
    n, m, n_P = problem.n, problem.settings.segments, problem.n_params
    nodes = np.concatenate([ev.q0, P.reshape(m - 1, n), ev.q_T, ev.qd0, ev.qd_T], axis=0)
    return nodes, _interior_tangents(n, m, n_P), {}, np.zeros(n_P)


def _double_support_tangents(problem, P, ev):
    """The spline nodes (m + 3, n), their tangents (m + 3, n, n_P), the double supports' constraint groups'
    tangents {name: (n_P, ...)} and the step length's (n_P,): q0(p) by the implicit-function theorem, the
    rest by complex steps of :meth:`HalfStepProblem.boundary`."""
    robot = problem.robot
    n, m, n_P = problem.n, problem.settings.segments, problem.n_params
    q_int, qd_T, p = problem.split(P[None])
    q0 = ev.q0[0]
    rates_block = slice((m - 1) * n, m * n)  # qd_Ts in P
    geometry_block = slice(m * n, n_P)  # p in P

    # q0(p) and qd_Ts: the two inputs of the double supports
    d_q0 = np.zeros((n, n_P))
    d_q0[:, geometry_block] = configuration_rates(robot, q0, p[0])
    d_qd_T = np.zeros((n, n_P))
    d_qd_T[:, rates_block] = np.eye(n)
    # the double supports by complex step, along the directions that move them: qd_Ts's with q0 real
    # (one configuration: one inertia matrix), then p's (with qd_Ts real)
    h = COMPLEX_STEP
    by_rates = problem.boundary(q0[None], qd_T + 1j * h * np.eye(n))
    by_geometry = problem.boundary(q0[None] + 1j * h * d_q0[:, geometry_block].T, qd_T)

    def tangent(get):  # the derivative (n_P, ...) of a boundary output get(boundary) (directions, ...)
        rates, geometry = get(by_rates), get(by_geometry)
        out = np.zeros((n_P,) + np.broadcast_shapes(rates.shape[1:], geometry.shape[1:]))
        out[rates_block] = rates.imag / h
        out[geometry_block] = geometry.imag / h
        return out

    # the spline nodes [q0, q_int..., q_Ts, qd0, qd_Ts] and their tangents
    nodes = np.concatenate([q0[None], q_int[0], ev.q_T, ev.qd0, qd_T], axis=0)
    d_nodes = _interior_tangents(n, m, n_P)
    d_nodes[0] = d_q0
    d_nodes[m] = problem.E @ d_q0
    d_nodes[m + 1] = tangent(lambda b: b.qd0).T
    d_nodes[m + 2] = d_qd_T
    groups = {name: tangent(lambda b, name=name: b.groups[name]) for name in by_geometry.groups}
    return nodes, d_nodes, groups, tangent(lambda b: b.step_length)
