"""The cubic hip and swing-foot trajectories of Cuevas, Zaldívar & Rojas (2004), section 3.2, eqs 15-24.

Every function here works in the paper's own step time s = t - kT: s = 0 is the lift-off of the swing
foot (the start of the single support), s = T_s its landing, and the step ends at s = T = T_s + T_d
after the double support. Positions are in the stance ground frame of the single support (origin: the
stance ankle projected on the ground, x forward, z up); :mod:`.planner` maps them onto the half step.

The paper's printed equations carry three misprints, corrected here (each is checked by the tests
against the conditions the equations are meant to meet, eqs 15-16, 19, 21-22):

* eq 20, second segment: the t^2 coefficient is printed (3 (x_he - x_h1) - 2 v_xh1 (T_p - T_1)) /
  (T_p - T_1)^2; the cubic only reaches x_he at T_p with the term - v_xhe (T_p - T_1) in the numerator
  (as eq 18 has - v_zhe T_s), so it is added;
* eq 20, second segment: "v_x2" in the t^3 coefficient is v_xhe (the end velocity of eq 19);
* eq 24, first segment: the t^3 term's denominator is printed T_m^2; it must be T_m^3 (else z_f(T_m)
  is not z_fm and the velocity at T_m is not zero).

Beyond the paper: the double-support motion of the hip (the paper plans the single support only, eqs
18 and 20) is the quintic :func:`hermite_quintic` joining the state at the end of eq 18 / eq 20 to the
state at the start of the next step's eq 18 / eq 20 (position, velocity and acceleration), so the walk is
cyclic and C2 at both phase switches.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Piecewise:
    """A piecewise polynomial of s: on [knots[i], knots[i+1]] the polynomial with ascending
    ``coefficients[i]`` in the local time s - knots[i]. Outside [knots[0], knots[-1]] the end pieces
    are extended. ``__call__(s, order)`` gives the value (order 0) or a derivative (1, 2)."""

    knots: tuple
    coefficients: tuple

    def piece(self, s):
        s = np.asarray(s, dtype=float)
        inner = np.asarray(self.knots[1:-1], dtype=float)
        # s on a knot belongs to the piece that ends there (eqs 18-24 are written for kT < t <= kT + T)
        return np.searchsorted(inner, s, side="left")

    def at(self, i: int, s, order: int = 0):
        """Piece i (evaluated anywhere, not only on its interval) at s."""
        c = np.polynomial.polynomial.polyder(np.asarray(self.coefficients[i], dtype=float), order) \
            if order else np.asarray(self.coefficients[i], dtype=float)
        return np.polynomial.polynomial.polyval(np.asarray(s, dtype=float) - self.knots[i], c)

    def __call__(self, s, order: int = 0):
        s = np.asarray(s, dtype=float)
        idx = self.piece(s)
        out = np.zeros(s.shape)
        for i in range(len(self.coefficients)):
            mask = idx == i
            if np.any(mask):
                out[mask] = self.at(i, s[mask], order)
        return out


def hip_height(z_hs: float, z_he: float, v_zhs: float, v_zhe: float, Ts: float) -> tuple:
    """Eq 18: the cubic z_h(s) = z_hs + v_zhs s + a_2 s^2 + a_3 s^3 over the single support (0, T_s]
    meeting eq 15 (z_hs at 0, z_he at T_s) and eq 16 (v_zhs at 0, v_zhe at T_s). Returns its ascending
    coefficients (a_0, a_1, a_2, a_3)."""
    a2 = (3 * (z_he - z_hs) - 2 * v_zhs * Ts - v_zhe * Ts) / Ts ** 2  # eq 18
    a3 = (2 * (z_hs - z_he) + (v_zhs + v_zhe) * Ts) / Ts ** 3  # eq 18
    return (z_hs, v_zhs, a2, a3)


def hip_forward(x_hs: float, x_h1: float, x_he: float, v_xhs: float, v_xhe: float, a0: float, T1: float,
                Tp: float) -> tuple:
    """Eq 20: the two cubics of x_h(s), on (0, T_1] and (T_1, T_p], meeting the seven conditions of eq
    19 (x_hs, v_xhs and a_0 at 0; x_h1 at T_1 with the velocity continuous there; x_he, v_xhe at T_p).

    The first cubic is fixed by its four conditions at 0 and T_1, so the velocity at T_1, v_xh1, is an
    output (the velocity condition of eq 19 makes it the second cubic's start velocity), not a free
    parameter. Returns (first coefficients, second coefficients, v_xh1), ascending coefficients in the
    local times s and s - T_1.
    """
    c3 = (x_h1 - x_hs - v_xhs * T1 - 0.5 * a0 * T1 ** 2) / T1 ** 3  # eq 20, first segment
    first = (x_hs, v_xhs, 0.5 * a0, c3)
    v_xh1 = v_xhs + a0 * T1 + 3 * c3 * T1 ** 2  # eq 19: the velocity at T_1, continuous
    D = Tp - T1
    b2 = (3 * (x_he - x_h1) - 2 * v_xh1 * D - v_xhe * D) / D ** 2  # eq 20 (with - v_xhe D, see module doc)
    b3 = (2 * (x_h1 - x_he) + (v_xh1 + v_xhe) * D) / D ** 3  # eq 20 (v_x2 read as v_xhe)
    return first, (x_h1, v_xh1, b2, b3), v_xh1


def smooth_via(x_hs: float, x_he: float, v_xhs: float, v_xhe: float, a0: float, T1: float, Tp: float) -> float:
    """The x_h1 [m] for which eq 20's acceleration is continuous at T_1 too (beyond eq 19, which asks for
    the velocity only): both one-sided accelerations are affine in x_h1, so the one root is exact."""
    def jump(x_h1):
        first, second, _ = hip_forward(x_hs, x_h1, x_he, v_xhs, v_xhe, a0, T1, Tp)
        return (2 * first[2] + 6 * first[3] * T1) - 2 * second[2]

    j0, j1 = jump(0.0), jump(1.0)
    if j1 == j0:
        raise ValueError(f"the acceleration jump at T1 = {T1} s does not depend on x_h1: no smooth via point")
    return -j0 / (j1 - j0)


def swing_forward(x_fs: float, x_fe: float, Ts: float) -> tuple:
    """Eq 23: x_f(s) = x_fs + 3 (x_fe - x_fs) s^2 / T_s^2 - 2 (x_fe - x_fs) s^3 / T_s^3, meeting eq 21
    (x_fs, zero velocity at 0; x_fe, zero velocity at T_s). Ascending coefficients."""
    d = x_fe - x_fs
    return (x_fs, 0.0, 3 * d / Ts ** 2, -2 * d / Ts ** 3)


def swing_height(z_fs: float, z_fm: float, z_fe: float, Tm: float, Ts: float) -> tuple:
    """Eq 24: z_f(s) in two cubics, (0, T_m] from z_fs to z_fm and (T_m, T_s] from z_fm to z_fe, each with
    zero velocity at both ends (eq 22 at 0 and T_s; the top of the arc at T_m). The first segment's
    t^3 denominator is T_m^3 (printed T_m^2). Returns the two ascending coefficient tuples."""
    d1, d2, D = z_fm - z_fs, z_fe - z_fm, Ts - Tm
    first = (z_fs, 0.0, 3 * d1 / Tm ** 2, -2 * d1 / Tm ** 3)  # eq 24 (T_m^3, see module doc)
    second = (z_fm, 0.0, 3 * d2 / D ** 2, -2 * d2 / D ** 3)  # eq 24
    return first, second


def hermite_quintic(p0: float, v0: float, a0: float, p1: float, v1: float, a1: float, D: float) -> tuple:
    """The quintic on [0, D] with position, velocity and acceleration (p0, v0, a0) at 0 and (p1, v1, a1)
    at D (beyond the paper: the double-support closure). Ascending coefficients."""
    h = p1 - p0 - v0 * D - 0.5 * a0 * D ** 2
    hv = v1 - v0 - a0 * D
    ha = a1 - a0
    c3 = (10 * h - 4 * hv * D + 0.5 * ha * D ** 2) / D ** 3
    c4 = (-15 * h + 7 * hv * D - ha * D ** 2) / D ** 4
    c5 = (6 * h - 3 * hv * D + 0.5 * ha * D ** 2) / D ** 5
    return (p0, v0, 0.5 * a0, c3, c4, c5)


def _state(coefficients, s):
    c = np.asarray(coefficients, dtype=float)
    P = np.polynomial.polynomial
    return tuple(float(P.polyval(s, P.polyder(c, k) if k else c)) for k in range(3))


def step_hip_height(z_hs, z_he, v_zhs, v_zhe, Ts, Td) -> Piecewise:
    """z_h over the whole step, s in [0, T_s + T_d]: eq 18 in the single support, then the quintic of
    the double support back to the start state of eq 18 (z_hs, v_zhs and eq 18's start acceleration).
    C2 everywhere, the step's end state is its start state (a cyclic walk)."""
    ss = hip_height(z_hs, z_he, v_zhs, v_zhe, Ts)
    end = _state(ss, Ts)
    start = _state(ss, 0.0)
    ds = hermite_quintic(*end, *start, Td)
    return Piecewise((0.0, Ts, Ts + Td), (ss, ds))


def step_hip_forward(x_hs, x_h1, x_he, v_xhs, v_xhe, a0, T1, Tp, Ts, Td, S) -> Piecewise:
    """x_h over the whole step, s in [0, T_s + T_d], in the single support's stance frame: eq 20 up to T_p,
    then the quintic that carries the hip to the next step's start state: x_hs + S (the next stance ankle
    is S ahead), v_xhs, a_0. C2 at T_p and at the step switch; C1 at T_1 (eq 19 asks only the velocity
    to be continuous there)."""
    first, second, _ = hip_forward(x_hs, x_h1, x_he, v_xhs, v_xhe, a0, T1, Tp)
    end = _state(second, Tp - T1)
    closure = hermite_quintic(*end, x_hs + S, v_xhs, a0, Ts + Td - Tp)
    return Piecewise((0.0, T1, Tp, Ts + Td), (first, second, closure))


def step_swing_forward(x_fs, x_fe, Ts) -> Piecewise:
    """Eq 23 on (0, T_s]."""
    return Piecewise((0.0, Ts), (swing_forward(x_fs, x_fe, Ts),))


def step_swing_height(z_fs, z_fm, z_fe, Tm, Ts) -> Piecewise:
    """Eq 24 on (0, T_m] and (T_m, T_s]."""
    return Piecewise((0.0, Tm, Ts), swing_height(z_fs, z_fm, z_fe, Tm, Ts))
