"""J_r against speed (Tlalolini et al. 2008, Fig. 8): the speed imposed as an equality constraint.

The largest feasible speed is bracketed first (two solves in parallel per round), then the sweep runs
continuation chains in parallel over speeds from a quarter of the free optimum's speed up to it: down and
up from the free optimum and down from the largest feasible speed; each speed keeps its cheapest feasible
solve, an infeasible one is retried from its neighbours, and every feasible one is solved again from its
neighbours without the first-step box (:func:`speed_sweep`).
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InfeasibleGaitError
from . import optimize_gait
from .solver import SolverSettings


@dataclass
class SweepPoint:
    speed: float
    """Imposed speed [m/s]."""
    feasible: bool
    cost: float
    """J_r, NaN when infeasible."""
    step_length: float
    binding: list = field(default_factory=list)
    """Feasible: the inequality groups with the largest Lagrange multipliers, [(name, multiplier)].
    Infeasible: the violated groups, [(name, worst normalised margin)]."""
    parameters: np.ndarray | None = field(default=None, repr=False)


def _binding(report, top=4):
    if not report.multipliers:
        return []
    items = [(k, v) for k, v in report.multipliers.items() if k != "speed" and v > 1e-9]
    return sorted(items, key=lambda kv: -kv[1])[:top]


def _solve(robot_name, step_duration, speed, initial, solver):
    try:
        gait = optimize_gait(robot_name, step_duration, speed=float(speed), initial=initial, solver=solver,
                             restarts=2)
    except InfeasibleGaitError as err:
        return SweepPoint(float(speed), False, float("nan"), float("nan"),
                          [(name, worst) for name, worst, _ in err.violations])
    return SweepPoint(float(speed), True, gait.cost, gait.step_length, _binding(gait.report), gait.parameters)


def _solve_star(args):
    return _solve(*args)


def _chain(robot_name, step_duration, speeds, initial, solver):
    """Solve the speeds in order, each warm-started from the previous feasible solution."""
    out, start = [], initial
    for v in speeds:
        point = _solve(robot_name, step_duration, v, start, solver)
        out.append(point)
        if point.feasible:
            start = point.parameters
        print(f"    v = {v:.4f} m/s: " + (f"J_r = {point.cost:.5g}" if point.feasible else "infeasible"), flush=True)
    return out


def _chain_star(args):
    return _chain(*args)


def _pool(workers):
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return ProcessPoolExecutor(max_workers=workers)


def _map(star, args, workers: int) -> list:
    """[star(a) for a in args], in a process pool of up to ``workers`` when there are two or more."""
    if workers > 1 and len(args) > 1:
        with _pool(min(workers, len(args))) as pool:
            return list(pool.map(star, args))
    return [star(a) for a in args]


def maximum_speed(gait, workers: int = 2, rounds: int = 4, solver: SolverSettings | None = None):
    """Bracket the largest feasible imposed speed above the free optimum's, two solves per round.

    Returns (best feasible SweepPoint, first infeasible SweepPoint above it).
    """
    solver = solver or SolverSettings(verbose=False)
    name, Ts, P = gait.robot.name, gait.settings.step_duration, gait.parameters
    lo = SweepPoint(gait.speed, True, gait.cost, gait.step_length, _binding(gait.report), P)
    hi = None
    with _pool(workers) as pool:
        factor = 1.3
        while hi is None:
            trial = [lo.speed * factor, lo.speed * factor ** 2]
            points = list(pool.map(_solve_star, [(name, Ts, v, lo.parameters, solver) for v in trial]))
            for p in points:
                if p.feasible and p.speed > lo.speed:
                    lo = p
                elif not p.feasible and (hi is None or p.speed < hi.speed):
                    hi = p
            if lo.speed > 20 * gait.speed:
                break
        for _ in range(rounds):
            if hi is None:
                break
            trial = [lo.speed + (hi.speed - lo.speed) / 3, lo.speed + 2 * (hi.speed - lo.speed) / 3]
            points = list(pool.map(_solve_star, [(name, Ts, v, lo.parameters, solver) for v in trial]))
            for p in sorted(points, key=lambda p: p.speed):
                if p.feasible and p.speed > lo.speed:
                    lo = p
            infeasible = [p for p in points if not p.feasible and p.speed > lo.speed]
            if infeasible:
                hi = min(infeasible, key=lambda p: p.speed)
    return lo, hi


def speed_sweep(gait, speeds, workers: int = 2, solver: SolverSettings | None = None, top=None,
                polish: bool = True):
    """Optimal gaits at imposed ``speeds`` [m/s], warm-started from ``gait``: the speeds below and above
    its own form two continuation chains run in parallel; with ``top`` (a feasible SweepPoint above every
    speed, e.g. :func:`maximum_speed`'s), a third chain runs down the speeds above ``gait``'s from it, and
    each speed keeps the cheaper feasible of its two solves. An infeasible speed is retried from its
    feasible neighbours; with ``polish``, every feasible speed is solved again from its feasible
    neighbours' solutions without the first-step box, keeping the cheaper. Returns SweepPoints sorted by
    speed."""
    solver = solver or SolverSettings(verbose=False)
    speeds = np.sort(np.asarray(speeds, dtype=float))
    lower = speeds[speeds <= gait.speed][::-1]
    upper = speeds[speeds > gait.speed]
    name, Ts = gait.robot.name, gait.settings.step_duration
    args = [(name, Ts, chain, gait.parameters, solver) for chain in (lower, upper) if len(chain)]
    if top is not None and top.feasible and top.parameters is not None and len(upper):
        args.append((name, Ts, upper[::-1], top.parameters, solver))
    solved = [p for chunk in _map(_chain_star, args, workers) for p in chunk]
    best = {}
    for p in solved:  # per speed: feasible before infeasible, then the cheaper
        q = best.get(p.speed)
        if q is None or (p.feasible, -p.cost if p.feasible else 0.0) > (q.feasible, -q.cost if q.feasible else 0.0):
            best[p.speed] = p
    results = sorted(best.values(), key=lambda p: p.speed)
    # a continuation step can fail where a start from the other side succeeds: retry each infeasible
    # speed from its feasible neighbours' solutions
    for i, p in enumerate(results):
        if p.feasible:
            continue
        for j in (i + 1, i - 1):
            if 0 <= j < len(results) and results[j].feasible:
                retry = _solve(name, Ts, p.speed, results[j].parameters, solver)
                print(f"    v = {p.speed:.4f} m/s retried from v = {results[j].speed:.4f}: "
                      + (f"J_r = {retry.cost:.5g}" if retry.feasible else "infeasible"), flush=True)
                if retry.feasible:
                    results[i] = retry
                    break
    if polish:
        # the first-step box guards a solve from a far guess; started at a neighbour's optimum it can
        # hold the solve in a worse one (SPEJBL at 0.347 m/s: 6.76 boxed, 5.68 unboxed, both from the
        # 0.290 m/s gait), so each feasible speed is solved again unboxed from its neighbours, kept if cheaper
        unboxed = replace(solver, first_step_box=None)
        tasks = [(i, (name, Ts, p.speed, results[j].parameters, unboxed)) for i, p in enumerate(results)
                 for j in (i - 1, i + 1) if p.feasible and 0 <= j < len(results) and results[j].feasible]
        for (i, _), again in zip(tasks, _map(_solve_star, [t for _, t in tasks], workers)):
            if again.feasible and again.cost < results[i].cost:
                print(f"    v = {again.speed:.4f} m/s polished: J_r = {results[i].cost:.7g} -> {again.cost:.7g}",
                      flush=True)
                results[i] = again
    return results
