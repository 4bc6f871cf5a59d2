"""Lateral sway of the hip for the 3D robots: method 2 of Al-Shuka et al. (2019, eqs 1-2 to 1-16) in the
frontal plane.

This goes beyond the papers, which plan the sagittal plane only (Al-Shuka's planar7 and the
sagittal analysis of Cuevas' Dany Walker). A 3D biped whose hip stays midway between its feet has its
ZMP outside the stance sole in single support, so we apply the same pendulum model sideways:

* single support (duration T_s): the linear inverted pendulum with the ZMP fixed at the stance ankle,
  y = Y cosh(w (t - T_s / 2)) (eq 1-3 sideways; y from the stance ankle towards the other foot, w =
  sqrt(g / H)), Y the closest approach at mid single support;
* double support (duration T_d, before the single support): the linear pendulum about the mid-line of
  the feet (eqs 1-7, 1-10), y - W / 2 = d cos(w_d t) - (v0 / w_d) sin(w_d t), which carries the hip from
  the previous stance side to the new one with the single support's end velocity at both ends.

Continuity of position, velocity and acceleration at both switches (the lateral eq 1-16) fixes
u = (w_d / w)^2 as the root in (0, (pi / (w T_d))^2) of tan(w sqrt(u) T_d / 2) = 1 / (sqrt(u) tanh(w T_s / 2)),
and then Y = u W / (2 cosh(w T_s / 2) (1 + u)); the pendulum ZMP y - (H / g) y'' is then at the stance
ankle through single support and moves linearly-in-pendulum-phase from foot to foot in double support.
The swing of the next half step is the mirror image, so the motion is C2 over the whole walk.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .robots.model import GRAVITY as G


@dataclass(frozen=True)
class LateralSway:
    """Hip lateral motion of a half step (double support first, then single support).

    Attributes: H [m] pendulum height, W [m] lateral distance between the ankles, Ts, Td [s], u (w_d/w)^2,
    Y [m] the closest approach to the stance ankle.
    """

    H: float
    W: float
    Ts: float
    Td: float
    u: float
    Y: float
    g: float = G

    @property
    def w(self) -> float:
        return math.sqrt(self.g / self.H)

    def sample(self, t_step):
        """y, y', y'' [m, m/s, m/s^2] from the stance ankle towards the other foot at half-step times t_step."""
        t_step = np.asarray(t_step, dtype=float)
        w, Ts, Td = self.w, self.Ts, self.Td
        c, s = math.cosh(w * Ts / 2), math.sinh(w * Ts / 2)
        wd = w * math.sqrt(self.u)
        d = self.W / 2 - self.Y * c
        v0 = self.Y * w * s
        t = np.clip(t_step, 0.0, Td)
        yd = self.W / 2 + d * np.cos(wd * t) - v0 / wd * np.sin(wd * t)
        vd = -d * wd * np.sin(wd * t) - v0 * np.cos(wd * t)
        ad = -wd ** 2 * (yd - self.W / 2)
        ts = np.clip(t_step - Td, 0.0, Ts) - Ts / 2
        ys = self.Y * np.cosh(w * ts)
        vs = self.Y * w * np.sinh(w * ts)
        as_ = w ** 2 * ys
        dsp = t_step < Td
        return np.where(dsp, yd, ys), np.where(dsp, vd, vs), np.where(dsp, ad, as_)

    def zmp(self, t_step):
        """The pendulum ZMP y - (H / g) y'' [m] (eq 1-2 sideways)."""
        y, _, a = self.sample(t_step)
        return y - self.H / self.g * a


def lateral_sway(H: float, W: float, Ts: float, Td: float, g: float = G) -> LateralSway:
    """The C2 lateral sway for pendulum height H [m], ankle spacing W [m], single and double support
    durations Ts, Td [s] (a finite double support is needed: an instantaneous one cannot be C1)."""
    for name, value in (("H", H), ("W", W), ("Ts", Ts), ("Td", Td)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}"
                             + (" (the lateral sway needs a finite double support)" if name == "Td" else ""))
    w = math.sqrt(g / H)
    th = math.tanh(w * Ts / 2)
    f = lambda su: math.tan(w * su * Td / 2) - 1.0 / (su * th)  # noqa: E731 - su = sqrt(u)
    hi = math.pi / (w * Td) * (1 - 1e-12)
    su = brentq(f, 1e-12, hi, xtol=1e-15)
    u = su * su
    Y = u * W / (2 * math.cosh(w * Ts / 2) * (1 + u))
    return LateralSway(H, W, Ts, Td, u, Y, g)
