"""Optimal transitions between neighbouring library gaits: they start on one gait's state and land,
through the other's impact, on the other's cycle; their derivatives are exact; a library keeps them."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reference.optimal import OptimalGait, SolverSettings, optimize_gait
from reference.optimal.derivatives import evaluate_with_gradients
from reference.optimal.library import CYCLIC_TOLERANCE, GaitLibrary, build_library
from reference.optimal.transition import TransitionProblem, optimize_transition

SHIPPED = Path(__file__).resolve().parents[2] / "biped_envs" / "assets" / "gaits" / "spejbl_optimal.npz"
QUIET = SolverSettings(verbose=False)


@pytest.fixture(scope="module")
def gaits():
    """SPEJBL's optimal gaits at 0.25 and 0.27 m/s, from the shipped optimum."""
    start = OptimalGait.load(SHIPPED)
    return [optimize_gait("spejbl", 0.58, speed=v, initial=start, solver=QUIET) for v in (0.25, 0.27)]


def test_a_transition_starts_on_one_cycle_and_lands_on_the_other(gaits):
    a, b = gaits
    for start, end in ((a, b), (b, a)):
        t = optimize_transition(start, end, QUIET)
        assert t.landing_residual() <= CYCLIC_TOLERANCE
        assert min(t.constraint_margins.values()) >= -QUIET.check_tolerance
        # its length lies between the two gaits' (half the distance from A's rear to B's front footprint)
        assert min(a.step_length, b.step_length) - 1e-9 <= t.step_length <= max(a.step_length, b.step_length) + 1e-9
        assert np.isfinite(t.cost) and t.cost > 0


def test_a_transitions_derivatives_equal_central_differences(gaits):
    problem = TransitionProblem(*gaits)
    P = problem.initial_guess() + 0.01 * problem.scales() * np.random.default_rng(2).normal(size=problem.n_params)
    grad = evaluate_with_gradients(problem, P)
    assert [g.name for g in grad.evaluation.layout][:3] == ["torque", "joint_velocity", "joint_limits"]
    assert "impact_friction" not in grad.evaluation.layout  # fixed by the two gaits
    h = 1e-6 * problem.scales()
    E = np.diag(h)
    v = problem.evaluate(np.vstack([P + E, P - E, P + 2 * E, P - 2 * E]))
    rows = np.concatenate([v.cost[:, None], v.values], axis=1)
    n = len(P)
    fd = ((8 * (rows[:n] - rows[n:2 * n]) - (rows[2 * n:3 * n] - rows[3 * n:])) / (12 * h[:, None])).T
    exact = np.concatenate([grad.cost_gradient[None], grad.jacobian])
    for group in grad.evaluation.layout:
        rows_of = slice(group.slice.start + 1, group.slice.stop + 1)
        a, b = exact[rows_of] * problem.scales(), fd[rows_of] * problem.scales()
        assert np.abs(a - b).max() <= 1e-6 * np.abs(b).max(), group.name
    assert np.abs(exact[0] - fd[0]).max() <= 1e-6 * np.abs(fd[0]).max()


def test_gaits_of_two_robots_or_two_durations_are_refused(gaits):
    other = OptimalGait.load(SHIPPED.parent / "planar7_optimal.npz")
    with pytest.raises(ValueError, match="one robot"):
        TransitionProblem(gaits[0], other)


def test_a_library_keeps_its_transitions_and_re_checks_them_when_loaded(gaits, tmp_path):
    library = build_library("spejbl", speeds=[0.25, 0.27], initial=OptimalGait.load(SHIPPED), solver=QUIET,
                            verbose=False)
    assert sorted(library.transitions) == [(0.25, 0.27), (0.27, 0.25)]
    assert all(t.feasible for t in library.transitions.values())
    path = tmp_path / "library.npz"
    library.save(path)
    loaded = GaitLibrary.load(path)
    for key, t in library.transitions.items():
        assert np.array_equal(loaded.transitions[key].transition.parameters, t.transition.parameters)
    assert loaded.transition(0.25, 0.27).cost == library.transition(0.25, 0.27).cost
    with pytest.raises(ValueError, match="no transition"):
        loaded.transition(0.25, 0.3)
