"""The cubic-polynomial pattern generator of Cuevas, Zaldívar & Rojas (2004), section 3, as a reference gait.

Timeline. Cuevas' step k starts with the single support, kT < t <= kT + T_s (eqs 15-24), and ends with
the double support, kT + T_s < t <= (k+1)T. The project's half step (:mod:`reference.gait`) starts with
the double support (T_d: the front foot has just landed and is the stance foot, the rear foot is still
flat at x = -S) and ends with the single support (T_s: the rear foot swings from -S to +S). So one half
step is the double support of Cuevas' step k followed by the single support of his step k+1, both with
the same stance foot:

* double support, 0 <= t_step < T_d: Cuevas' time s = t_step + T_s of step k, whose single support stood on
  the foot that is now the rear one, S behind: x_G = x_h(s) - S;
* single support, T_d <= t_step <= T_d + T_s: s = t_step - T_d of step k + 1, in its own stance frame.

In the stance ground frame G (origin: the stance ankle's ground projection, x forward, y left, z up):

* hip height z_h: eq 18 over the single support, then (beyond the paper, which plans the single
  support only) the quintic of the double support back to eq 18's start state — position, velocity and
  acceleration, so z_h is C2 over the whole walk;
* hip forward x_h: eq 20's two cubics from lift-off to T_p, then the quintic to the next step's start
  state (x_hs + S, v_xhs, a_0): cyclic, and C2 at T_p and at the step switch. The paper's a_0
  ("specified to satisfy the initial condition of acceleration") is the acceleration this closure
  arrives with. At T_1, eq 19 asks only the velocity to be continuous, so x_h is C1 there and its
  acceleration jumps — except for the one x_h1 of :func:`~.trajectories.smooth_via`, which the
  defaults use, so the default hip is C2 over the whole walk;
* hip lateral y (3D robots only, beyond the paper, which treats the sagittal motion only): the
  frontal-plane pendulum of :func:`reference.sway.lateral_sway` at the mean hip height;
* swing ankle: at rest on its footprint (-S, 0) in the double support, then eq 23 forward (zero
  velocity at both ends) and eq 24 up through z_fm at T_m and down (zero velocity at lift-off, at the
  top and at landing). It is C1: its acceleration jumps at lift-off, at T_m and at landing — the cubics
  of eqs 23-24 have no acceleration condition (the price of the paper's cubic choice). The swing sole
  stays parallel to the ground.

Motor roles (section 3.4). :class:`reference.task_space.TaskSpaceGait` solves the inverse kinematics
with the paper's split of tasks: the leg in contact with the floor carries the hip (its pitch joints put
the hip centre on x_h, z_h and keep the torso upright, fig 11), the leg in the air places its foot (its
hip and knee pitch joints carry the ankle along eqs 23-24, fig 12); the roll joints of the 3D robots
carry the lateral sway and keep the torso and the swing sole level. The roles match; the motors the
paper keeps still do not stay still here: with the torso upright on a flat stance foot the stance hip
pitch is minus the sum of the stance ankle and knee pitches, and with the swing sole kept level the
swing ankle pitch is minus the sum of the swing hip and knee pitches, so both move (in the default
dany_walker gait the stance hip pitch spans 0.17 rad over the single support, as much as the stance
ankle; the swing ankle 0.47 rad, as much as the swing hip). A still stance hip would tilt the torso
and a still swing ankle the sole, which must land flat.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from ..errors import InfeasibleGaitError
from ..kinematics import KinematicsError, crouch
from ..lipm.cog import cog_trajectory, rho_for_double_support
from ..sway import lateral_sway
from ..task_space import Targets, TaskSpaceGait, flat_foot_swing, leg_geometry
from ..validation import resolve_robot
from .trajectories import (
    hip_forward,
    smooth_via,
    step_hip_forward,
    step_hip_height,
    step_swing_forward,
    step_swing_height,
)

MIN_CLOSURE = 1e-3
"""The shortest time [s] left after T_p for the hip's quintic closure to the next step (one grid step)."""

CM = 0.01
"""One centimetre [m]: the unit of the paper's table (section 4)."""


@dataclass(frozen=True)
class CubicSettings:
    """Parameters of the cubic pattern generator (None: the robot's default, :data:`DEFAULTS`).

    Times are from the lift-off of the swing foot (the start of the single support, Cuevas' kT);
    forward positions are from the stance ankle of that single support (its ground projection), x
    forward; heights from the ground.
    """

    step_length: float | None = None
    """S (L_s of section 3.2): forward distance between successive footprints [m]."""
    single_support: float | None = None
    """T_s: duration of the single support [s]."""
    double_support: float | None = None
    """T_d = T - T_s: duration of the double support [s], > 0 (the lateral sway and the hip's closure
    need a finite one)."""
    z_hs: float | None = None
    """Hip height at lift-off (eq 15) [m]."""
    z_he: float | None = None
    """Hip height at landing (eq 15) [m]."""
    v_zhs: float | None = None
    """Hip vertical velocity at lift-off (eq 16) [m/s]."""
    v_zhe: float | None = None
    """Hip vertical velocity at landing (eq 16) [m/s]."""
    x_hs: float | None = None
    """Hip forward position at lift-off (eq 19) [m]."""
    x_h1: float | None = None
    """Hip forward position at T_1 (eq 19) [m]."""
    x_he: float | None = None
    """Hip forward position at T_p (eq 19) [m]."""
    v_xhs: float | None = None
    """Hip forward velocity at lift-off (eq 19) [m/s]."""
    v_xhe: float | None = None
    """Hip forward velocity at T_p (eq 19) [m/s]."""
    a0: float | None = None
    """Hip forward acceleration at lift-off (eq 19) [m/s^2]."""
    T1: float | None = None
    """T_1: the time of the via point x_h1, 0 < T_1 < T_p [s]."""
    Tp: float | None = None
    """T_p: the end of eq 20, T_1 < T_p <= T_s + T_d - 1 ms (:data:`MIN_CLOSURE`) [s]."""
    z_fm: float | None = None
    """Swing-ankle rise above its height on the ground at T_m (eq 24) [m]."""
    Tm: float | None = None
    """T_m: the time of the top of the swing arc z_fm, 0 < T_m < T_s [s]."""
    check_limits: bool = True
    """Refuse a motion beyond the robot's joint, velocity or torque limits (False: plan it anyway, for
    analysis, e.g. the period search's candidates — such a gait is no reference for the envs)."""


def _defaults(H, S, Ts, Td, x_e, v_e, v_z, clearance):
    """The default shape: the hip crosses the stance ankle in mid single support (x from -x_e to x_e, at
    v_e [m/s] at both ends), starting with the pendulum's acceleration a_0 = -(g / H) x_e so that the ZMP
    starts under the ankle; T_1 = T_p / 2 with x_h1 from :func:`~.trajectories.smooth_via`, so x_h is C2
    at T_1 as well; the hip height rises after lift-off and sinks before landing (v_zhs = v_z, v_zhe =
    -v_z, the signs of the paper's table) and dips in the double support, where the legs are spread;
    the top of the swing arc at mid single support. x_e, v_e are the LIPM planner's single-support
    values for the same H, S, T_s, T_d (:mod:`reference.lipm`), so both gaits have the same speed."""
    a0 = -9.81 / H * x_e
    return dict(step_length=S, single_support=Ts, double_support=Td, z_hs=H, z_he=H, v_zhs=v_z, v_zhe=-v_z,
                x_hs=-x_e, x_h1=smooth_via(-x_e, x_e, v_e, v_e, a0, Ts / 2, Ts), x_he=x_e, v_xhs=v_e, v_xhe=v_e,
                a0=a0, T1=Ts / 2, Tp=Ts, z_fm=clearance, Tm=Ts / 2)


def _lipm_defaults(H, S, Ts, Td, v_z, clearance):
    """:func:`_defaults` with x_e, v_e from the LIPM planner's CoG for the same H, S, T_s, T_d (method 2,
    rho from eq 1-16): the half travel S_s and the end speed of its single support."""
    cog = cog_trajectory(H, S, rho_for_double_support(H, Ts, Td), Ts, 2)
    return _defaults(H=H, S=S, Ts=Ts, Td=Td, x_e=cog.Ss, v_e=float(cog.ssp(Ts)[1]), v_z=v_z, clearance=clearance)


DEFAULTS = {
    # dany_walker: the LIPM planner's walk (H 0.19 m, S 0.05 m, T_s 0.40 s, T_d 0.18 s, 1 cm clearance), 58
    # control steps a half step. The paper's table (paper_settings) is out of reach at its z_h = 20 cm and,
    # at 19 cm, walks at 1.25 cm/s (T = 4 s); the period search finds this shape meets eq 11 from T = 0.35 s.
    "dany_walker": _lipm_defaults(H=0.19, S=0.05, Ts=0.40, Td=0.18, v_z=0.02, clearance=0.01),
    "spejbl": _lipm_defaults(H=0.255, S=0.06, Ts=0.40, Td=0.18, v_z=0.02, clearance=0.012),
    "planar7": _lipm_defaults(H=0.86, S=0.40, Ts=0.60, Td=0.20, v_z=0.05, clearance=0.04),
}
"""Default settings per robot (:func:`_defaults`). Every half period T_s + T_d is a whole number of 10 ms
control steps."""


PAPER_TABLE = {
    # symbol: (value as printed in section 4, unit as read)
    "x_hs": (-5.0, "cm"), "x_he": (0.0, "cm"), "z_he": (20.0, "cm"), "z_hs": (20.0, "cm"),
    "x_h1": (-2.5, "cm"), "v_xhs": (0.1, "cm/s"), "v_xhe": (0.18, "cm/s"), "v_zhs": (0.01, "cm/s"),
    "v_zhe": (-0.03, "cm/s"), "T_s": (2.0, "s"), "T_1": (1.14, "s"), "T_p": (4.0, "s"), "a_0": (-0.02, "cm/s^2"),
    "v_xh1": (4.56, "cm/s"), "z_fm": (3.0, "cm"), "T_m": (1.0, "s"),
}
"""The parameter table of Cuevas et al. section 4, as printed (the table's x_hl, T_l, v_xhl are x_h1,
T_1, v_xh1). See :func:`paper_settings` for how it is read."""


def paper_settings(**overrides) -> CubicSettings:
    """The table of section 4 in SI units (``overrides``: CubicSettings fields to replace), read as follows.

    Units: lengths in centimetres (z_h = 20 cm is the hip height of the 21 cm legs), times in seconds,
    velocities in cm/s, a_0 in cm/s^2 — velocities in m/s are impossible: v_xhs = 0.1 m/s would be four
    times the mean single-support speed of the hip (5 cm in 2 s), not the "zero or near to zero" end
    velocity of section 3.3. Forward positions from the stance ankle, the origin P of eq 11 (fig 8).

    Inconsistent entries:

    * T_p = 4 s > T_s = 2 s. Eq 20 is the hip trajectory "for single support phase" (section 3.2.1),
      the other cubics (eqs 18, 23, 24) end at T_s, and section 3.3 makes the velocities at the end of
      the single support "zero or near to zero", which v_xhe = 0.18 cm/s is; with its end at 4 s the
      second cubic, starting at x_h1 with 6.39 cm/s, overshoots x_he = 0 to +0.99 cm at 2.43 s and walks
      the hip back at up to 1.0 cm/s, while with its end at T_s the hip rises monotonically from -5 cm to
      0. So eq 20 ends at T_p = T_s = 2 s, and the printed 4 s is read as the step period T = T_s + T_d:
      T_d = 2 s (the table gives no other double-support duration).
    * v_xh1 = 4.56 cm/s. Over-determined: eq 20's first cubic has four coefficients for its four
      conditions of eq 19 (x_hs, v_xhs, a_0 at 0 and x_h1 at T_1), so the velocity at T_1 follows:
      6.39 cm/s (:func:`~.trajectories.hip_forward`); 4.56 cm/s would need T_1 = 1.58 s. It is not an
      input here (eq 19's velocity continuity at T_1 is kept, the table's value is not).
    * No step length: section 3.2 (item 1) specifies L_s but the table does not give it, nor x_fs, x_fe.
      S = x_he - x_hs = 5 cm: the hip advances one step in the single support and (nearly) rests in the
      double support, as its near-zero velocities at both ends of the single support imply; the swing
      ankle goes from x_fs = -S to x_fe = +S (eq 23), z_fs = z_fe = 0.
    * Section 3.2.1 prints the initial velocity as [v_zhs, v_zhs] and the final one as [v_zhe, v_zhe]:
      they are [v_xhs, v_zhs] and [v_xhe, v_zhe] (the table lists all four).

    On this project's Dany Walker model (21 cm legs whose hip joints sit 3.75 cm to either side of the
    hip centre; the paper gives no link data) the table is out of reach at z_h = 20 cm: a hip 5 cm
    behind and 20 cm above the stance ankle needs a straight stance knee (cos Omega = -1.022 at lift-off),
    and :class:`CubicGait` raises InfeasibleGaitError. With z_hs = z_he = 19 cm it plans and meets eq 11
    from T = 0.8 s up, at the paper's T = 4 s with an 18 mm margin (and walks in physics, at 1.25 cm/s).
    """
    t = {k: v for k, (v, _) in PAPER_TABLE.items()}
    unknown = set(overrides) - {f.name for f in fields(CubicSettings)}
    if unknown:
        raise ValueError(f"unknown cubic settings {sorted(unknown)}")
    return replace(CubicSettings(step_length=(t["x_he"] - t["x_hs"]) * CM, single_support=t["T_s"],
                         double_support=t["T_p"] - t["T_s"], z_hs=t["z_hs"] * CM, z_he=t["z_he"] * CM,
                         v_zhs=t["v_zhs"] * CM, v_zhe=t["v_zhe"] * CM, x_hs=t["x_hs"] * CM, x_h1=t["x_h1"] * CM,
                         x_he=t["x_he"] * CM, v_xhs=t["v_xhs"] * CM, v_xhe=t["v_xhe"] * CM, a0=t["a_0"] * CM,
                         T1=t["T_1"], Tp=t["T_s"], z_fm=t["z_fm"] * CM, Tm=t["T_m"]), **overrides)


def default_settings(robot_name: str, **overrides) -> CubicSettings:
    if robot_name not in DEFAULTS:
        raise ValueError(f"no cubic defaults for robot {robot_name!r}; known: {sorted(DEFAULTS)}")
    base = dict(DEFAULTS[robot_name])
    base.update({k: v for k, v in overrides.items() if v is not None})
    return CubicSettings(**base)


def leg_length(robot) -> float:
    """The straight-leg hip-centre height above the ground [m] (the upper bound of z_h)."""
    return leg_geometry(resolve_robot(robot)).leg_length


def _positive(name, value, what):
    if value is None or not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} ({what}) must be a positive number, got {value!r}")


class CubicGait(TaskSpaceGait):
    """A gait of Cuevas' cubic planner (see the module docstring). Attributes: robot, settings (all
    resolved), hip_x, hip_z, foot_x, foot_z (:class:`~.trajectories.Piecewise` in Cuevas' step time),
    v_xh1 (the velocity at T_1 that eq 19's continuity gives) [m/s], sway (or None for a planar robot)."""

    planner = "cubic"
    settings_class = CubicSettings

    def __init__(self, robot, settings: CubicSettings):
        self.robot = resolve_robot(robot)
        s = settings
        missing = [f.name for f in fields(s) if getattr(s, f.name) is None]
        if missing:
            raise ValueError(f"cubic settings {missing} are not given (None) and have no default here")
        for f in fields(s):
            v = getattr(s, f.name)
            try:
                ok = bool(np.isfinite(float(v)))
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"{f.name} must be a finite number, got {v!r}")
        _positive("step_length", s.step_length, "S [m]")
        _positive("single_support", s.single_support, "T_s [s]")
        _positive("double_support", s.double_support, "T_d [s]; the hip closure and the lateral sway need a "
                  "finite double support")
        _positive("z_fm", s.z_fm, "the swing foot's rise [m]")
        Ts, Td, T = s.single_support, s.double_support, s.single_support + s.double_support
        if not 0.0 < s.Tm < Ts:
            raise ValueError(f"Tm (T_m, the top of the swing arc, eq 24) must lie in (0, T_s) = (0, {Ts}) s, "
                             f"got {s.Tm!r}")
        if not 0.0 < s.T1 < s.Tp:
            raise ValueError(f"T1 (T_1, eq 19) must lie in (0, T_p) = (0, {s.Tp}) s, got {s.T1!r}")
        if not s.T1 < s.Tp <= T - MIN_CLOSURE:
            raise ValueError(f"Tp (T_p, the end of eq 20) must lie in (T_1, T_s + T_d - {MIN_CLOSURE}] = ({s.T1}, "
                             f"{T - MIN_CLOSURE:.6g}] s (the hip's closure to the next step needs time), got {s.Tp!r}")
        geo = leg_geometry(self.robot)
        self._ankle_height = geo.ankle_height
        L = geo.leg_length
        for name in ("z_hs", "z_he"):
            z = getattr(s, name)
            if not self._ankle_height < z < L:
                raise ValueError(f"{name} (hip height, eq 15) must lie between the ankle height "
                                 f"{self._ankle_height:.4g} m and the straight-leg hip height (leg length) {L:.4g} m, "
                                 f"got {z!r}")
        self.settings = s
        S = s.step_length
        self.hip_z = step_hip_height(s.z_hs, s.z_he, s.v_zhs, s.v_zhe, Ts, Td)
        self.hip_x = step_hip_forward(s.x_hs, s.x_h1, s.x_he, s.v_xhs, s.v_xhe, s.a0, s.T1, s.Tp, Ts, Td, S)
        self.v_xh1 = hip_forward(s.x_hs, s.x_h1, s.x_he, s.v_xhs, s.v_xhe, s.a0, s.T1, s.Tp)[2]
        self.foot_x = step_swing_forward(-S, S, Ts)
        self.foot_z = step_swing_height(0.0, s.z_fm, 0.0, s.Tm, Ts)
        H = 0.5 * (s.z_hs + s.z_he)
        self.sway = None if self.robot.planar else lateral_sway(H, geo.width, Ts, Td)
        self._check_reach(f"step_length = {S} m, z_hs = {s.z_hs} m, z_he = {s.z_he} m (x_hs = {s.x_hs} m, "
                          f"x_he = {s.x_he} m)", count=401)
        try:
            self._build_table(crouch(self.robot, 0.6), check_limits=s.check_limits)
        except KinematicsError as exc:
            raise InfeasibleGaitError(f"the legs cannot follow the cubic trajectories (step_length = {S} m, "
                                      f"z_hs = {s.z_hs} m, z_he = {s.z_he} m): {exc}",
                                      [("inverse_kinematics", float("nan"), 0.0, str(exc))]) from exc

    # ------------------------------------------------------------------ task space
    def step_time(self, t_step):
        """Cuevas' step time s [s] and the frame shift [m] (-S in the double support, whose step stood on
        the rear foot; 0 in the single support) at half-step times t_step."""
        t_step = np.asarray(t_step, dtype=float)
        Ts, Td = self.settings.single_support, self.settings.double_support
        ds = t_step < Td
        return np.where(ds, t_step + Ts, t_step - Td), np.where(ds, -self.settings.step_length, 0.0)

    def targets(self, t_step) -> Targets:
        t_step = np.asarray(t_step, dtype=float)
        s, shift = self.step_time(t_step)
        hip = np.zeros((3,) + t_step.shape + (3,))
        for k in range(3):
            hip[k, ..., 0] = self.hip_x(s, k)
            hip[k, ..., 2] = self.hip_z(s, k)
        hip[0, ..., 0] += shift
        if self.sway is not None:
            y = self.sway.sample(t_step)
            for k in range(3):
                hip[k, ..., 1] = y[k]
        ankle = flat_foot_swing(self, t_step, self.foot_x, self.foot_z)
        return Targets(hip, ankle, np.zeros((3,) + t_step.shape))


def plan(robot, **settings) -> CubicGait:
    """The cubic gait of ``robot`` (a name or Robot) for the :class:`CubicSettings` given as keywords
    (the others: the robot's :data:`DEFAULTS`)."""
    robot = resolve_robot(robot)
    known = {f.name for f in fields(CubicSettings)}
    unknown = set(settings) - known
    if unknown:
        raise ValueError(f"unknown cubic settings {sorted(unknown)}; known: {sorted(known)}")
    return CubicGait(robot, default_settings(robot.name, **settings) if robot.name in DEFAULTS
                     else CubicSettings(**settings))


def scaled_in_time(settings: CubicSettings, half_period: float) -> CubicSettings:
    """The settings with every duration and instant (T_s, T_d, T_1, T_p, T_m) scaled so that T_s + T_d
    is ``half_period`` [s]; positions, velocities and a_0 kept (section 3.2: the velocities and the
    step length are specified first, then the walking period is chosen). A via point x_h1 that made the
    hip C2 at T_1 (:func:`~.trajectories.smooth_via`, the defaults) is recomputed for the new times."""
    if not (np.isfinite(half_period) and half_period > 0):
        raise ValueError(f"half_period must be a positive number [s], got {half_period!r}")
    f = half_period / (settings.single_support + settings.double_support)
    s = settings
    out = replace(s, single_support=s.single_support * f, double_support=s.double_support * f, T1=s.T1 * f,
                  Tp=s.Tp * f, Tm=s.Tm * f)
    if abs(s.x_h1 - smooth_via(s.x_hs, s.x_he, s.v_xhs, s.v_xhe, s.a0, s.T1, s.Tp)) < 1e-12:
        # a hip made C2 at T_1 (the defaults) stays so: its via point follows the new times
        out = replace(out, x_h1=smooth_via(s.x_hs, s.x_he, s.v_xhs, s.v_xhe, s.a0, out.T1, out.Tp))
    return out
