"""Centre-of-gravity (hip) motion over a full walking cycle, single + double support
(Al-Shuka, Corves, Vanderborght & Zhu 2019, section 1.1.1).

Sagittal plane, x forward. One step is a single-support phase (SSP, duration T_s) on the stance foot
at x_k = k S, then a double-support phase (DSP, duration T_d) with the feet at x_k and x_k + S:

* SSP: the linear inverted pendulum with the ZMP fixed at the stance foot (eqs 1-2 to 1-4),
  c - x_k = C1 exp(w_s t) + C2 exp(-w_s t), from -S_s to +S_s, w_s = sqrt(g / H);
* DSP, method 1 (Kudoh & Komura): ZMP p = c / a_d about the mid-point of the feet (eq 1-6), hence
  c = C_d1 cos(w_d t) + C_d2 sin(w_d t) with w_d = sqrt(g (1/a_d - 1) / H) (eqs 1-5 to 1-8), from -S_d
  to +S_d, with a_d from the acceleration continuity S_s + S_d = S_d / a_d (eq 1-9);
* DSP, method 2 (Shibuya et al.): the linear pendulum of length H_d = (1 - rho) H / rho (eqs 1-10 to
  1-15), S_d = (1 - rho) S / 2 (eq 1-11), a_d = 1 - rho (eq 1-13);
* DSP, method 3 (Vanderborght): the DSP acceleration is the SSP's with the opposite sign (eq 1-19).

Our reading, where the text leaves a choice (stated here and in the tests):

* S_s = rho S / 2 and S_d = (1 - rho) S / 2, so that S_s + S_d = S / 2 (Fig. 1-4): methods 1 and 2
  then describe the same motion and give the same trajectory (the paper's finding, section 1.3.1);
* T_d is not free: the DSP must carry the CoG from -S_d to +S_d with the SSP's end velocity at both
  ends, which is eq 1-16; for the symmetric gait it has the closed form
  tan(w_d T_d / 2) = sqrt((1 - rho) / rho) tanh(w_s T_s / 2) (:func:`double_support_duration`);
* method 3 literally (eq 1-19, a_d(t) = -c_s''(t)) is continuous in acceleration at the end of the DSP
  only if T_d = T_s. We stretch the SSP's acceleration profile over the DSP, a_d(t) = -c_s''(t T_s /
  T_d) — eq 1-19 itself when T_d = T_s —, which is C2 at both switches and keeps the velocity; T_d is
  then the root of the position condition (the issue's "T_d adjusted so the position is continuous").
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..validation import check_array

G = 9.81
"""[m/s^2]"""


def _check_parameters(H, S, rho, Ts):
    for name, value in (("H", H), ("S", S), ("Ts", Ts)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    if not (np.isfinite(rho) and 0.0 < rho < 1.0):
        raise ValueError(f"rho must lie in (0, 1), got {rho!r}")


def double_support_duration(H: float, rho: float, Ts: float, g: float = G) -> float:
    """T_d [s] of eq 1-16 for the symmetric gait of method 2: tan(w_d T_d / 2) = sqrt((1 - rho) / rho)
    tanh(w_s T_s / 2), with w_s = sqrt(g / H), w_d = w_s sqrt(rho / (1 - rho)). (The step length cancels.)"""
    _check_parameters(H, 1.0, rho, Ts)
    ws = math.sqrt(g / H)
    wd = ws * math.sqrt(rho / (1.0 - rho))
    return 2.0 / wd * math.atan(math.sqrt((1.0 - rho) / rho) * math.tanh(ws * Ts / 2.0))


def eq_1_16(wd: float, c0: float, cT: float, v0: float, vT: float) -> float:
    """Eq 1-16 as printed: T_d = acos((w_d c(0) c(T_d) + c'(0) c'(T_d) / w_d) / (w_d c(0)^2 + c'(0)^2 / w_d)) / w_d."""
    return math.acos((wd * c0 * cT + v0 * vT / wd) / (wd * c0 ** 2 + v0 ** 2 / wd)) / wd


def rho_for_double_support(H: float, Ts: float, Td: float, g: float = G) -> float:
    """The rho of method 2 whose eq 1-16 gives the double-support duration Td [s]."""
    for name, value in (("H", H), ("Ts", Ts), ("Td", Td)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    f = lambda rho: double_support_duration(H, rho, Ts, g) - Td  # noqa: E731
    lo, hi = 1e-9, 1.0 - 1e-9
    if f(lo) * f(hi) > 0:
        raise ValueError(f"no rho in (0, 1) gives Td = {Td} s with H = {H} m, Ts = {Ts} s "
                         f"(reachable: {f(hi) + Td:.4g} to {f(lo) + Td:.4g} s)")
    return brentq(f, lo, hi, xtol=1e-14)


def friction_satisfied(rho: float, S: float, H: float, mu: float) -> bool:
    """Eq 1-18: 0 <= rho S / (2 H) <= mu (the virtual pendulum's angle against the friction cone, eq 1-17)."""
    return 0.0 <= rho * S / (2.0 * H) <= mu


@dataclass(frozen=True)
class CogTrajectory:
    """The CoG motion of one method over the cycle; evaluate with :meth:`sample`.

    Attributes: H [m] (CoG height), S [m] (step length), rho, Ts, Td [s], method (1, 2 or 3).
    """

    H: float
    S: float
    rho: float
    Ts: float
    Td: float
    method: int
    g: float = G

    # ------------------------------------------------------------------ derived quantities
    @property
    def step_duration(self) -> float:
        """T_s + T_d [s]."""
        return self.Ts + self.Td

    @property
    def Ss(self) -> float:
        """Half the CoG travel in single support [m]."""
        return self.rho * self.S / 2.0

    @property
    def Sd(self) -> float:
        """Half the CoG travel in double support [m] (eq 1-11)."""
        return (1.0 - self.rho) * self.S / 2.0

    @property
    def ws(self) -> float:
        return math.sqrt(self.g / self.H)  # eq 1-4

    @property
    def wd(self) -> float:
        """DSP frequency: method 1 from a_d (eqs 1-8, 1-9), method 2 from H_d (eqs 1-10, 1-15)."""
        if self.method == 1:
            a_d = self.Sd / (self.Ss + self.Sd)  # eq 1-9
            return math.sqrt(self.g * (1.0 / a_d - 1.0) / self.H)  # eq 1-8
        H_d = (1.0 - self.rho) * self.H / self.rho  # eq 1-15
        return math.sqrt(self.g / H_d)  # eq 1-10

    @property
    def speed(self) -> float:
        """Mean forward speed S / (T_s + T_d) [m/s]."""
        return self.S / self.step_duration

    def _ssp_constants(self):
        """C1, C2 of eq 1-3 for c_s(0) = -S_s, c_s(T_s) = +S_s."""
        ws, Ts, Ss = self.ws, self.Ts, self.Ss
        e = math.exp(ws * Ts)
        # C1 + C2 = -Ss ; C1 e + C2 / e = Ss
        C1 = (Ss + Ss / e) / (e - 1.0 / e)
        C2 = -Ss - C1
        return C1, C2

    def ssp(self, t):
        """(c - x_k, c', c'') in single support at t in [0, T_s] [m, m/s, m/s^2]."""
        C1, C2 = self._ssp_constants()
        ws = self.ws
        a, b = C1 * np.exp(ws * t), C2 * np.exp(-ws * t)
        return a + b, ws * (a - b), ws ** 2 * (a + b)

    def dsp(self, t):
        """(c - x_k - S/2, c', c'') in double support at t in [0, T_d], about the mid-point of the feet."""
        _, v0, _ = self.ssp(self.Ts)
        if self.method in (1, 2):
            wd = self.wd
            C1, C2 = -self.Sd, v0 / wd  # eq 1-7 with c(0) = -S_d, c'(0) = v0
            c = C1 * np.cos(wd * t) + C2 * np.sin(wd * t)
            return c, wd * (-C1 * np.sin(wd * t) + C2 * np.cos(wd * t)), -wd ** 2 * c
        # method 3: a_d(t) = -c_s''(t Ts / Td), integrated twice (eqs 1-19 to 1-21, time-stretched)
        k = self.Ts / self.Td
        cs, vs, acs = self.ssp(t * k)
        cs0, vs0, _ = self.ssp(0.0)
        acc = -acs
        vel = v0 - (vs - vs0) / k
        pos = -self.Sd + v0 * t - ((cs - cs0) / k - vs0 * t) / k
        return pos, vel, acc

    # ------------------------------------------------------------------ the whole walk
    def sample(self, t):
        """World CoG x, x', x'' [m, m/s, m/s^2] at times t (...) [s] from the start of the first SSP
        (its stance foot at x = 0); every step is SSP then DSP."""
        t = check_array(t, "t")
        T = self.step_duration
        k = np.floor(t / T)
        t_step = t - k * T
        in_ssp = t_step < self.Ts
        cs = self.ssp(np.minimum(t_step, self.Ts))
        cd = self.dsp(np.clip(t_step - self.Ts, 0.0, self.Td))
        base = k * self.S
        x = np.where(in_ssp, base + cs[0], base + self.S / 2.0 + cd[0])
        v = np.where(in_ssp, cs[1], cd[1])
        a = np.where(in_ssp, cs[2], cd[2])
        return x, v, a

    def zmp(self, t):
        """The pendulum ZMP p = x - (H / g) x'' (eq 1-2 / 1-5) [m]."""
        x, _, a = self.sample(t)
        return x - self.H / self.g * a


def cog_trajectory(H: float, S: float, rho: float, Ts: float, method: int = 2, g: float = G,
                   leg_length: float | None = None) -> CogTrajectory:
    """The CoG motion of ``method`` (1, 2, 3) for CoG height H [m], step length S [m], rho in (0, 1) and
    single-support time Ts [s]; T_d from eq 1-16 (methods 1, 2) or from the position condition
    (method 3). ``leg_length`` [m]: H above it is an error."""
    _check_parameters(H, S, rho, Ts)
    if method not in (1, 2, 3):
        raise ValueError(f"method must be 1, 2 or 3, got {method!r}")
    if leg_length is not None and H >= leg_length:
        raise ValueError(f"H = {H} m is at or above the leg length {leg_length:.6g} m")
    if method in (1, 2):
        return CogTrajectory(H, S, rho, Ts, double_support_duration(H, rho, Ts, g), method, g)
    probe = CogTrajectory(H, S, rho, Ts, 1.0, 3, g)
    _, v0, _ = probe.ssp(Ts)
    Ss, Sd = probe.Ss, probe.Sd
    # v0 Td (1 + Td / Ts) - 2 Ss (Td / Ts)^2 = 2 Sd   (the DSP moves the CoG by 2 S_d)
    a2, a1, a0 = v0 / Ts - 2.0 * Ss / Ts ** 2, v0, -2.0 * Sd
    roots = np.roots([a2, a1, a0]) if abs(a2) > 1e-15 else np.array([-a0 / a1])
    roots = [r.real for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and r.real > 0]
    if not roots:
        raise ValueError(f"method 3 has no double-support time for H = {H} m, S = {S} m, rho = {rho}, Ts = {Ts} s")
    return CogTrajectory(H, S, rho, Ts, float(min(roots)), 3, g)
