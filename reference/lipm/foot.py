"""Swing-ankle trajectories of the flat-foot cases 1 and 2 (Al-Shuka et al. 2019, section 1.1.2):
piecewise polynomials fitted to boundary, via-point and blending conditions.

Case 1 (no impact, eqs 1-22 to 1-24): x and y each a 4-4 piecewise polynomial through the obstacle
via-point (x_obs, y_obs) at t2 = T_d + T_m, from (-S, 0) at t1 = 0 to (S, 0) at t3 = T_d + T_s, with
zero velocity and acceleration at both ends and position, velocity and acceleration continuous at t2
(ten conditions per coordinate).

Case 2 (landing impact, eqs 1-25 to 1-28): zero velocity and acceleration at lift-off only; x one
cubic (the via-point released, Remark 1-6: four conditions), y a 3-3 piecewise polynomial (eight).

Cases 3 and 4 (heel and toe rotation as arcs) and the walking patterns follow with the planner issue.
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
