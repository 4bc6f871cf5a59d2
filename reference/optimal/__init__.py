"""The optimal cyclic gait of Tlalolini, Aoustin & Chevallereau (2008), sections 3–6, for any robot.

>>> from reference.optimal import optimize_gait
>>> gait = optimize_gait("spejbl", step_duration=0.58)        # doctest: +SKIP
>>> q, qd, qdd = gait.sample([0.0, 0.1, 0.7])                  # doctest: +SKIP
"""
from __future__ import annotations

import numpy as np

from ..errors import InfeasibleGaitError
from ..validation import resolve_robot
from .constraints import CONSTRAINT_DOCS, ConstraintLayout
from .gait import OptimalGait
from .problem import HalfStepProblem, ProblemSettings
from .solver import DYNAMIC, NO_MARGIN, SolverSettings, check_dense, format_violations, solve

__all__ = ["optimize_gait", "DEFAULT_STEP_DURATION", "OptimalGait", "ProblemSettings", "SolverSettings",
           "InfeasibleGaitError", "CONSTRAINT_DOCS", "ConstraintLayout", "HalfStepProblem"]


def optimize_gait(robot, step_duration: float | None = None, speed: float | None = None, *, samples: int = 50,
                  segments: int = 3, initial=None, solver: SolverSettings | None = None, restarts: int = 4,
                  **problem_options) -> OptimalGait:
    """Solve the optimal cyclic half step (eq 45) and return it as a reference gait.

    Args:
        robot: a Robot or a robot name.
        step_duration: Ts, the single-support duration [s]; None takes :data:`DEFAULT_STEP_DURATION`
            (0.58 s for SPEJBL, section 6).
        speed: imposed mean speed d / Ts [m/s] (an equality constraint), or None (free).
        samples: optimisation time-grid size (>= 50).
        segments: cubic pieces per joint (the paper's n = 3).
        initial: starting parameters P (default: :meth:`HalfStepProblem.initial_guess`), or an
            OptimalGait whose parameters to start from.
        solver: SQP settings.
        restarts: further SLSQP runs from the last point when a run stops without converging or its
            result fails the dense re-check (the violated groups then get a larger margin).
        **problem_options: other :class:`ProblemSettings` fields (friction_coefficient, ...).

    Raises:
        InfeasibleGaitError: no feasible gait was found; the message names every violated constraint
            with its value and bound. A gait is returned only if it passes the dense re-check.
    """
    robot = resolve_robot(robot)
    if step_duration is None:
        step_duration = DEFAULT_STEP_DURATION[robot.name]
    if samples < 50:
        raise ValueError(f"samples must be >= 50 (the issue's grid), got {samples}")
    settings = ProblemSettings(step_duration=step_duration, speed=speed, samples=samples, segments=segments,
                               **problem_options)
    solver = solver or SolverSettings()
    problem = HalfStepProblem(robot, settings)
    if isinstance(initial, OptimalGait):
        initial = initial.parameters
    P = problem.initial_guess() if initial is None else np.array(initial, dtype=float)
    if P.shape != (problem.n_params,):
        raise ValueError(f"initial must have shape ({problem.n_params},), got {P.shape}")
    if solver.verbose:
        v = "free" if speed is None else f"{speed} m/s"
        print(f"optimal gait for {robot.name}: Ts = {step_duration} s, speed {v}, {problem.n_params} parameters, "
              f"{samples} samples", flush=True)
    report, violations, iterations = None, [], 0
    rng = np.random.default_rng(0)  # deterministic restarts
    start = P
    margins = {}
    if solver.first_step_box is not None and solver.box_iterations > 0:
        # SLSQP has no trust region, and its first steps (identity Hessian) can leave the region where the
        # constraints' linearisation holds (an unreachable double support follows): its first iterations
        # stay in a box around the start
        start, first = solve(problem, start, solver, step_box=solver.first_step_box,
                             max_iterations=solver.box_iterations)
        iterations += first.iterations
    for attempt in range(restarts + 1):
        P_new, report_new = solve(problem, start, solver, margins_by_group=margins, iteration_offset=iterations)
        iterations += report_new.iterations
        _, violations_new = check_dense(problem, P_new, solver)
        # a converged run whose result the dense grid finds violated: violated between the grid's samples,
        # so those groups get a larger margin next time (an unconverged run's violations are its own)
        for name, _, _ in (violations_new if report_new.success else []):
            if name not in NO_MARGIN:
                margins[name] = MARGIN_GROWTH * margins.get(name, solver.dynamic_margin if name in DYNAMIC
                                                            else solver.margin)
        if report is None or _rank(report_new, violations_new) < _rank(report, violations):
            P, report, violations = P_new, report_new, violations_new
        if report.success and not violations:
            break
        # go on from where this run stopped; a run that did not move is nudged off its point
        stuck = np.allclose(P_new, start, rtol=0.0, atol=1e-9)
        start = P_new + (1e-3 * problem.scales() * rng.normal(size=problem.n_params) if stuck else 0.0)
        if attempt < restarts and solver.verbose:
            print(f"  restart {attempt + 1}/{restarts}: solver '{report_new.message}', "
                  f"{len(violations_new)} violated constraint group(s) on the dense grid", flush=True)
    report.iterations = iterations
    if violations:
        raise InfeasibleGaitError(
            f"no feasible optimal gait for {robot.name} (Ts = {step_duration} s, speed = {speed}); solver: "
            f"'{report.message}'; violated on the {solver.check_factor}x dense grid:\n" + format_violations(violations),
            violations)
    if not report.success and solver.verbose:
        print(f"  note: the solver stopped with '{report.message}', but the gait satisfies every constraint "
              f"on the dense grid", flush=True)
    gait = OptimalGait(robot, settings, P, solver, report, solver.check_factor)
    if solver.verbose:
        print(f"  {gait!r} in {report.seconds:.1f} s", flush=True)
    return gait


def _total_violation(violations):
    return sum(abs(w) for _, w, _ in violations)


def _rank(report, violations):
    """Order of preference of solver results: feasible first, then the less violated, then the cheaper."""
    return (bool(violations), _total_violation(violations), report.cost)


MARGIN_GROWTH = 3.0
"""A constraint group that the dense re-check finds violated after a converged run gets this many times
its margin on the optimisation grid in the next restart."""

DEFAULT_STEP_DURATION = {"spejbl": 0.58, "planar7": 0.58, "dany_walker": 0.58}
"""Ts [s] when none is given: section 6 of Tlalolini et al. for every robot. (For planar7, Al-Shuka et
al.'s T_s = 0.5 s stops at the straight-knee limit of the double-support inverse kinematics from the
default guess; Cuevas et al.'s 2 s for Dany Walker is a quasi-static gait.)"""
