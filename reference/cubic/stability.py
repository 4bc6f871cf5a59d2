"""The ZMP criterion of Cuevas et al. (2004), section 3.2 (eqs 8-14), and the period search of item 3.

* :func:`zmp_criterion` — eq 11: in the single support the ZMP of the planned joint motion (the
  multibody ZMP of eqs 8-9, :meth:`reference.task_space.TaskSpaceGait.total_zmp`) must lie in (-x_a, x_b),
  the stance sole's extent behind and ahead of the ankle (the origin P of fig 8). In the double support
  both soles carry the robot, so the interval there is the span of the two feet, (-S - x_a, x_b).
* :func:`ankle_torque_bounds` — eqs 13-14, the largest ankle torques the inverted-pendulum model of
  fig 9 allows with the ZMP at the heel (x_a) or the toe (x_b); :func:`ankle_torque_eq_12` is eq 12
  itself solved for the torque (with the centripetal term); :func:`ankle_torque_check` sets a gait's
  planned stance-ankle torque against the bounds.
* :func:`period_search` — section 3.2 item 3: plan the trajectories for a range of walking periods and
  keep the one whose ZMP satisfies eq 11.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InfeasibleGaitError
from ..kinematics import forward_kinematics
from ..robots.model import GRAVITY
from ..task_space import leg_geometry, pitch_joint
from ..validation import resolve_robot
from .planner import CubicGait, CubicSettings, default_settings, scaled_in_time


def _ankle_in_R0(robot) -> np.ndarray:
    """The stance ankle's ground projection (the origin of G) in R0."""
    p = forward_kinematics(robot, np.zeros(robot.n_joints))[1, :3, 3].copy()
    p[0] = 0.0
    return p


def support_interval(robot) -> tuple:
    """(x_a, x_b) [m] of eq 11: the stance sole's extent behind and ahead of the ankle."""
    robot = resolve_robot(robot)
    origin = _ankle_in_R0(robot)
    z = np.asarray(robot.sole_corners())[:, 2]
    return float(origin[2] - z.min()), float(z.max() - origin[2])


def zmp_in_ground(gait, t_step) -> np.ndarray:
    """Multibody ZMP (eqs 8-9) of the planned joint motion at half-step times t_step, in the stance ground
    frame G: (..., 2) = (forward x, lateral y, left positive) [m] from the stance ankle
    (:meth:`reference.task_space.TaskSpaceGait.total_zmp`)."""
    return gait.total_zmp(np.asarray(t_step, dtype=float))


@dataclass(frozen=True)
class ZmpCheck:
    """Eq 11 for one gait. Forward ZMP ranges [m] from the stance ankle; ``margin`` is the smallest
    distance to the bounds over the half step (negative: outside), ``phase`` where it is taken."""

    x_a: float
    x_b: float
    single_support: tuple
    """(min, max) forward ZMP in the single support, to lie in (-x_a, x_b)."""
    double_support: tuple
    """(min, max) in the double support, to lie in (-S - x_a, x_b)."""
    lateral: tuple
    """(min, max) lateral ZMP in the single support, to lie on the sole (3D robots; beyond eq 11)."""
    margin: float
    inside: bool
    phase: str = "single support"
    """Where the margin is smallest: "single support", "double support" or "lateral"."""
    worst: float = 0.0
    """The ZMP coordinate [m] that sets the margin (forward, or lateral for "lateral")."""


def zmp_criterion(gait: CubicGait, samples: int = 201) -> ZmpCheck:
    """Eq 11 on ``samples`` instants of the single support, and of the double support over both feet
    (-S - x_a, x_b); for a 3D robot also the lateral ZMP on the stance sole in single support (beyond the
    paper's sagittal criterion). The multibody ZMP is the gait's own (:meth:`TaskSpaceGait.total_zmp`)."""
    x_a, x_b = support_interval(gait.robot)
    Td, T, S = gait.double_support_duration, gait.half_period, gait.step_length
    ss = zmp_in_ground(gait, np.linspace(Td, T, samples))
    ds = zmp_in_ground(gait, np.linspace(0.0, Td, max(samples // 3, 3), endpoint=False))
    m_ss = np.minimum(ss[:, 0] + x_a, x_b - ss[:, 0])
    m_ds = np.minimum(ds[:, 0] + S + x_a, x_b - ds[:, 0])
    parts = [("single support", m_ss, ss[:, 0]), ("double support", m_ds, ds[:, 0])]
    lateral = (0.0, 0.0)
    if not gait.robot.planar:
        y = -np.asarray(gait.robot.sole_corners())[:, 1]  # the sole's lateral extent in G (y left)
        m_lat = np.minimum(ss[:, 1] - y.min(), y.max() - ss[:, 1])
        parts.append(("lateral", m_lat, ss[:, 1]))
        lateral = (float(ss[:, 1].min()), float(ss[:, 1].max()))
    phase, m, values = min(parts, key=lambda part: part[1].min())
    margin = float(m.min())
    return ZmpCheck(x_a, x_b, (float(ss[:, 0].min()), float(ss[:, 0].max())),
                    (float(ds[:, 0].min()), float(ds[:, 0].max())), lateral, margin, margin > 0.0, phase,
                    float(values[int(np.argmin(m))]))


# ---------------------------------------------------------------------------- ankle torque, eqs 12-14
def ankle_torque_eq_12(theta, v, m: float, L: float, x: float, g: float = GRAVITY):
    """Eq 12 solved for the ankle torque [N m]: tau = m (g + (tau / (L m) - g sin theta) sin theta -
    v^2 / L cos theta) x is linear in tau, so tau = m x (g cos^2 theta - v^2 cos theta / L) / (1 - x sin
    theta / L). theta: the leg's lean from the vertical (positive: hip ahead of the ankle) [rad]; v the hip
    speed [m/s]; m the mass at the hip [kg]; L the leg length [m]; x the ZMP's distance from the ankle
    (x_a or x_b) [m]."""
    theta, v = np.asarray(theta, dtype=float), np.asarray(v, dtype=float)
    s, c = np.sin(theta), np.cos(theta)
    return m * x * (g * c ** 2 - v ** 2 * c / L) / (1.0 - x * s / L)


def ankle_torque_bounds(theta, m: float, L: float, x_a: float, x_b: float, g: float = GRAVITY) -> tuple:
    """Eqs 13-14: (tau_xa, tau_xb) = m g x (1 - sin^2 theta) / (1 - x sin theta / L) for x = x_a, x_b —
    eq 12 without its centripetal term — the largest ankle torques [N m] with the ZMP at the heel, at the
    toe. Arguments as :func:`ankle_torque_eq_12`."""
    for name, value in (("m", m), ("L", L), ("x_a", x_a), ("x_b", x_b)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    s = np.sin(np.asarray(theta, dtype=float))
    tau_xa = m * g * x_a * (1 - s ** 2) / (1 - s / L * x_a)  # eq 13
    tau_xb = m * g * x_b * (1 - s ** 2) / (1 - s / L * x_b)  # eq 14
    return tau_xa, tau_xb


@dataclass(frozen=True)
class AnkleTorqueCheck:
    """The planned stance-ankle pitch torque over the single support against eqs 13-14."""

    max_abs_torque: float
    """max |tau_ankle| [N m]."""
    bound_at_max: float
    """The bound (eq 13 or 14, by the side of the ZMP) at that instant [N m]."""
    worst_ratio: float
    """max over the single support of |tau_ankle| / bound (< 1: within the pendulum bounds)."""
    bounds: tuple
    """(min, max) over the single support of tau_xa and of tau_xb: ((a_min, a_max), (b_min, b_max))."""


def ankle_torque_series(gait: CubicGait, t_step):
    """The planned stance-ankle pitch torque and the pendulum bounds (tau_xa, tau_xb) [N m] at single-
    support times t_step: theta and L of the pendulum from the stance ankle to the planned hip centre, m the
    robot's total mass. The toe's bound is eq 14; the heel lies at x = -x_a in eq 12's convention (theta
    > 0: hip ahead), so its bound is -eq 12 at -x_a without the centripetal term, m g x_a cos^2 / (1 +
    x_a sin / L): the printed eq 13 has the toe's sign on its sin term (6 % looser at theta = 0.1, L =
    0.17 m)."""
    robot = gait.robot
    x_a, x_b = support_interval(robot)
    hip = gait.targets(t_step).hip[0]
    dx, dz = hip[:, 0], hip[:, 2] - leg_geometry(robot).ankle_height
    L = np.hypot(dx, dz)
    theta = np.arctan2(dx, dz)
    torque = gait.half_step_dynamics(t_step)[0][:, pitch_joint(robot, "ankle")]
    tb = np.array([float(ankle_torque_bounds(th, robot.total_mass, float(length), x_a, x_b)[1])
                   for th, length in zip(theta, L)])
    ta = -ankle_torque_eq_12(theta, 0.0, robot.total_mass, L, -x_a)
    return torque, ta, tb


def ankle_torque_check(gait: CubicGait, samples: int = 201) -> AnkleTorqueCheck:
    """Planned stance-ankle pitch torque against the bounds of :func:`ankle_torque_series` over the
    single support, the bound of the side where the multibody ZMP lies."""
    t_step = np.linspace(gait.double_support_duration, gait.half_period, samples)
    torque, ta, tb = ankle_torque_series(gait, t_step)
    zmp = zmp_in_ground(gait, t_step)[:, 0]
    bound = np.where(zmp >= 0.0, tb, ta)
    ratio = np.abs(torque) / bound
    i = int(np.argmax(np.abs(torque)))
    return AnkleTorqueCheck(float(np.abs(torque[i])), float(bound[i]), float(ratio.max()),
                            ((float(ta.min()), float(ta.max())), (float(tb.min()), float(tb.max()))))


# ---------------------------------------------------------------------------- period search
@dataclass(frozen=True)
class PeriodCandidate:
    """One walking period tried: half_period T = T_s + T_d [s] and its eq-11 check (None when the
    legs cannot follow the trajectories, ``error`` then says why; a gait beyond the robot's joint,
    velocity or torque limits has its check and the limits named in ``error``: it is not chosen)."""

    half_period: float
    check: ZmpCheck | None
    error: str | None = None

    @property
    def inside(self) -> bool:
        """Eq 11 holds (and the motion keeps the robot's limits)."""
        return self.check is not None and self.check.inside and not self.error

    def line(self) -> str:
        if self.check is None:
            return f"T = {self.half_period:.3f} s: not plannable ({self.error})"
        c = self.check
        return (f"T = {self.half_period:.3f} s: worst: {c.phase} ZMP {c.worst:+.4f} m; "
                f"single-support x_ZMP in [{c.single_support[0]:+.4f}, "
                f"{c.single_support[1]:+.4f}] m, (-x_a, x_b) = ({-c.x_a:+.4f}, "
                f"{c.x_b:+.4f}) m; double support [{c.double_support[0]:+.4f}, {c.double_support[1]:+.4f}] m; "
                f"margin {c.margin * 1e3:+.1f} mm, inside: {'yes' if c.inside else 'no'}"
                + (f"; exceeds the robot's {self.error}: not chosen" if self.error else ""))


@dataclass(frozen=True)
class PeriodSearch:
    """The outcome of :func:`period_search`: every candidate, the chosen half period and its gait."""

    candidates: tuple
    half_period: float
    gait: CubicGait


def period_search(robot, periods=None, choose: str = "first", verbose: bool = True,
                  settings: CubicSettings | None = None, **overrides) -> PeriodSearch:
    """Section 3.2 item 3: plan the hip and foot trajectories for each walking period of ``periods``
    (half periods T = T_s + T_d [s]; every time of the settings scaled with it, positions and velocities
    kept, :func:`~.planner.scaled_in_time`), compute the multibody ZMP and keep the period whose ZMP
    satisfies eq 11 throughout (:func:`zmp_criterion`): the first in ``periods`` (``choose="first"``)
    or the one with the largest margin (``"best"``). Prints every candidate when ``verbose``.

    ``settings`` (or the robot's defaults with ``overrides``) give the shape; default periods: 16 from
    half to twice its half period, rounded to 10 ms.

    Raises:
        InfeasibleGaitError: if no candidate satisfies eq 11, with the worst ZMP of each.
    """
    robot = resolve_robot(robot)
    if choose not in ("first", "best"):
        raise ValueError(f"choose must be 'first' or 'best', got {choose!r}")
    if settings is not None and overrides:
        raise ValueError(f"give either settings or keyword overrides, not both (got {sorted(overrides)})")
    base = settings if settings is not None else default_settings(robot.name, **overrides)
    T0 = base.single_support + base.double_support
    if periods is None:
        periods = np.unique(np.round(np.linspace(0.5, 2.0, 16) * T0, 2))
    try:
        periods = np.atleast_1d(np.asarray(periods, dtype=float))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"periods must be positive numbers [s], got {periods!r}") from exc
    if periods.size == 0 or not np.all(np.isfinite(periods)) or np.any(periods <= 0):
        raise ValueError(f"periods must be positive numbers [s], got {periods!r}")
    candidates, gaits = [], {}
    for T in periods:
        try:
            # the limits are checked after the ZMP, so that every period's ZMP is reported
            gait = CubicGait(robot, replace(scaled_in_time(base, float(T)), check_limits=False))
        except InfeasibleGaitError as exc:
            cand = PeriodCandidate(float(T), None, str(exc))
        else:
            limits = gait.limit_violations()
            cand = PeriodCandidate(float(T), zmp_criterion(gait),
                                   ", ".join(v[0] for v in limits) if limits else "")
            gaits[float(T)] = gait
        candidates.append(cand)
        if verbose:
            print(cand.line(), flush=True)
    good = [c for c in candidates if c.inside]
    if not good:
        def cause(c):
            if c.check is None:
                return f"T = {c.half_period:.3f} s: not plannable ({c.error})"
            if c.check.inside:
                return (f"T = {c.half_period:.3f} s: ZMP inside (margin {c.check.margin * 1e3:+.1f} mm) "
                        f"but beyond {c.error}")
            return (f"T = {c.half_period:.3f} s: {c.check.phase} ZMP {c.check.worst:+.4f} m, margin "
                    f"{c.check.margin * 1e3:+.1f} mm")

        x_a, x_b = support_interval(robot)
        raise InfeasibleGaitError(
            f"no walking period in [{periods.min():.3f}, {periods.max():.3f}] s keeps the ZMP in (-x_a, x_b) = "
            f"({-x_a:.4f}, {x_b:.4f}) m (eq 11) within the robot's limits: " + "; ".join(map(cause, candidates)),
            [(("zmp_eq_11" if not c.check.inside else c.error), c.check.margin, 0.0, f"T = {c.half_period:.3f} s")
             if c.check is not None else ("plannable", None, None, f"T = {c.half_period:.3f} s: {c.error}")
             for c in candidates])
    pick = good[0] if choose == "first" else max(good, key=lambda c: c.check.margin)
    if verbose:
        print(f"chosen: T = {pick.half_period:.3f} s ({choose})", flush=True)
    chosen = CubicGait(robot, scaled_in_time(base, pick.half_period))  # the same gait, its limits checked
    return PeriodSearch(tuple(candidates), pick.half_period, chosen)
