"""Swing-ankle trajectories of the flat-foot cases 1 and 2 (Al-Shuka et al. 2019, section 1.1.2):
piecewise polynomials fitted to boundary, via-point and blending conditions.

Case 1 (no impact, eqs 1-22 to 1-24): x and y each a 4-4 piecewise polynomial through the obstacle
via-point (x_obs, y_obs) at t2 = T_d + T_m, from (-S, 0) at t1 = 0 to (S, 0) at t3 = T_d + T_s, with
zero velocity and acceleration at both ends and position, velocity and acceleration continuous at t2
(ten conditions per coordinate).

Case 2 (landing impact, eqs 1-25 to 1-28): zero velocity and acceleration at lift-off only; x one
cubic (the via-point released, Remark 1-6: four conditions), y a 3-3 piecewise polynomial (eight).

Cases 3 and 4 (walking patterns 2 and 3, eqs 1-29 to 1-43, :func:`foot_trajectory`): the feet turn
during the double support, the rear foot about its toe on [t1, t2], the front foot about its heel on
[t4, t5], as exact arcs; the ankle is a 4-4 spline in x and y on the swing [t2, t4] through the
via-point at t3 = t2 + Tm, matched in position, velocity and acceleration to both arcs; the foot
angle q7 is a piecewise polynomial over the whole cycle [t1, t5].

Our reading of the paper's geometry (the tests check the geometry, not the printed formulas):

* The foot is the segment toe-heel with the ankle on it (the paper's model, no ankle height), l7a
  [m] behind the toe and l7b = l7 - l7a [m] in front of the heel. q7 is the angle from +x of the
  unit vector u = (cos q7, sin q7) pointing from the toe to the heel: pi when flat, q7 < pi with the
  heel up (toe-off, q_p), q7 > pi with the toe up (heel strike, q_h). Hence toe = ankle - l7a u,
  heel = ankle + l7b u.
* Rear foot, [t1, t2], turning about its toe at (x_toe, 0): ankle = (x_toe, 0) + l7a u — eqs 1-29
  and 1-30 with their signs as printed. Front foot, [t4, t5], turning about its heel at (x_heel, 0):
  ankle = (x_heel, 0) - l7b u = (x_heel + l7b cos(q7 - pi), l7b sin(q7 - pi)) — eqs 1-34 to 1-37 as
  printed (the second "y-dot" of eq 1-37 is the acceleration).
* Pivots: the printed eqs put the rear toe at -S and the front heel at S - l7 (the toes 2S apart,
  flat ankles at -S - l7a and S - l7a). We translate that frame by +l7a so the flat ankles are at
  -S and +S as in cases 1 and 2 and the CoG planner: x_toe = -S + l7a, x_heel = S - l7b
  (:attr:`RotatingFootTrajectory.toe_pivot`, :attr:`~RotatingFootTrajectory.heel_pivot`).
* Eq 1-41 expands its pieces about t3 and t4 and eq 1-43 its middle piece about t4: typos for the
  pieces' own first knots, which :func:`fit_piecewise` uses.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np


@dataclass(frozen=True)
class PiecewisePolynomial:
    """Pieces sum_j beta_ij (t - t_i)^j on [t_i, t_{i+1}]; ``knots`` (m + 1,), ``coefficients`` a list
    of m arrays (degree_i + 1,) [SI units of the coordinate / s^j]."""

    knots: np.ndarray
    coefficients: tuple

    def __call__(self, t, derivative: int = 0) -> np.ndarray:
        """Value (or ``derivative``-th derivative) at times t (...)."""
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self.knots, t, side="right") - 1, 0, len(self.coefficients) - 1)
        out = np.zeros_like(t)
        for piece, beta in enumerate(self.coefficients):
            mask = i == piece
            if np.any(mask):
                out[mask] = _evaluate(beta, t[mask] - self.knots[piece], derivative)
        return out

    def at(self, piece: int, t: float, derivative: int = 0) -> float:
        """One piece's value at t (its own polynomial, also at the knots it shares)."""
        return float(_evaluate(self.coefficients[piece], np.array([t - self.knots[piece]]), derivative)[0])


def _evaluate(beta, s, derivative):
    out = np.zeros_like(s)
    for j in range(derivative, len(beta)):
        out += beta[j] * factorial(j) / factorial(j - derivative) * s ** (j - derivative)
    return out


def fit_piecewise(knots, degrees, conditions, blend_orders=(0, 1, 2)) -> PiecewisePolynomial:
    """The piecewise polynomial of ``degrees`` on ``knots`` meeting ``conditions`` — (piece, time,
    derivative order, value) — and continuous in the ``blend_orders`` derivatives at the inner knots.
    The conditions and blends must determine every coefficient (a square, regular system)."""
    knots = np.asarray(knots, dtype=float)
    if np.any(np.diff(knots) <= 0):
        raise ValueError(f"knots must increase, got {knots}")
    sizes = [d + 1 for d in degrees]
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    rows, rhs = [], []

    def row(piece, t, order):
        r = np.zeros(offsets[-1])
        s = t - knots[piece]
        for j in range(order, sizes[piece]):
            r[offsets[piece] + j] = factorial(j) / factorial(j - order) * s ** (j - order)
        return r

    for piece, t, order, value in conditions:
        rows.append(row(piece, t, order))
        rhs.append(value)
    for piece in range(len(degrees) - 1):
        for order in blend_orders:
            rows.append(row(piece, knots[piece + 1], order) - row(piece + 1, knots[piece + 1], order))
            rhs.append(0.0)
    A = np.array(rows)
    if A.shape[0] != A.shape[1] or np.linalg.matrix_rank(A) < A.shape[1]:
        raise ValueError(f"{A.shape[0]} conditions for {A.shape[1]} coefficients (rank {np.linalg.matrix_rank(A)}):"
                         " the conditions do not determine the polynomial")
    beta = np.linalg.solve(A, np.array(rhs, dtype=float))
    return PiecewisePolynomial(knots, tuple(beta[offsets[i]:offsets[i + 1]] for i in range(len(degrees))))


def _check_foot(S, x_obs, y_obs, Td, Tm, Ts):
    for name, value in (("S", S), ("Ts", Ts), ("Td", Td), ("Tm", Tm), ("y_obs", y_obs)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    if not Tm < Ts:
        raise ValueError(f"Tm must lie inside the single support (0, Ts = {Ts}), got {Tm!r}")
    if not (np.isfinite(x_obs) and -S < x_obs < S):
        raise ValueError(f"x_obs must lie between -S and S ({-S}, {S}), got {x_obs!r}")


def swing_ankle_case_1(S: float, x_obs: float, y_obs: float, Td: float, Tm: float, Ts: float):
    """(x(t), y(t)) of the swing ankle, case 1: 4-4 piecewise polynomials (eqs 1-22 to 1-24). S [m] the
    step length (the ankle goes from -S to S about the stance foot), (x_obs, y_obs) [m] the via-point
    crossed at t2 = Td + Tm [s]; the swing ends at t3 = Td + Ts [s]."""
    _check_foot(S, x_obs, y_obs, Td, Tm, Ts)
    t1, t2, t3 = 0.0, Td + Tm, Td + Ts
    knots = [t1, t2, t3]

    def fit(start, via, end):
        return fit_piecewise(knots, (4, 4), [(0, t1, 0, start), (0, t1, 1, 0.0), (0, t1, 2, 0.0), (0, t2, 0, via),
                                             (1, t3, 0, end), (1, t3, 1, 0.0), (1, t3, 2, 0.0)],
                             blend_orders=(0, 1, 2))
    return fit(-S, x_obs, S), fit(0.0, y_obs, 0.0)


def swing_ankle_case_2(S: float, x_obs: float, y_obs: float, Td: float, Tm: float, Ts: float):
    """(x(t), y(t)) of the swing ankle, case 2 (landing with impact): x a cubic from (-S, 0, 0) to S
    (the via-point released, Remark 1-6, eq 1-27), y 3-3 piecewise through y_obs (eq 1-28)."""
    _check_foot(S, x_obs, y_obs, Td, Tm, Ts)
    t1, t2, t3 = 0.0, Td + Tm, Td + Ts
    x = fit_piecewise([t1, t3], (3,), [(0, t1, 0, -S), (0, t1, 1, 0.0), (0, t1, 2, 0.0), (0, t3, 0, S)])
    y = fit_piecewise([t1, t2, t3], (3, 3), [(0, t1, 0, 0.0), (0, t1, 1, 0.0), (0, t1, 2, 0.0), (0, t2, 0, y_obs),
                                             (1, t3, 0, 0.0)], blend_orders=(0, 1, 2))
    return x, y


REAR, SWING, FRONT = 0, 1, 2
"""Phases of the rotating-foot cycle: rear foot turning about its toe, swing, front foot turning about its heel."""


def _check_positive(**values):
    for name, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")


def phase_times(Td: float, Ts: float, pattern: int = 2) -> tuple:
    """(t1, t2, t4, t5) [s] of the swing foot's cycle (section 1.2.2), t1 = 0, t4 - t2 = Ts [s].

    Pattern 2: the feet turn simultaneously through the whole double support, t2 - t1 = t5 - t4 = Td.
    Pattern 3: consecutively, t2 - t1 = t5 - t4 = Td / 2 — in each double support the front (new
    stance) foot first turns flat about its heel while the rear foot stays flat, then the rear foot
    turns about its toe; so this foot is flat for Td / 2 before t1 and after t5. (The text names both
    patterns "3"; the first sequence is pattern 2's.)"""
    _check_positive(Td=Td, Ts=Ts)
    if pattern not in (2, 3):
        raise ValueError(f"pattern must be 2 or 3, got {pattern!r}")
    turn = Td if pattern == 2 else Td / 2.0
    return 0.0, turn, turn + Ts, 2.0 * turn + Ts


def _check_times(times):
    times = tuple(float(t) for t in times)
    if len(times) != 4 or not all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise ValueError(f"times must be four increasing numbers (t1, t2, t4, t5), got {times!r}")
    return times


def _check_angles(q_p, q_h):
    if not (np.isfinite(q_p) and np.pi / 2 < q_p <= np.pi):
        raise ValueError(f"q_p must lie in (pi/2, pi] (toe-off, heel up; q7 = pi is flat), got {q_p!r}")
    if not (np.isfinite(q_h) and np.pi <= q_h < 1.5 * np.pi):
        raise ValueError(f"q_h must lie in [pi, 3 pi/2) (heel strike, toe up; q7 = pi is flat), got {q_h!r}")


def _rest(piece, t, value):
    """Value at t with zero velocity and acceleration."""
    return [(piece, t, 0, value), (piece, t, 1, 0.0), (piece, t, 2, 0.0)]


def foot_angle_case_3(times, q_p: float, q_h: float, q_bar: float | None = None,
                      t4p: float | None = None) -> PiecewisePolynomial:
    """q7(t) [rad] of case 3 on knots (t1, t2, t4, t4', t5) [s], ``times`` = (t1, t2, t4, t5) [s].

    [t1, t4]: 4-4 from pi (at rest) through the toe-off angle q_p at t2 to the heel-strike angle q_h at
    t4, at rest (eqs 1-38, 1-39). [t4, t5]: 4-4 from q_h (at rest) through q_bar at t4' to pi at rest
    (eqs 1-40, 1-41); by default t4' = (t4 + t5) / 2 and q_bar = (q_h + pi) / 2 (Remark 1-7). Blends
    C2 at t2 and t4'; C2 at t4 too, where both sides are at rest."""
    t1, t2, t4, t5 = _check_times(times)
    _check_angles(q_p, q_h)
    t4p = 0.5 * (t4 + t5) if t4p is None else t4p
    q_bar = 0.5 * (q_h + np.pi) if q_bar is None else q_bar
    if not (np.isfinite(t4p) and t4 < t4p < t5):
        raise ValueError(f"t4p must lie inside (t4, t5) = ({t4}, {t5}), got {t4p!r}")
    if not (np.isfinite(q_bar) and np.pi / 2 < q_bar < 1.5 * np.pi):
        raise ValueError(f"q_bar must lie in (pi/2, 3 pi/2), got {q_bar!r}")
    lift = fit_piecewise([t1, t2, t4], (4, 4), _rest(0, t1, np.pi) + [(0, t2, 0, q_p)] + _rest(1, t4, q_h))
    land = fit_piecewise([t4, t4p, t5], (4, 4), _rest(0, t4, q_h) + [(0, t4p, 0, q_bar)] + _rest(1, t5, np.pi))
    return PiecewisePolynomial(np.array([t1, t2, t4, t4p, t5]), lift.coefficients + land.coefficients)


def foot_angle_case_4(times, q_p: float, q_h: float) -> PiecewisePolynomial:
    """q7(t) [rad] of case 4: one 4-3-4 piecewise polynomial on ``times`` = (t1, t2, t4, t5) [s] from pi
    at rest through q_p at t2 and q_h at t4 to pi at rest, C2 at t2 and t4 (eqs 1-42, 1-43): 14
    conditions; the heel strikes with the angle's velocity free (an impact)."""
    t1, t2, t4, t5 = _check_times(times)
    _check_angles(q_p, q_h)
    return fit_piecewise([t1, t2, t4, t5], (4, 3, 4),
                         _rest(0, t1, np.pi) + [(0, t2, 0, q_p), (1, t4, 0, q_h)] + _rest(2, t5, np.pi))


def _direction(q):
    """Unit vector toe -> heel, (..., 2)."""
    return np.stack([np.cos(q), np.sin(q)], axis=-1)


def _arc(pivot_x, radius, q, derivative):
    """The point (pivot_x, 0) + radius u(q) [m] or its ``derivative``-th time derivative, q = (q7, q7', q7'')."""
    u, n = _direction(q[0]), np.stack([-np.sin(q[0]), np.cos(q[0])], axis=-1)  # n = du/dq7
    if derivative == 0:
        return np.array([pivot_x, 0.0]) + radius * u
    if derivative == 1:
        return radius * n * np.asarray(q[1])[..., None]
    return radius * (n * np.asarray(q[2])[..., None] - u * np.asarray(q[1])[..., None] ** 2)


@dataclass(frozen=True)
class RotatingFootTrajectory:
    """The swing foot of cases 3 and 4 over its cycle [t1, t5] (sagittal plane, x forward, y up).

    Attributes: case (3 or 4); times (t1, t2, t3, t4, t5) [s] (t3 = t2 + Tm, the via time); l7a, l7b
    [m]; toe_pivot, heel_pivot [m], the x of the rear toe on the ground during [t1, t2] and of the
    front heel during [t4, t5]; q7 the foot angle [rad]; x_swing, y_swing the ankle's 4-4 splines on
    [t2, t4] [m]. Methods take times t [s] (any shape) in [t1, t5]."""

    case: int
    times: tuple
    l7a: float
    l7b: float
    toe_pivot: float
    heel_pivot: float
    q7: PiecewisePolynomial
    x_swing: PiecewisePolynomial
    y_swing: PiecewisePolynomial

    def _t(self, t):
        t = np.asarray(t, dtype=float)
        t1, t5 = self.times[0], self.times[-1]
        if t.size and not (np.all(np.isfinite(t)) and t.min() >= t1 - 1e-12 and t.max() <= t5 + 1e-12):
            raise ValueError(f"t must lie in [t1, t5] = [{t1}, {t5}], got values in [{t.min()}, {t.max()}]")
        return t

    def phase(self, t) -> np.ndarray:
        """REAR on [t1, t2), SWING on [t2, t4), FRONT on [t4, t5]."""
        t = self._t(t)
        return np.where(t < self.times[1], REAR, np.where(t < self.times[3], SWING, FRONT))

    def angle(self, t, derivative: int = 0) -> np.ndarray:
        """q7 [rad] (or its derivative [rad/s^k]) at t."""
        return self.q7(self._t(t), derivative)

    def ankle(self, t, derivative: int = 0) -> np.ndarray:
        """(..., 2) ankle position (x, y) [m], velocity [m/s] or acceleration [m/s^2] (derivative 0, 1, 2)."""
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        t = self._t(t)
        q = [self.q7(t, k) for k in range(3)]
        rear = _arc(self.toe_pivot, self.l7a, q, derivative)  # eqs 1-29, 1-30
        front = _arc(self.heel_pivot, -self.l7b, q, derivative)  # eqs 1-34 to 1-37
        swing = np.stack([self.x_swing(t, derivative), self.y_swing(t, derivative)], axis=-1)  # eq 1-33
        phase = self.phase(t)[..., None]
        return np.where(phase == REAR, rear, np.where(phase == SWING, swing, front))

    def toe(self, t) -> np.ndarray:
        """(..., 2) toe position [m]."""
        return self.ankle(t) - self.l7a * _direction(self.angle(t))

    def heel(self, t) -> np.ndarray:
        """(..., 2) heel position [m]."""
        return self.ankle(t) + self.l7b * _direction(self.angle(t))


def foot_trajectory(case: int, S: float, x_obs: float, y_obs: float, Td: float, Tm: float, Ts: float,
                    l7a: float, l7b: float, q_p: float, q_h: float, pattern: int = 2,
                    q_bar: float | None = None, t4p: float | None = None) -> RotatingFootTrajectory:
    """The swing foot of case 3 (heel strike at rest) or 4 (with impact), section 1.1.2.3-1.1.2.4.

    S [m]: the flat ankle goes from (-S, 0) at t1 to (S, 0) at t5; (x_obs, y_obs) [m] the ankle's
    via-point at t3 = t2 + Tm [s], 0 < Tm < Ts; Td, Ts [s] the double- and single-support durations
    with the times of ``pattern`` 2 or 3 (:func:`phase_times`); l7a, l7b [m] ankle to toe and to heel;
    q_p, q_h [rad] the foot angle at toe-off (t2) and heel strike (t4); q_bar, t4p case 3's
    intermediate point of the landing (:func:`foot_angle_case_3`). The ankle on [t2, t4] is 4-4 in x
    and y with position, velocity and acceleration of the arcs at t2 and t4 (eqs 1-31 to 1-33)."""
    if case not in (3, 4):
        raise ValueError(f"case must be 3 or 4, got {case!r}")
    _check_foot(S, x_obs, y_obs, Td, Tm, Ts)
    _check_positive(l7a=l7a, l7b=l7b)
    if not 2.0 * S > l7a + l7b:
        raise ValueError(f"S must exceed half the foot length (l7a + l7b) / 2 = {(l7a + l7b) / 2}, got {S!r}")
    if case == 4 and (q_bar is not None or t4p is not None):
        raise ValueError(f"q_bar and t4p belong to case 3, got q_bar={q_bar!r}, t4p={t4p!r} for case 4")
    t1, t2, t4, t5 = phase_times(Td, Ts, pattern)
    t3 = t2 + Tm
    q7 = (foot_angle_case_3((t1, t2, t4, t5), q_p, q_h, q_bar, t4p) if case == 3
          else foot_angle_case_4((t1, t2, t4, t5), q_p, q_h))
    toe_pivot, heel_pivot = -S + l7a, S - l7b
    start = [_arc(toe_pivot, l7a, [q7(np.array(t2), k) for k in range(3)], k) for k in range(3)]  # eq 1-31
    end = [_arc(heel_pivot, -l7b, [q7(np.array(t4), k) for k in range(3)], k) for k in range(3)]

    def fit(axis, via):
        return fit_piecewise([t2, t3, t4], (4, 4), [(0, t2, k, start[k][axis]) for k in range(3)] + [(0, t3, 0, via)]
                             + [(1, t4, k, end[k][axis]) for k in range(3)])
    return RotatingFootTrajectory(case, (t1, t2, t3, t4, t5), float(l7a), float(l7b), toe_pivot, heel_pivot, q7,
                                  fit(0, x_obs), fit(1, y_obs))
