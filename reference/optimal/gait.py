"""The optimal cyclic gait: the solution of :func:`reference.optimal.optimize_gait` as a reference gait."""
from __future__ import annotations

import json
from dataclasses import asdict, fields
from pathlib import Path

import numpy as np

from ..dynamics import support_margin, zmp
from ..dynamics.newton_euler import _inverse_dynamics_flat
from ..gait import ReferenceGait
from ..robots import get_robot
from ..validation import check_array
from .problem import HalfStepProblem, ProblemSettings
from .solver import SolveReport, SolverSettings
from .spline import SplineBasis

FILE_VERSION = 1
"""Version of the file written by :meth:`OptimalGait.save`."""


class OptimalGait(ReferenceGait):
    """A cyclic gait of instantaneous double supports, optimal for J_r (Tlalolini et al. 2008, eq 44).

    Attributes:
        robot, settings (ProblemSettings), solver (SolverSettings), parameters (P, the optimum),
        report (SolveReport), cost (J_r [N^2 m s]), q0, qd0 (the half step's initial state),
        qd_minus (the pre-impact joint rates), constraint_margins (name -> smallest normalised margin
        on the dense check grid; >= 0 is feasible).
    """

    planner = "optimal"

    def __init__(self, robot, settings: ProblemSettings, parameters, solver: SolverSettings | None = None,
                 report: SolveReport | None = None, check_factor: int = 10):
        self.robot = robot
        self.settings = settings
        self.solver = solver or SolverSettings()
        self.parameters = np.array(parameters, dtype=float)
        self.parameters.setflags(write=False)
        self.report = report
        self.check_factor = check_factor
        self.problem = HalfStepProblem(robot, settings)
        dense = np.linspace(0.0, settings.step_duration, check_factor * settings.samples)
        ev = self.problem.evaluate(self.parameters, times=np.linspace(0.0, settings.step_duration, settings.samples))
        self.cost = float(ev.cost[0])
        self.q0, self.qd0 = ev.q0[0].copy(), ev.qd0[0].copy()
        self.q_end, self.qd_minus = ev.q_T[0].copy(), ev.qd_T[0].copy()
        self._step_length = float(ev.step_length[0])
        self.impact_result = ev.impact
        self.dense = self.problem.evaluate(self.parameters, times=dense, check=True)
        self.constraint_margins = {name: float(np.min(g) if name != "speed" else -np.max(np.abs(g)))
                                   for name, g in self.dense.constraints.items()}
        q_int, _, _ = self.problem.split(self.parameters)
        self._nodes = np.concatenate([self.q0[None], q_int[0], self.q_end[None], self.qd0[None], self.qd_minus[None]])

    def __reduce__(self):
        # pickled as what defines it (a Ray task's result): rebuilt, and so re-checked, where unpickled
        return (OptimalGait, (self.robot, self.settings, np.array(self.parameters), self.solver, self.report,
                              self.check_factor))

    # ------------------------------------------------------------------ the interface
    @property
    def single_support_duration(self) -> float:
        return self.settings.step_duration

    @property
    def step_length(self) -> float:
        return self._step_length

    def _coefficients(self):
        """Per-piece cubic coefficients (m, 4, n) in u = (t - t_k) / h, from the knots (computed once)."""
        if getattr(self, "_coef", None) is None:
            m, T = self.settings.segments, self.settings.step_duration
            h = T / m
            knots = np.linspace(0.0, T, m + 1)
            y, s, _ = SplineBasis(T, m, knots).evaluate(self._nodes)
            y0, y1, s0, s1 = y[:-1], y[1:], h * s[:-1], h * s[1:]
            self._coef = np.stack([y0, s0, 3 * (y1 - y0) - 2 * s0 - s1, 2 * (y0 - y1) + s0 + s1], axis=1)
            self._h = h
        return self._coef, self._h

    def half_step(self, t_step):
        t_step = np.asarray(t_step, dtype=float)
        coef, h = self._coefficients()
        m = coef.shape[0]
        flat = np.clip(t_step.reshape(-1), 0.0, self.settings.step_duration)
        k = np.minimum((flat / h).astype(int), m - 1)
        u = (flat / h - k)[:, None]
        c0, c1, c2, c3 = (coef[k, i] for i in range(4))
        q = c0 + u * (c1 + u * (c2 + u * c3))
        qd = (c1 + u * (2 * c2 + 3 * u * c3)) / h
        qdd = (2 * c2 + 6 * u * c3) / h ** 2
        shape = t_step.shape + (self.robot.n_joints,)
        return q.reshape(shape), qd.reshape(shape), qdd.reshape(shape)

    def half_step_dynamics(self, t_step):
        q, qd, qdd = self.half_step(t_step)
        n = self.robot.n_joints
        tau, wrench = _inverse_dynamics_flat(self.robot, q.reshape(-1, n), qd.reshape(-1, n), qdd.reshape(-1, n))
        shape = np.shape(t_step)
        return tau.reshape(shape + (n,)), wrench.reshape(shape + (6,))

    def end_configuration(self):
        return self.q_end.copy()

    # ------------------------------------------------------------------ summaries
    @property
    def mean_normal_force(self) -> float:
        """Mean vertical ground reaction over the single support [N] (paper: 20 N for SPEJBL)."""
        t = self.dense.times
        fx = self.dense.wrench[:, 0, 0]
        return float(np.trapezoid(fx, t) / t[-1])

    @property
    def min_cop_margin(self) -> float:
        """Smallest distance of the CoP to the sole's edge over the single support [m]."""
        w = self.dense.wrench[:, 0]
        if self.robot.planar:
            w = w[:, [0, 2, 4]]
        return float(support_margin(self.robot, zmp(self.robot, w)).min())

    def summary(self) -> dict:
        return {"robot": self.robot.name, "step_duration_s": self.settings.step_duration,
                "step_length_m": self.step_length, "speed_m_per_s": self.speed, "J_r": self.cost,
                "mean_normal_force_N": self.mean_normal_force, "weight_N": self.robot.total_mass * 9.81,
                "min_cop_margin_m": self.min_cop_margin,
                "solver": asdict(self.report) if self.report is not None else None}

    def __repr__(self) -> str:
        return (f"OptimalGait({self.robot.name}, Ts = {self.settings.step_duration} s, d = {self.step_length:.4f} m, "
                f"v = {self.speed:.4f} m/s, J_r = {self.cost:.5g})")

    # ------------------------------------------------------------------ persistence
    def save(self, path) -> None:
        """Write a versioned ``.npz``: the optimal parameters with the robot, problem and solver settings."""
        meta = {"version": FILE_VERSION, "kind": "optimal", "robot": self.robot.name,
                "robot_parameters": _jsonable(asdict(self.robot.parameters)),
                "problem_settings": asdict(self.settings), "solver_settings": asdict(self.solver),
                "report": asdict(self.report) if self.report is not None else None, "cost": self.cost}
        path = Path(path)
        with open(path, "wb") as fh:
            np.savez(fh, parameters=np.asarray(self.parameters), meta=np.array(json.dumps(meta)))

    @classmethod
    def load(cls, path) -> "OptimalGait":
        """Read a gait written by :meth:`save`; the robot description must be the one it was made for."""
        meta, arrays, robot, settings, solver = read_file(path, "optimal", FILE_VERSION, "optimal-gait")
        parameters = check_array(arrays["parameters"], "parameters")
        report = SolveReport(**meta["report"]) if meta.get("report") else None
        gait = cls(robot, settings, parameters, solver, report)
        if not np.isclose(gait.cost, meta["cost"], rtol=1e-9, atol=0.0):
            raise ValueError(f"{path}: J_r recomputed as {gait.cost!r}, saved {meta['cost']!r}")
        return gait


def read_file(path, kind: str, version: int, what: str):
    """Open a gait file written by this package: (its metadata, its arrays {name: array}, the robot, the
    ProblemSettings, the SolverSettings); ValueError when it is not a ``kind`` file of ``version`` or was
    made for another description of its robot."""
    with np.load(Path(path), allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
        arrays = {name: np.array(data[name]) for name in data.files if name != "meta"}
    if meta.get("version") != version or meta.get("kind") != kind:
        raise ValueError(f"{path}: not a{'n' if what[0] in 'aeiou' else ''} {what} file of version {version} "
                         f"(version {meta.get('version')!r}, kind {meta.get('kind')!r})")
    robot = get_robot(meta["robot"])
    if _jsonable(asdict(robot.parameters)) != meta["robot_parameters"]:
        raise ValueError(f"{path}: the {what} was made for another description of {robot.name}; "
                         f"its parameters differ from reference.robots")
    saved = {**LEGACY_SOLVER_SETTINGS, **meta["solver_settings"]}
    solver = SolverSettings(**{f.name: saved[f.name] for f in fields(SolverSettings) if f.name in saved})
    return meta, arrays, robot, ProblemSettings(**meta["problem_settings"]), solver


LEGACY_SOLVER_SETTINGS = {"derivatives": "finite-difference", "first_step_box": None}
"""The solver settings of files written before these fields existed (what those solves did)."""


def _jsonable(d):
    return json.loads(json.dumps(d, default=lambda o: list(o) if isinstance(o, tuple) else str(o)))
