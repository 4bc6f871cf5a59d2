"""SQP solution of the optimal cyclic half step (Tlalolini et al. 2008, §4.4 eq 45 and §5).

The paper solves ``min J_r(P) s.t. g_j(P) <= 0`` with Matlab's SQP (fmincon). Here: scipy's SLSQP on
the scaled parameters P / scale, with the exact derivatives of :mod:`reference.optimal.derivatives`
(or, as an option, central finite differences computed in one vectorised evaluation of the 2 n_P + 1
perturbed parameter vectors). The constraints are imposed with a
small margin on the optimisation grid; after the solver stops, the result is re-checked on a grid ten
times denser, and the solver's own status is never taken on trust.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, minimize

from .derivatives import DerivativeUnavailable, evaluate_with_gradients
from .problem import HalfStepProblem


@dataclass(frozen=True)
class SolverSettings:
    """Settings of the SQP solve; saved with every gait."""

    max_iterations: int = 300
    """SLSQP iteration limit."""
    tolerance: float = 1e-7
    """SLSQP ftol on the scaled cost."""
    margin: float = 1e-3
    """Every normalised inequality is imposed as g >= margin on the optimisation grid, so that it holds
    between the grid points too."""
    dynamic_margin: float = 3e-3
    """The margin of the constraints computed by Newton-Euler on the coarser grid (torque, CoP,
    friction, unilateral contact)."""
    check_factor: int = 10
    """The dense re-check uses check_factor times the optimisation samples."""
    check_tolerance: float = 1e-6
    """A normalised constraint passes the dense check when g >= -check_tolerance."""
    fd_step: float = 1e-6
    """Central finite-difference step on the scaled parameters."""
    first_step_box: float | None = 0.5
    """The first ``box_iterations`` SQP iterations keep each scaled parameter within this of the start (a
    trust region, which SLSQP lacks: its first steps, with an identity Hessian, can leave the region where
    the constraints' linearisation holds, and an unreachable double support follows); None: none.
    Measured from the default guesses: SPEJBL 3.6 s instead of 5.7 s, Dany Walker 3.5 s instead of 16 s,
    planar7 1.7 s instead of 3.9 s, to the same optima."""
    box_iterations: int = 20
    """SQP iterations in that box before the unbounded run."""
    derivatives: str = "exact"
    """"exact" (:mod:`reference.optimal.derivatives`; central differences only where the double-support
    inverse kinematics did not close, counted in ``SolveReport.fallbacks``) or "finite-difference"."""
    verbose: bool = True
    """Print one line per SQP iteration."""

    def __post_init__(self):
        if self.derivatives not in DERIVATIVES:
            raise ValueError(f"derivatives must be one of {DERIVATIVES}, got {self.derivatives!r}")


DERIVATIVES = ("exact", "finite-difference")
NO_MARGIN = ("double_support_closure", "step_length", "speed", "swing_foot_height")
DYNAMIC = ("torque", "cop", "friction", "unilateral")


def describe_violations(problem: HalfStepProblem, ev, tolerance: float):
    """(name, worst normalised value, readable detail) for every violated constraint group of a 1-row
    evaluation, the worst value located by the evaluation's constraint layout."""
    robot = problem.robot
    out = []
    t = ev.times
    for group in ev.layout:
        name = group.name
        g = ev.constraints[name][0]
        if group.equality:
            bad = np.abs(g).max() > tolerance
            worst = float(np.abs(g).max())
        else:
            bad = g.min() < -tolerance
            worst = float(g.min())
        if not bad:
            continue
        i = int(np.argmin(g)) if not group.equality else 0
        at = group.locate(i)
        detail = ""
        if name in ("torque", "joint_velocity", "joint_limits"):
            k, j = at.get("time"), at["joint"]
            bound_side = group.axis("bound").labels[at["bound"]]
            when = f"at t = {t[k]:.4g} s" if k is not None else \
                f"at the {group.axis('extremum').labels[at['extremum']]}"
            if name == "torque":
                value, bound = ev.tau[k, 0, j], robot.torque_limits[j]
                detail = f"Gamma[{robot.joint_names[j]}] = {value:.4g} N m, bound +-{bound:.4g} N m {when}"
            elif name == "joint_velocity":
                bound = robot.velocity_limits[j]
                detail = f"qd[{robot.joint_names[j]}] beyond +-{bound:.4g} rad/s by {-g[i] * bound:.3g} rad/s {when}"
            else:
                bound = robot.lower_limits[j] if bound_side == "lower" else robot.upper_limits[j]
                span = robot.upper_limits[j] - robot.lower_limits[j]
                detail = f"q[{robot.joint_names[j]}] beyond its limit {bound:.4g} rad by {-g[i] * span:.3g} rad {when}"
        elif name in ("cop", "friction", "unilateral"):
            k = at["time"]
            F, M = ev.wrench[k, 0, :3], ev.wrench[k, 0, 3:]
            if name == "cop":
                if F[0] > 0 and robot.planar:
                    detail = (f"CoP z = {M[1] / F[0]:.4g} m, sole -{robot.foot_length:.4g} <= z <= 0 "
                              f"at t = {t[k]:.4g} s")
                elif F[0] > 0:
                    y, z = -M[2] / F[0], M[1] / F[0]
                    detail = (f"CoP (y, z) = ({y:.4g}, {z:.4g}) m, sole |y| <= {robot.foot_width / 2:.4g}, "
                              f"-{robot.foot_length:.4g} <= z <= 0 at t = {t[k]:.4g} s")
                else:
                    detail = f"no normal force (Fx = {F[0]:.4g} N) at t = {t[k]:.4g} s"
            elif name == "friction":
                ratio = np.hypot(F[1], F[2]) / F[0] if F[0] > 0 else np.inf
                detail = f"|F_t| / Fx = {ratio:.4g}, mu = {problem.mu} at t = {t[k]:.4g} s"
            else:
                detail = f"Fx = {F[0]:.4g} N < 0 at t = {t[k]:.4g} s"
        elif name == "speed":
            v = ev.step_length[0] / problem.settings.step_duration
            detail = f"v = {v:.4g} m/s, imposed {problem.settings.speed} m/s"
        elif name == "step_length":
            detail = f"d = {ev.step_length[0]:.4g} m, minimum {problem.settings.min_step_length} m"
        elif name in ("impact_friction", "impact_unilateral"):
            I = ev.impact.impulse[0, :3]
            detail = f"impulse (Ix, Iy, Iz) = ({I[0]:.4g}, {I[1]:.4g}, {I[2]:.4g}) N s, mu = {problem.mu}"
        elif name == "swing_foot_height":
            ft = ev.air_times[at["air_time"]]
            detail = f"swing-sole corner {at['corner']} at {g[i] * robot.foot_length:.3g} m height at t = {ft:.4g} s"
        elif name == "landing":
            detail = (f"a swing-sole corner moves up at "
                      f"{-g[i] * problem.leg_reach / problem.settings.step_duration:.3g} m/s at Ts-")
        elif name == "takeoff":
            detail = f"rear-sole corner vertical velocities {np.round(ev.impact.rear_sole_vertical_velocity[0], 4)} m/s"
        elif name == "double_support_closure":
            detail = f"IK residual {ev.closure_residual[0]:.3g}"
        out.append((name, worst, detail or group.doc))
    return out


@dataclass
class SolveReport:
    """What the solver did (kept with the gait)."""

    success: bool
    status: int
    message: str
    iterations: int
    evaluations: int
    seconds: float
    cost: float
    multipliers: dict | None = None
    """Largest Lagrange multiplier of each constraint group at the solution (scaled problem): the
    groups that bind, and how hard."""
    gradients: int = 0
    """Derivative evaluations (one per SQP iteration and line search restart)."""
    fallbacks: int = 0
    """Of them, those done by central differences where the exact ones did not exist (``derivatives``
    "exact": the double-support inverse kinematics did not close)."""


def solve(problem: HalfStepProblem, P0, settings: SolverSettings = SolverSettings(), margins_by_group=None,
          iteration_offset: int = 0, step_box: float | None = None, max_iterations: int | None = None):
    """Run SLSQP from P0 once; returns (P, SolveReport). The caller re-checks the result.

    Args:
        margins_by_group: {constraint name: margin} overriding ``settings.margin`` per group.
        step_box: keep each scaled parameter within this of the (clipped) start (a trust region).
        max_iterations: overrides ``settings.max_iterations``.
    """
    scale = problem.scales()
    lower, upper = problem.bounds()
    x0 = np.clip(np.asarray(P0, dtype=float), lower, upper) / scale
    if step_box is not None:  # a trust region: the parameters within step_box scales of P0
        lower, upper = np.maximum(lower, (x0 - step_box) * scale), np.minimum(upper, (x0 + step_box) * scale)
    cache = {}
    counter = {"evaluations": 0, "iteration": iteration_offset, "gradients": 0, "fallbacks": 0}
    t_start = time.perf_counter()
    ev0 = problem.evaluate(P0)
    cost_scale = float(max(ev0.cost[0], 1e-9))
    layout = ev0.layout  # the same for every evaluation on the optimisation grid
    ineq, eq = layout.inequality, layout.equality
    has_speed = layout.equality_size > 0
    margins_by_group = dict(margins_by_group or {})

    def margin_of(k):
        if k in NO_MARGIN:
            return 0.0
        return margins_by_group.get(k, settings.dynamic_margin if k in DYNAMIC else settings.margin)

    margins = layout.inequality_margins(margin_of)

    def values(x):
        key = x.tobytes()
        if key not in cache:
            ev = problem.evaluate(x * scale)
            counter["evaluations"] += 1
            cache.clear()
            cache[key] = {"f": ev.cost[0] / cost_scale, "g": ev.values[0, ineq] - margins,
                          "h": ev.values[0, eq] if has_speed else None, "ev": ev}
        return cache[key]

    jac_cache = {}

    def jacobians(x):
        key = x.tobytes()
        if key in jac_cache:
            return jac_cache[key]
        counter["gradients"] += 1
        if settings.derivatives == "exact":
            try:
                grad = evaluate_with_gradients(problem, x * scale, values(x)["ev"])
            except DerivativeUnavailable:
                counter["fallbacks"] += 1
            else:
                jac = grad.jacobian * scale  # d/dx = d/dP * scale
                jac_cache.clear()
                jac_cache[key] = {"f": grad.cost_gradient * scale / cost_scale, "g": jac[ineq],
                                  "h": jac[eq] if has_speed else None}
                return jac_cache[key]
        h = settings.fd_step
        X = np.vstack([x, x + h * np.eye(len(x)), x - h * np.eye(len(x))])
        ev = problem.evaluate(X * scale)
        counter["evaluations"] += X.shape[0]
        n = len(x)
        f = ev.cost / cost_scale
        g, e = ev.values[:, ineq], ev.values[:, eq]
        jac_cache.clear()
        jac_cache[key] = {
            "f": (f[1:n + 1] - f[n + 1:]) / (2 * h),
            "g": ((g[1:n + 1] - g[n + 1:]) / (2 * h)).T,
            "h": ((e[1:n + 1] - e[n + 1:]) / (2 * h)).T if has_speed else None,
        }
        return jac_cache[key]

    constraints = [{"type": "ineq", "fun": lambda x: values(x)["g"], "jac": lambda x: jacobians(x)["g"]}]
    if has_speed:
        constraints.append({"type": "eq", "fun": lambda x: values(x)["h"], "jac": lambda x: jacobians(x)["h"]})

    def progress(x):
        counter["iteration"] += 1
        if settings.verbose:
            v = values(x)
            viol = max(0.0, float(-(v["g"]).min()))
            if has_speed:
                viol = max(viol, float(np.abs(v["h"]).max()))
            ev = v["ev"]
            print(f"  SQP it {counter['iteration']:3d}  J_r = {v['f'] * cost_scale:10.5g}  "
                  f"max violation = {viol:8.2e}  d = {ev.step_length[0]:.4f} m  "
                  f"v = {ev.step_length[0] / problem.settings.step_duration:.4f} m/s  "
                  f"({time.perf_counter() - t_start:5.1f} s)", flush=True)

    result = minimize(lambda x: values(x)["f"], x0, jac=lambda x: jacobians(x)["f"], method="SLSQP",
                      constraints=constraints, callback=progress, bounds=Bounds(lower / scale, upper / scale),
                      options={"maxiter": max_iterations or settings.max_iterations, "ftol": settings.tolerance,
                               "disp": False})
    P = result.x * scale
    multipliers = None
    lam = getattr(result, "multipliers", None)
    if lam is not None and len(lam) == layout.size:
        lam = np.asarray(lam)
        lam_eq, lam_ineq = lam[:layout.equality_size], lam[layout.equality_size:]  # SLSQP lists equalities first
        multipliers = {k: float(np.max(v)) for k, v in layout.split(lam_ineq, "inequality").items()}
        multipliers.update({k: float(np.max(np.abs(v))) for k, v in layout.split(lam_eq, "equality").items()})
    report = SolveReport(success=bool(result.success), status=int(result.status), message=str(result.message),
                         iterations=int(result.nit), evaluations=counter["evaluations"],
                         seconds=time.perf_counter() - t_start, cost=float(values(result.x)["f"] * cost_scale),
                         multipliers=multipliers, gradients=counter["gradients"], fallbacks=counter["fallbacks"])
    return P, report


def check_dense(problem: HalfStepProblem, P, settings: SolverSettings):
    """Re-evaluate on a grid check_factor times denser; returns (evaluation, violations)."""
    s = problem.settings
    times = np.linspace(0.0, s.step_duration, settings.check_factor * s.samples)
    ev = problem.evaluate(P, times=times, check=True)
    return ev, describe_violations(problem, ev, settings.check_tolerance)


def format_violations(violations) -> str:
    return "\n".join(f"  - {name}: worst normalised margin {worst:.3g}; {detail}" for name, worst, detail in violations)
