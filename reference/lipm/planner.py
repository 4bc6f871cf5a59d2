"""The LIPM/LPM pattern generator as a reference gait (Al-Shuka et al. 2019, sections 1.1-1.2).

A half step is a double support (T_d: the front foot has just landed and becomes the stance foot, the
rear foot is still flat) followed by a single support (T_s: the rear foot swings to the next footprint):
walking pattern 1, flat feet (cases 1 and 2 of section 1.1.2). In the stance ground frame G (stance
ankle at the origin, x forward, z up):

* hip x: the CoG motion of :mod:`.cog` (method 1, 2 or 3), the hip standing for the CoG as in the
  paper (section 1: "the hip position could be considered as an approximation of the COG position"),
  at the constant height H;
* swing ankle: flat on its footprint x = -S in double support, then case 1 (4-4 polynomials, zero
  velocity and acceleration at lift-off and landing, eqs 1-22 to 1-24) or case 2 (landing with
  velocity: x a cubic, z 3-3, eqs 1-25 to 1-28) over the single support, through the via-point
  (x_obs, z_obs) at T_m — the paper's swing interval [t1, t3] is here the single support itself;
* 3D robots: the lateral sway of :mod:`reference.sway` (beyond the paper).

Joint motion by :class:`reference.task_space.TaskSpaceGait`. The knee must not be singular (eqs
1-44/1-45): :func:`plan` refuses a hip height or a step the legs cannot reach, naming them.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InfeasibleGaitError
from ..kinematics import crouch
from ..sway import lateral_sway
from ..task_space import Targets, TaskSpaceGait, flat_foot_swing, leg_geometry
from ..validation import resolve_robot
from .cog import cog_trajectory, double_support_duration, rho_for_double_support
from .foot import fit_piecewise, foot_trajectory


@dataclass(frozen=True)
class LipmSettings:
    """Parameters of the LIPM pattern generator (None: the robot's default, :func:`default_settings`)."""

    H: float | None = None
    """Hip (CoG) height above the ground [m]."""
    step_length: float | None = None
    """S: forward distance between successive footprints [m]."""
    single_support: float | None = None
    """T_s [s]."""
    double_support: float | None = None
    """T_d [s]; rho then follows from eq 1-16 (methods 1, 2). Give this or ``rho``, not both."""
    rho: float | None = None
    """rho in (0, 1): the share of the step the CoG travels in single support (eq 1-11); T_d then
    follows from eq 1-16 (methods 1, 2) or the position condition (method 3)."""
    method: int = 2
    """CoG method 1 (Kudoh & Komura), 2 (Shibuya et al.) or 3 (Vanderborght), section 1.1.1."""
    pattern: int = 1
    """Walking pattern: 1 flat feet; 2 the feet turn in double support simultaneously (the rear about its
    toe, the front about its heel); 3 consecutively, the front foot first (sections 1.1.2, 1.2.2)."""
    foot_case: int | None = None
    """Pattern 1: 1 flat landing without impact (eqs 1-22 to 1-24), 2 with impact (eqs 1-25 to 1-28);
    patterns 2, 3: 3 heel strike at rest (eqs 1-29 to 1-41), 4 with impact (eqs 1-42, 1-43).
    None: 1 for pattern 1, 3 otherwise."""
    toe_off: float = np.radians(12.0)
    """Patterns 2, 3: the rear foot's angle from flat at lift-off, heel up (q_p = pi - toe_off) [rad]."""
    heel_strike: float = np.radians(12.0)
    """Patterns 2, 3: the landing foot's angle from flat, toe up (q_h = pi + heel_strike) [rad]
    (the paper's "contact angle" of 12 or 30 degrees, Figs. 1-10, 1-11)."""
    clearance: float | None = None
    """z_obs: swing-ankle rise above its height on the ground at the via-point [m]."""
    via_forward: float = 0.0
    """x_obs: via-point forward position in G [m] (0: above the stance ankle)."""
    via_time: float = 0.5
    """T_m as a fraction of T_s."""
    check_limits: bool = True
    """Refuse a motion beyond the robot's joint, velocity or torque limits (False: plan it anyway, for
    analysis — such a gait is no reference for the envs)."""


DEFAULTS = {
    # planar7: the human-size biped of the paper. Its compensated set (Table 1-2: H 0.86 m, Td 0.3 s,
    # Ts 1.2 s) is slow; this walk (0.4 m/s, a whole number of 10 ms control steps) keeps the multibody
    # ZMP 42 mm inside the soles and its expert walks from 6 of 8 noisy random starts (measured)
    "planar7": dict(H=0.84, step_length=0.40, single_support=0.80, double_support=0.20, clearance=0.04),
    "spejbl": dict(H=0.255, step_length=0.06, single_support=0.40, double_support=0.18, clearance=0.012),
    "dany_walker": dict(H=0.19, step_length=0.05, single_support=0.40, double_support=0.18, clearance=0.01),
}


def default_settings(robot_name: str, **overrides) -> LipmSettings:
    base = dict(DEFAULTS[robot_name])
    base.update({k: v for k, v in overrides.items() if v is not None})
    return LipmSettings(**base)


class LipmGait(TaskSpaceGait):
    """A LIPM/LPM gait (see the module docstring). Attributes: robot, settings (all resolved), cog
    (:class:`~.cog.CogTrajectory`), sway (:class:`~reference.sway.LateralSway` or None)."""

    planner = "lipm"
    settings_class = LipmSettings

    def __init__(self, robot, settings: LipmSettings):
        self.robot = resolve_robot(robot)
        s = settings
        H, S, Ts = s.H, s.step_length, s.single_support
        if s.method not in (1, 2, 3):
            raise ValueError(f"method must be 1, 2 or 3, got {s.method!r}")
        if s.pattern not in (1, 2, 3):
            raise ValueError(f"pattern must be 1, 2 or 3, got {s.pattern!r}")
        case = s.foot_case if s.foot_case is not None else (1 if s.pattern == 1 else 3)
        allowed = (1, 2) if s.pattern == 1 else (3, 4)
        if case not in allowed:
            raise ValueError(f"foot_case must be one of {allowed} for walking pattern {s.pattern}, got {s.foot_case!r}")
        s = replace(s, foot_case=case)
        robot = self.robot
        if s.pattern != 1 and not robot.planar and robot.n_joints // 2 < 6:
            raise ValueError(f"pattern {s.pattern} turns the stance foot about its heel; {robot.name}'s legs have "
                             f"{robot.n_joints // 2} joints (no hip yaw), so the swing foot's free yaw would turn "
                             "about the tilted stance vertical and tip the rear sole: use pattern 1")
        if (s.rho is None) == (s.double_support is None):
            raise ValueError("give exactly one of rho and double_support (eq 1-16 links them), got "
                             f"rho={s.rho!r}, double_support={s.double_support!r}")
        if s.double_support is not None and not (np.isfinite(s.double_support) and s.double_support > 0):
            raise ValueError(f"double_support (T_d) must be a positive number [s], got {s.double_support!r}")
        geo = leg_geometry(self.robot)
        leg = geo.leg_length
        if s.rho is None:
            rho = rho_for_double_support(H, Ts, s.double_support) if s.method != 3 else None
            if s.method == 3:
                raise ValueError("method 3 takes rho (its T_d follows from the position condition)")
        else:
            rho = s.rho
        self.cog = cog_trajectory(H, S, rho, Ts, s.method, leg_length=leg)
        if s.method != 3 and s.double_support is not None:
            # eq 1-16 inverted: the CoG's T_d is the requested one
            mismatch = abs(self.cog.Td - s.double_support)
            if mismatch > 1e-9:
                raise InfeasibleGaitError(f"eq 1-16 gives T_d = {self.cog.Td} s, not {s.double_support} s")
        self.settings = replace(s, rho=rho, double_support=self.cog.Td)
        if not (s.clearance is not None and np.isfinite(s.clearance) and s.clearance > 0):
            raise ValueError(f"clearance must be a positive number [m], got {s.clearance!r}")
        if not 0.0 < s.via_time < 1.0:
            raise ValueError(f"via_time must lie in (0, 1) (a fraction of T_s), got {s.via_time!r}")
        if not -S < s.via_forward < S:
            raise ValueError(f"via_forward must lie in (-S, S) = ({-S}, {S}) m, got {s.via_forward!r}")
        self._swing = self._swing_polynomials()
        self.landing_impact = s.foot_case == 2  # case 2's swing foot lands at speed (eqs 1-25 to 1-28)
        self.sway = None if self.robot.planar else lateral_sway(H, geo.width, Ts, self.cog.Td)
        self._check_reach(f"H = {H} m, step_length = {S} m, clearance = {s.clearance} m")
        self._build_table(crouch(self.robot, 0.6), check_limits=s.check_limits)

    # ------------------------------------------------------------------ task space
    def _swing_polynomials(self):
        s, S, Ts = self.settings, self.cog.S, self.cog.Ts
        Tm = s.via_time * Ts
        if s.pattern != 1:
            for name in ("toe_off", "heel_strike"):
                value = getattr(s, name)
                if not (np.isfinite(value) and 0.0 < value < np.pi / 2):
                    raise ValueError(f"{name} must lie in (0, pi/2) rad, got {value!r}")
            geo = leg_geometry(self.robot)
            return foot_trajectory(s.foot_case, S, s.via_forward, s.clearance, self.cog.Td, Tm, Ts, geo.toe_to_ankle,
                                   geo.heel_to_ankle, np.pi - s.toe_off, np.pi + s.heel_strike, pattern=s.pattern)
        knots = [0.0, Tm, Ts]
        if s.foot_case == 1:  # eqs 1-22 to 1-24 on the single support
            def fit(a, via, b):
                return fit_piecewise(knots, (4, 4), [(0, 0.0, 0, a), (0, 0.0, 1, 0.0), (0, 0.0, 2, 0.0),
                                                     (0, Tm, 0, via), (1, Ts, 0, b), (1, Ts, 1, 0.0),
                                                     (1, Ts, 2, 0.0)])
            return fit(-S, s.via_forward, S), fit(0.0, s.clearance, 0.0)
        # case 2, eqs 1-25 to 1-28: x a cubic (the via-point released, Remark 1-6), z 3-3
        x = fit_piecewise([0.0, Ts], (3,), [(0, 0.0, 0, -S), (0, 0.0, 1, 0.0), (0, 0.0, 2, 0.0), (0, Ts, 0, S)])
        z = fit_piecewise(knots, (3, 3), [(0, 0.0, 0, 0.0), (0, 0.0, 1, 0.0), (0, 0.0, 2, 0.0),
                                          (0, Tm, 0, s.clearance), (1, Ts, 0, 0.0)])
        return x, z

    def targets(self, t_step) -> Targets:
        t_step = np.asarray(t_step, dtype=float)
        cog, Td, S = self.cog, self.cog.Td, self.cog.S
        x, v, a = cog.sample(t_step - Td + cog.step_duration)
        hip = np.zeros((3,) + t_step.shape + (3,))
        hip[0, ..., 0], hip[1, ..., 0], hip[2, ..., 0] = x - S, v, a
        hip[0, ..., 2] = self.settings.H
        if self.sway is not None:
            y = self.sway.sample(t_step)
            for i in range(3):
                hip[i, ..., 1] = y[i]
        if self.settings.pattern != 1:
            return self._turning_feet_targets(t_step, hip)
        fx, fz = self._swing
        ankle = flat_foot_swing(self, t_step, fx, fz)
        return Targets(hip, ankle, np.zeros((3,) + t_step.shape))

    def _turning_feet_targets(self, t_step, hip):
        """Patterns 2, 3: the foot of cases 3, 4 (:func:`.foot.foot_trajectory`, one foot's cycle
        [t1, t5]) for both feet: the swing (rear) foot runs [t1, t4] of its cycle in this half step, the
        stance (front) foot [t4, t5], about its heel, then rests flat; in pattern 3 the rear foot waits
        flat for T_d / 2 first."""
        foot, Td = self._swing, self.cog.Td
        t1, _, _, t4, t5 = foot.times
        lag = 0.0 if self.settings.pattern == 2 else Td / 2.0

        def sample(s):
            """ankle (3, ..., 2) of the sole line, q7 (3, ...) at cycle times s, at rest outside [t1, t5]."""
            inside = (s >= t1) & (s <= t5)
            sc = np.clip(s, t1, t5)
            ankle = np.stack([foot.ankle(sc, k) for k in range(3)])
            q7 = np.stack([foot.angle(sc, k) for k in range(3)])
            ankle[1:] *= inside[..., None]
            q7[1:] *= inside
            return ankle, q7

        geo = leg_geometry(self.robot)
        ha = geo.ankle_height
        sw, q7 = sample(t_step - lag)
        u = np.stack([np.cos(q7[0]), np.sin(q7[0])], axis=-1)  # toe -> heel
        n = np.stack([np.sin(q7[0]), -np.cos(q7[0])], axis=-1)  # the sole's upward normal
        # the ankle joint ha above the sole line: + ha n(q7), n' = u q7'
        sw = sw + ha * np.stack([n, u * q7[1][..., None], u * q7[2][..., None] - n * q7[1][..., None] ** 2])
        ankle = np.zeros_like(hip)
        ankle[..., 0], ankle[..., 2] = sw[..., 0], sw[..., 1]
        ankle[0, ..., 1] = geo.width
        swing_pitch = np.stack([np.pi - q7[0], -q7[1], -q7[2]])
        _, q7s = sample(t_step + t4)  # the stance foot, [t4, t5] of its cycle, then flat
        stance_pitch = np.stack([np.pi - q7s[0], -q7s[1], -q7s[2]])
        return Targets(hip, ankle, swing_pitch, stance_pitch, -geo.heel_to_ankle)

    @classmethod
    def _settings_for_load(cls, settings):
        settings["double_support"] = None  # rho (saved exactly) gives T_d again, bit for bit
        return settings


def plan(robot, **settings) -> LipmGait:
    """The LIPM/LPM gait of ``robot`` (a name or Robot) for the :class:`LipmSettings` given as keywords
    (the others: the robot's defaults). Give ``rho`` to let T_d follow from eq 1-16."""
    robot = resolve_robot(robot)
    if "rho" in settings and settings["rho"] is not None and "double_support" not in settings:
        settings["double_support"] = None
    unknown = set(settings) - set(LipmSettings.__dataclass_fields__)
    if unknown:
        raise ValueError(f"unknown LIPM settings {sorted(unknown)}; known: {sorted(LipmSettings.__dataclass_fields__)}")
    base = dict(DEFAULTS[robot.name])
    base.update(settings)
    return LipmGait(robot, LipmSettings(**base))


__all__ = ["LipmGait", "LipmSettings", "default_settings", "plan", "double_support_duration"]
