"""Optimal transitions between two cyclic gaits (the speed ladder of the gait library).

A transition A -> B is one half step that starts in A's initial state (q0_A, qd0_A: where A's impact
and leg exchange leave the robot) and ends in B's pre-impact state (q_Ts_B, qd_Ts_B), so that B's own
impact (eqs 15-19, 24) lands exactly on B's cycle. Its spline (eqs 38-42) has those four nodes fixed;
its parameters are the intermediate configurations q_int only (2 n), chosen for minimal J_r (eq 44)
under the half step's constraints on the grid: torque (25), joint rates and limits at every instant
(26-27), the swing sole's clearance (31 and the envelope), friction, unilateral contact and CoP (32,
34, 36-37). The constraints of the two double supports (eq 28, landing, the impact's cone and
take-off, the closure, the step length) are A's and B's own: feasible by construction, constant here.

The step length of a transition is half the distance between A's rear and B's landing footprints
(the mean of the two half steps when they are symmetric), so J_r stays a cost per metre.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..dynamics import impact
from ..errors import InfeasibleGaitError
from ..gait import ReferenceGait
from ..kinematics import forward_kinematics
from .gait import OptimalGait
from .problem import Boundary, HalfStepProblem, half_step_length
from .solver import SolverSettings, check_dense, format_violations, solve
from .spline import SplineBasis

EXTRA_SEGMENTS = 2
"""A transition's spline has this many more cubic pieces than its gaits': its four end nodes come from two
different gaits, and the extra interior configurations let it join them more cheaply (measured on
SPEJBL, 0.213 -> 0.252 m/s: J_r 4.58 with 3 pieces, 4.36 with 4, 4.31 with 5)."""

EXACT_GROUPS = {"joint_velocity": 0.0, "joint_limits": 0.0}
"""A transition's margins for the groups bounded at each piece's closed-form extrema, exact at every
instant: none. (Its end values are its gaits', which sit on their own margins where these groups bind:
a margin here would make those fixed values violate it, and the solver's subproblem infeasible.)"""

BOUNDARY_GROUPS = ("hip_foot_distance", "landing", "impact_friction", "impact_unilateral", "takeoff",
                   "double_support_closure", "step_length", "speed")
"""The groups fixed by A's and B's double supports."""


class TransitionProblem(HalfStepProblem):
    """The half step from gait A's initial state to gait B's pre-impact state; P = q_int (2 n)."""

    moves_double_supports = False

    def __init__(self, start, end, segments: int | None = None):
        if start.robot is not end.robot and start.robot.name != end.robot.name:
            raise ValueError(f"a transition joins gaits of one robot, got {start.robot.name} and {end.robot.name}")
        if start.settings.step_duration != end.settings.step_duration:
            raise ValueError(f"a transition joins gaits of one Ts, got {start.settings.step_duration} and "
                             f"{end.settings.step_duration} s")
        segments = start.settings.segments + EXTRA_SEGMENTS if segments is None else int(segments)
        if segments < 2:
            raise ValueError(f"a transition needs segments >= 2 (one free configuration), got {segments}")
        super().__init__(start.robot, replace(start.settings, speed=None, segments=segments))
        self.start, self.end = start, end
        self.fixed_groups = BOUNDARY_GROUPS
        m = self.settings.segments
        self.n_params = (m - 1) * self.n
        # the fixed double supports: A's start, B's end (B's impact lands on B's cycle)
        self.q0, self.qd0 = np.array(start.q0), np.array(start.qd0)
        self.q_T, self.qd_T = np.array(end.q_end), np.array(end.qd_minus)
        self._boundary = self._fixed_boundary()

    def _fixed_boundary(self) -> Boundary:
        robot = self.robot
        F_T = forward_kinematics(robot, self.q_T)[-1] @ robot.swing_foot_frame  # B's landing footprint
        F_0 = forward_kinematics(robot, self.q0)[-1] @ robot.swing_foot_frame  # A's rear footprint
        return Boundary(self.q_T[None], self.qd0[None], np.array([half_step_length(F_T, F_0)]), {}, None)

    # ------------------------------------------------------------------ parameters
    def split(self, P):
        P = np.atleast_2d(P)
        return P.reshape(-1, self.settings.segments - 1, self.n), None, None

    def parameter_names(self):
        return super().parameter_names()[:self.n_params]

    def scales(self):
        return super().scales()[:self.n_params]

    def bounds(self):
        lower, upper = super().bounds()
        return lower[:self.n_params], upper[:self.n_params]

    def double_supports(self, P):
        K = P.shape[0]
        q_int = P.reshape(K, self.settings.segments - 1, self.n)
        bd = self._boundary
        bd = Boundary(np.repeat(bd.q_T, K, 0), np.repeat(bd.qd0, K, 0), np.repeat(bd.step_length, K), {}, None)
        return q_int, np.repeat(self.q0[None], K, 0), np.zeros(K), np.repeat(self.qd_T[None], K, 0), bd

    def initial_guess(self, step_length=None):
        """At each interior knot, the mean of A's and B's configurations at that instant."""
        m, Ts = self.settings.segments, self.settings.step_duration
        knots = Ts * np.arange(1, m) / m
        return (0.5 * (self.start.half_step(knots)[0] + self.end.half_step(knots)[0])).ravel()


class Transition:
    """The optimal half step from ``start``'s initial state to ``end``'s pre-impact state (one half step,
    not a cyclic gait: it is walked once, between a half step of A and one of B).

    Attributes: start, end (the OptimalGaits), parameters (q_int), cost (J_r [N^2 m s]), step_length
    (d [m]), report (SolveReport), constraint_margins (the dense re-check's smallest margin per group).
    """

    def __init__(self, start, end, parameters, report=None, check_factor: int = 10):
        m = len(parameters) // start.robot.n_joints + 1
        self.problem = TransitionProblem(start, end, segments=m)
        self.start, self.end, self.robot = start, end, start.robot
        self.settings = self.problem.settings
        self.parameters = np.array(parameters, dtype=float)
        self.parameters.setflags(write=False)
        self.report = report
        ev = self.problem.evaluate(self.parameters)
        self.cost, self._step_length = float(ev.cost[0]), float(ev.step_length[0])
        self.q0, self.qd0 = self.problem.q0.copy(), self.problem.qd0.copy()
        self.q_end, self.qd_minus = self.problem.q_T.copy(), self.problem.qd_T.copy()
        dense = np.linspace(0.0, self.settings.step_duration, check_factor * self.settings.samples)
        self.dense = self.problem.evaluate(self.parameters, times=dense, check=True)
        self.constraint_margins = {name: float(np.min(g)) for name, g in self.dense.constraints.items()}
        q_int = self.parameters.reshape(-1, self.problem.n)
        self._nodes = np.concatenate([self.q0[None], q_int, self.q_end[None], self.qd0[None], self.qd_minus[None]])

    def __reduce__(self):
        return (Transition, (self.start, self.end, np.array(self.parameters), self.report))

    @property
    def step_length(self) -> float:
        return self._step_length

    @property
    def half_period(self) -> float:
        """Ts [s] (an instantaneous double support, as its gaits')."""
        return self.settings.step_duration

    @property
    def speed(self) -> float:
        """Its own mean speed d / Ts [m/s]."""
        return self.step_length / self.half_period

    def half_step(self, t_step):
        """q, qd, qdd (..., n) at times t_step (...) in [0, Ts] [s] of the transition half step."""
        t_step = np.asarray(t_step, dtype=float)
        basis = SplineBasis(self.settings.step_duration, self.settings.segments, np.atleast_1d(t_step).ravel())
        return tuple(a.reshape(t_step.shape + (self.robot.n_joints,)) for a in basis.evaluate(self._nodes))

    def end_configuration(self):
        """q at Ts- in the stance convention, both feet flat: B's (its impact lands on B's cycle)."""
        return self.q_end.copy()

    # a half step of the reference-gait interface (reference.gait), as its gaits' are: the planned torques
    # and ground wrench of its motion with the stance foot flat, no shared load, no turning foot
    half_step_dynamics = OptimalGait.half_step_dynamics
    rear_foot_share = ReferenceGait.rear_foot_share
    pivot_twists = ReferenceGait.pivot_twists

    def landing_residual(self) -> float:
        """max |the transition's start - A's initial state| and |B's impact and leg exchange applied to the
        transition's end - B's initial state| [rad, rad/s] (eqs 23-24)."""
        q0, qd0, _ = self.half_step(np.array([0.0]))
        start = max(np.abs(q0[0] - self.start.q0).max(), np.abs(qd0[0] - self.start.qd0).max())
        return float(max(start, impact_gap(self, self.end)))

    def __repr__(self) -> str:
        return (f"Transition({self.robot.name}, v {self.start.speed:.4f} -> {self.end.speed:.4f} m/s, "
                f"d = {self.step_length:.4f} m, J_r = {self.cost:.5g})")


def impact_gap(before, after) -> float:
    """max |the impact and leg exchange (eqs 15-19, 23-24) at the end of half step ``before`` - the start
    of half step ``after``| [rad, rad/s]; each an OptimalGait or a Transition (``impact_gap(g, g)``: how
    far from cyclic gait g is)."""
    Ts = before.settings.step_duration
    q_end, qd_end, _ = before.half_step(np.array([Ts]))
    q0, qd0, _ = after.half_step(np.array([0.0]))
    landed = impact(before.robot, q_end[0], qd_end[0], friction_coefficient=before.problem.mu)
    return float(max(np.abs(landed.q_plus - q0[0]).max(), np.abs(landed.qd_plus - qd0[0]).max()))


def optimize_transition(start, end, solver: SolverSettings | None = None, restarts: int = 2) -> Transition:
    """The optimal transition from gait ``start`` to gait ``end`` (OptimalGaits of one robot and Ts).

    Raises:
        InfeasibleGaitError: none was found; the message names every violated constraint.
    """
    solver = solver or SolverSettings(verbose=False)
    problem = TransitionProblem(start, end)
    P = problem.initial_guess()
    best = None
    for attempt in range(restarts + 1):
        P_new, report = solve(problem, P, solver, margins_by_group=EXACT_GROUPS)
        _, violations = check_dense(problem, P_new, solver)
        if best is None or (bool(violations), report.cost) < (bool(best[2]), best[1].cost):
            best = (P_new, report, violations)
        if report.success and not violations:
            break
        P = P_new
    P, report, violations = best
    if violations:
        raise InfeasibleGaitError(
            f"no feasible transition for {start.robot.name} from {start.speed:.4f} to {end.speed:.4f} m/s; "
            f"solver: '{report.message}'; violated on the {solver.check_factor}x dense grid:\n"
            + format_violations(violations), violations)
    return Transition(start, end, P, report, solver.check_factor)
