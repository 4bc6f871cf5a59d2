"""The optimal gait's exact derivatives against independent ones: complex steps through the plain
Newton-Euler recursion, central differences of the inverse kinematics and of the whole problem."""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

import reference.optimal.problem as problem_module
from reference.dynamics.newton_euler import _inverse_dynamics_flat
from reference.dynamics.tangents import inverse_dynamics_jacobians
from reference.optimal import OptimalGait
from reference.optimal.derivatives import DerivativeUnavailable, evaluate_with_gradients
from reference.optimal.geometry import configuration_rates, double_support_configuration
from reference.optimal.problem import HalfStepProblem, ProblemSettings
from reference.optimal.spline import extreme_value_tangents, extreme_values
from reference.robots import ROBOT_NAMES, get_robot

GAITS = Path(__file__).resolve().parents[2] / "biped_envs" / "assets" / "gaits"


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_newton_euler_tangents_equal_complex_steps_of_the_recursion(name):
    """d[tau; wrench]/d[q, qd, qdd] of the analytic forward mode equals the complex-step derivative of
    the plain recursion (exact to rounding) at random states, to 1e-12 of the largest entry."""
    robot = get_robot(name)
    n, B = robot.n_joints, 4
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.uniform(-1, 1, (B, n)), rng.uniform(-3, 3, (B, n)), rng.uniform(-8, 8, (B, n))
    tau, wrench, J = inverse_dynamics_jacobians(robot, q, qd, qdd)
    tau0, wrench0 = _inverse_dynamics_flat(robot, q, qd, qdd)
    assert np.abs(tau - tau0).max() == 0.0 and np.abs(wrench - wrench0).max() == 0.0
    h = 1e-30
    reference = np.empty_like(J)
    for k in range(3 * n):
        x = [q.astype(complex), qd.astype(complex), qdd.astype(complex)]
        x[k // n][:, k % n] += 1j * h
        t, w = _inverse_dynamics_flat(robot, *x)
        reference[:, :, k] = np.concatenate([t.imag, w.imag], axis=-1) / h
    assert np.abs(J - reference).max() <= 1e-12 * np.abs(reference).max()
    assert np.abs(reference[:, :, :n]).max() > 1.0  # the q-block is not trivially zero


def _tight_inverse_kinematics(monkeypatch):
    """Central differences of q0(p) need an inverse kinematics closed far below the step."""
    tight = functools.partial(double_support_configuration, tol=1e-15, max_iter=100)
    monkeypatch.setattr(problem_module, "double_support_configuration", tight)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_the_double_support_configuration_rates_equal_central_differences(name):
    """dq0/dp by the implicit-function theorem equals central differences of the inverse kinematics
    (Dany Walker's legs leave the yaws free: the rotation errors' exact derivatives matter there)."""
    robot = get_robot(name)
    problem = HalfStepProblem(robot, ProblemSettings())
    p = problem.split(problem.initial_guess())[2][0]
    p = p + 0.01 * problem.scales()[-len(p):] * np.random.default_rng(5).normal(size=len(p))
    guess = problem.initial_configuration_guess()
    q0, residual = double_support_configuration(robot, p[None], guess, tol=1e-15, max_iter=100)
    assert residual[0] < 1e-13
    rates = configuration_rates(robot, q0[0], p)
    h = 1e-5
    for i in range(len(p)):
        e = np.zeros(len(p))
        e[i] = h
        plus = double_support_configuration(robot, (p + e)[None], q0, tol=1e-15, max_iter=100)[0][0]
        minus = double_support_configuration(robot, (p - e)[None], q0, tol=1e-15, max_iter=100)[0][0]
        fd = (plus - minus) / (2 * h)
        assert np.abs(rates[:, i] - fd).max() <= 1e-7 * max(np.abs(fd).max(), 1.0), (i, rates[:, i], fd)


def test_the_extrema_tangents_equal_central_differences():
    """Each piece's largest and smallest q and qd move as their candidate (the envelope theorem)."""
    rng = np.random.default_rng(7)
    T, m = 0.58, 3
    nodes = rng.normal(size=(m + 3, 5))
    d_nodes = rng.normal(size=(m + 3, 5, 4))
    d_position, d_velocity = extreme_value_tangents(T, m, nodes, d_nodes)
    h = 1e-6
    for k in range(4):
        plus = extreme_values(T, m, nodes + h * d_nodes[..., k])
        minus = extreme_values(T, m, nodes - h * d_nodes[..., k])
        assert np.abs(d_position[..., k] - (plus[0] - minus[0]) / (2 * h)).max() < 1e-7
        assert np.abs(d_velocity[..., k] - (plus[1] - minus[1]) / (2 * h)).max() < 1e-7


def _points(name):
    """A feasible point (the shipped optimal gait) and an infeasible one (a perturbed default guess),
    with their problems."""
    gait = OptimalGait.load(GAITS / f"{name}_optimal.npz")
    feasible = HalfStepProblem(gait.robot, gait.settings)
    infeasible = HalfStepProblem(get_robot(name), ProblemSettings(speed=0.2))
    guess = infeasible.initial_guess()
    guess = guess + 0.02 * infeasible.scales() * np.random.default_rng(1).normal(size=len(guess))
    return [("feasible", feasible, gait.parameters), ("infeasible", infeasible, guess)]


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_exact_gradients_equal_central_differences_per_constraint_group(name, monkeypatch):
    """Cost and every constraint group: the exact derivatives equal fourth-order central differences
    (inverse kinematics closed to 1e-15) to 1e-6 of each group's largest derivative, at the shipped
    (feasible) optimum and at a perturbed default guess that violates constraints."""
    _tight_inverse_kinematics(monkeypatch)
    for kind, problem, P in _points(name):
        grad = evaluate_with_gradients(problem, P)
        ev = grad.evaluation
        if kind == "infeasible":
            assert np.any(ev.values[0, ev.layout.inequality] < 0)
        else:
            assert np.all(ev.values[0, ev.layout.inequality] >= -1e-9)
        n_P = len(P)
        h = 1e-6 * problem.scales()
        E = np.diag(h)
        v = problem.evaluate(np.vstack([P + E, P - E, P + 2 * E, P - 2 * E]))
        rows = np.concatenate([v.cost[:, None], v.values], axis=1)
        fd = ((8 * (rows[:n_P] - rows[n_P:2 * n_P]) - (rows[2 * n_P:3 * n_P] - rows[3 * n_P:])) / (12 * h[:, None])).T
        exact = np.concatenate([grad.cost_gradient[None], grad.jacobian]) * problem.scales()
        fd = fd * problem.scales()
        assert np.abs(exact[0] - fd[0]).max() <= 1e-6 * np.abs(fd[0]).max(), (kind, "cost")
        for group in ev.layout:
            rows_of = slice(group.slice.start + 1, group.slice.stop + 1)
            a, b = exact[rows_of], fd[rows_of]
            if group.name == "double_support_closure":  # closed: zero, and the differences see only rounding
                assert np.abs(a).max() == 0.0 and np.abs(b).max() < 1e-6
                continue
            assert np.abs(a - b).max() <= 1e-6 * np.abs(b).max(), (kind, group.name, np.abs(a - b).max(),
                                                                    np.abs(b).max())


def test_no_exact_gradient_where_the_inverse_kinematics_does_not_close():
    problem = HalfStepProblem(get_robot("spejbl"), ProblemSettings())
    P = problem.initial_guess()
    P[-7] += 1.0  # the hip centre a metre higher: out of reach
    with pytest.raises(DerivativeUnavailable, match="did not close"):
        evaluate_with_gradients(problem, P)


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_the_exact_and_the_finite_difference_solves_reach_the_same_optimum(name):
    """Started at the shipped optimum (solved with finite differences), the exact-derivative solve and a
    finite-difference one end at the same J_r (1e-6 relative) with the same binding constraint groups."""
    from reference.optimal import SolverSettings, optimize_gait

    shipped = OptimalGait.load(GAITS / f"{name}_optimal.npz")
    results = {}
    for mode in ("exact", "finite-difference"):
        gait = optimize_gait(name, shipped.settings.step_duration, initial=shipped.parameters,
                             solver=SolverSettings(verbose=False, derivatives=mode))
        binding = {k for k, v in gait.report.multipliers.items() if v > 1e-8}
        results[mode] = (gait.cost, binding)
    (exact, exact_binding), (fd, fd_binding) = results["exact"], results["finite-difference"]
    assert abs(exact - fd) <= 1e-6 * fd and exact <= shipped.cost * (1 + 1e-8)
    assert exact_binding == fd_binding
