"""The optimal cyclic half step as a parametric problem (Tlalolini et al. 2008, §§3–4).

Parameters (eq 43), for a robot of n joints and ``segments`` = 3 spline pieces:
``P = [q_int1 (n), q_int2 (n), qd_Ts- (n), p (n_geo)]`` — 24 + 12 + 7 = 43 for SPEJBL.

From P (Step 2–4 of §5): q0 by the double-support inverse kinematics of p; q_Ts = E q0 (eq 23);
the impact at q_Ts with qd_Ts- gives qd+ and qd0 = E qd+ (eqs 15–19, 24); each joint is the clamped C^2
cubic spline through q0, q_int1, q_int2, q_Ts with end rates qd0, qd_Ts- (eqs 38–42). So the gait is
cyclic by construction. Then (Step 5–6) Newton–Euler on a time grid gives the torques and the ground
wrench, the cost J_r (eq 44) and the constraints of §3.2.

Every constraint is a named group of values g >= 0, each divided by a natural scale (the torque limit,
the speed limit, m g times a length, ...) so that all groups weigh alike in the solver; the groups, the
axes of their values and their place in the flat constraint vector are a
:class:`~reference.optimal.constraints.ConstraintLayout` (:meth:`HalfStepProblem.constraint_layout`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..dynamics import impact as impact_map
from ..dynamics.floating import swing_foot_jacobian
from ..dynamics.impact import impact_velocities
from ..dynamics.newton_euler import _inverse_dynamics_flat
from ..kinematics import crouch, forward_kinematics
from ..pose_tasks import layout
from .constraints import CONSTRAINT_DOCS, Axis, ConstraintLayout
from .geometry import double_support_configuration
from .spline import SplineBasis, extreme_values

__all__ = ["CONSTRAINT_DOCS", "Evaluation", "HalfStepProblem", "ProblemSettings"]

@dataclass(frozen=True)
class ProblemSettings:
    """Settings of the half-step problem; every field is saved with a gait."""

    step_duration: float = 0.58
    """Ts, duration of the single support [s] (section 6: 0.58 s)."""
    speed: float | None = None
    """Imposed speed v = d / Ts [m/s]; None leaves it free (section 6)."""
    segments: int = 3
    """Cubic pieces per joint (the paper's n = 3: two intermediate configurations)."""
    samples: int = 50
    """Time-grid size for the cost and the constraints (>= 50)."""
    friction_coefficient: float | None = None
    """mu of eqs 32-33; None takes the robot's (SPEJBL 0.7)."""
    lateral_clearance: float | None = None
    """a of eq 31 [m]; None: half the sole width plus 5 mm."""
    leg_extension: float = 0.98
    """l_hip of eq 28 as a fraction of the fully stretched hip-to-ankle distance."""
    min_step_length: float = 0.01
    """d_min [m]: the half step goes forward."""
    swing_clearance: float = 0.01
    """h_c: mid-swing clearance of the swing sole, as a fraction of the sole length (the envelope
    h_c (4 s (1 - s))^2 keeps the foot from scuffing between samples)."""
    kinematic_factor: int = 2
    """The swing foot is checked on a grid this many times finer than the dynamics (it costs no
    Newton-Euler; joint positions and rates are bounded at their closed-form extrema)."""


@dataclass
class Evaluation:
    """Everything computed for a batch of K parameter vectors."""

    cost: np.ndarray
    layout: ConstraintLayout
    """The groups of the constraint vector, their axes and slices."""
    values: np.ndarray
    """(K, layout.size) the flat constraint vector (inequalities, then the equality 'speed')."""
    constraints: dict
    """name -> (K, m) values g (views of ``values``), feasible where g >= 0 (or == 0 for 'speed')."""
    q0: np.ndarray
    qd0: np.ndarray
    q_T: np.ndarray
    qd_T: np.ndarray
    step_length: np.ndarray
    times: np.ndarray = field(repr=False)
    q: np.ndarray = field(repr=False)
    qd: np.ndarray = field(repr=False)
    qdd: np.ndarray = field(repr=False)
    tau: np.ndarray = field(repr=False)
    wrench: np.ndarray = field(repr=False)
    impact: object = field(repr=False)
    closure_residual: np.ndarray = field(repr=False)
    foot_times: np.ndarray = field(repr=False)
    """The times [s] of the swing-sole checks, both double supports included (the axis "foot_time")."""
    air_times: np.ndarray = field(repr=False)
    """The single-support ones among them, 0 < t < Ts (the axis "air_time")."""


def half_step_length(F_T, F_0):
    """d [m] (...,): half the stride between the swing-foot tip frames (..., 4, 4) at landing (F_T) and at
    take-off (F_0), i.e. the forward displacement of a footprint over a cycle, halved. F_T maps the right
    footprint to the left one at landing; the next right footprint is F_T inv(T(E q_T)) = F_T inv(F_0).
    (With a swing-foot yaw the two half steps advance the toes by different amounts, their mean is d,
    and the stride is slightly oblique to z0: the walking direction is the stride's.) Real or complex:
    sqrt, not hypot."""
    stride = F_T @ np.linalg.inv(F_0)
    y, z = stride[..., 1, 3], stride[..., 2, 3]
    return 0.5 * np.sqrt(y * y + z * z) * np.sign(z.real)


@dataclass
class Boundary:
    """What the double supports fix (:meth:`HalfStepProblem.boundary`), K parameter vectors."""

    q_T: np.ndarray
    """(K, n) the pre-impact configuration E q0 [rad]."""
    qd0: np.ndarray
    """(K, n) the initial rates E qd+ [rad/s]."""
    step_length: np.ndarray
    """(K,) d [m]."""
    groups: dict
    """The constraint groups they fix: name -> (K, ...) values."""
    impact: object = None
    """The ImpactResult (``full_impact``), or None."""


class HalfStepProblem:
    """Cost and constraints of the optimal cyclic half step as functions of P (batched)."""

    moves_double_supports = True
    """P sets the double supports (q0 by inverse kinematics, qd0 by the impact); a transition's are fixed."""

    def __init__(self, robot, settings: ProblemSettings):
        if settings.samples < 2:
            raise ValueError(f"samples must be >= 2, got {settings.samples}")
        if not np.isfinite(settings.step_duration) or settings.step_duration <= 0:
            raise ValueError(f"step_duration must be a positive number of seconds, got {settings.step_duration!r}")
        if settings.speed is not None and (not np.isfinite(settings.speed) or settings.speed <= 0):
            raise ValueError(f"speed must be a positive number of m/s or None, got {settings.speed!r}")
        self.robot, self.settings = robot, settings
        n = robot.n_joints
        self.n = n
        self.geometry = layout(robot)
        self.n_geo = len(self.geometry.names)
        self.n_params = (settings.segments - 1) * n + n + self.n_geo
        self.mu = robot.friction_coefficient if settings.friction_coefficient is None else settings.friction_coefficient
        self.a = (robot.foot_width / 2 + 0.005) if settings.lateral_clearance is None else settings.lateral_clearance
        self.E = np.asarray(robot.leg_exchange)
        self.fixed_groups = ()  # constraint groups the parameters cannot move (a transition's double supports)
        self._q_guess = None
        self._layouts = {}  # constraint layouts by their sizes: every SQP evaluation has the same
        self._bases = {}  # spline bases by their time grids (the solver's grids repeat every call)
        self.ik_fallback = False
        # stretched hip-to-ankle distance, for eq 28
        frames0 = forward_kinematics(robot, np.zeros(n))
        self.ankle_links = (1, n - 1)  # the links whose frame origin is at each ankle (pitch/roll axes)
        self.hip_links = (robot.torso_link, robot.torso_link + 1)
        self.leg_reach = float(np.linalg.norm(frames0[robot.torso_link, :3, 3] - frames0[1, :3, 3]))
        self.mg = robot.total_mass * 9.81

    # ------------------------------------------------------------------ parameters
    def split(self, P):
        P = np.atleast_2d(P)
        n, m = self.n, self.settings.segments
        q_int = P[:, :(m - 1) * n].reshape(-1, m - 1, n)
        qd_T = P[:, (m - 1) * n:m * n]
        p = P[:, m * n:]
        return q_int, qd_T, p

    def parameter_names(self):
        m = self.settings.segments
        names = [f"q_int{k + 1}[{j}]" for k in range(m - 1) for j in self.robot.joint_names]
        names += [f"qd_Ts[{j}]" for j in self.robot.joint_names]
        return names + list(self.geometry.names)

    def scales(self):
        """Typical magnitude of each parameter (the solver works on P / scale)."""
        n, m = self.n, self.settings.segments
        geo = {"x_h": 0.1, "y_h": 0.05, "z_h": 0.05, "theta_h": 0.2, "y_lf": 0.05, "z_lf": 0.05, "phi_lf": 0.2}
        length = self.leg_reach / 0.24  # 1 for SPEJBL, larger for planar7
        g = [geo[name] * (length if not name.startswith(("theta", "phi")) else 1.0) for name in self.geometry.names]
        return np.concatenate([np.full((m - 1) * n, 0.5), np.full(n, 1.0), np.array(g)])

    def bounds(self):
        """(lower, upper) box of P: the intermediate configurations within the joint limits, the
        pre-impact rates within the speed limits, the geometry within physical ranges. Both are implied
        by the constraints; as bounds they also keep every SQP iterate in a meaningful region."""
        robot, n, m = self.robot, self.n, self.settings.segments
        reach = self.leg_reach
        frames0 = forward_kinematics(robot, np.zeros(n))
        ankle = float(frames0[1, 0, 3])
        foot_y = float((frames0[-1] @ robot.swing_foot_frame)[1, 3])
        geo = {"x_h": (ankle + 0.4 * reach, ankle + reach), "y_h": (foot_y - reach, reach),
               "z_h": (-1.5 * reach, 1.5 * reach), "theta_h": (-0.6, 0.6),
               "y_lf": (3.0 * foot_y, -self.a), "z_lf": (-1.5 * reach, 1.5 * reach), "phi_lf": (-0.8, 0.8)}
        lo = [np.tile(robot.lower_limits, m - 1), -robot.velocity_limits, [geo[k][0] for k in self.geometry.names]]
        hi = [np.tile(robot.upper_limits, m - 1), robot.velocity_limits, [geo[k][1] for k in self.geometry.names]]
        return np.concatenate(lo), np.concatenate(hi)

    # ------------------------------------------------------------------ constraint layout
    def _foot_times(self, times, check: bool):
        """The swing-sole check times [s]: the grid's interior (finer by ``kinematic_factor`` unless
        ``check``) plus points close to both ends, where the rising and landing foot is nearest the
        ground; and which of them are in the air (0 < t < Ts)."""
        s = self.settings
        Ts = s.step_duration
        ends = Ts * np.array([0.002, 0.005, 0.01, 0.02])
        fine = np.linspace(0.0, Ts, s.kinematic_factor * (len(times) - 1) + 1) if not check else times
        foot_times = np.unique(np.concatenate([fine, ends, Ts - ends]))  # includes both double supports
        return foot_times, (foot_times > 0) & (foot_times < Ts)

    def spline_basis(self, times) -> SplineBasis:
        """The spline's linear maps at ``times`` [s] (cached: the solver asks for the same grids)."""
        times = np.asarray(times, dtype=float)
        key = times.tobytes()
        basis = self._bases.get(key)
        if basis is None:
            if len(self._bases) > 16:  # dense re-checks and one-off grids: keep the cache small
                self._bases.clear()
            basis = self._bases[key] = SplineBasis(self.settings.step_duration, self.settings.segments, times)
        return basis

    def constraint_layout(self, times=None, check: bool = False) -> ConstraintLayout:
        """The layout of the constraints :meth:`evaluate` returns for ``times`` and ``check``."""
        s = self.settings
        times = np.linspace(0.0, s.step_duration, s.samples) if times is None else np.asarray(times, dtype=float)
        foot_times, in_air = self._foot_times(times, check)
        return self._layout(len(times), check, len(foot_times), int(np.count_nonzero(in_air)))

    def _layout(self, samples: int, check: bool, foot_samples: int, air_samples: int) -> ConstraintLayout:
        key = (samples, check, foot_samples, air_samples)
        cache = self._layouts
        if key not in cache:
            robot, m = self.robot, self.settings.segments
            time = Axis("time", samples)
            joint = Axis("joint", self.n, robot.joint_names)
            # positions and rates at the grid (check) or each piece's largest and smallest (extreme_values)
            q_at = qd_at = time if check else Axis("extremum", 2 * m, tuple(
                f"{side} of piece {k + 1}" for side in ("max", "min") for k in range(m)))
            upper_lower, lower_upper = Axis("bound", 2, ("upper", "lower")), Axis("bound", 2, ("lower", "upper"))
            corner = Axis("corner", 4)  # robot.sole_corners() order
            edges = ("heel", "toe") if robot.planar else ("heel", "toe", "outer", "inner")
            groups = [("torque", (time, upper_lower, joint)),
                      ("joint_velocity", (qd_at, upper_lower, joint)),
                      ("joint_limits", (q_at, lower_upper, joint)),
                      ("hip_foot_distance", (Axis("leg", 2, ("stance", "swing")),))]
            if not robot.planar:
                groups.append(("lateral_foot_clearance", (Axis("foot_time", foot_samples), corner)))
            groups += [("swing_foot_height", (Axis("air_time", air_samples), corner)),
                       ("landing", (corner,)),
                       ("friction", (time,)),
                       ("unilateral", (time,)),
                       ("cop", (time, Axis("edge", len(edges), edges))),
                       ("impact_friction", ()),
                       ("impact_unilateral", ()),
                       ("takeoff", (corner,)),
                       ("double_support_closure", ()),
                       ("step_length", ())]
            if self.settings.speed is not None:
                groups.append(("speed", (), True))
            groups = [g for g in groups if g[0] not in self.fixed_groups]
            cache[key] = ConstraintLayout.of(groups)
        return cache[key]

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, P, times=None, check: bool = False) -> Evaluation:
        """Cost and constraints for P (K, n_P) on ``times`` (default: the optimisation grid).

        ``check=True`` evaluates every constraint on ``times`` itself (the dense re-check) and asks half
        the swing-foot clearance envelope.
        """
        s = self.settings
        P = np.atleast_2d(np.asarray(P, dtype=float))
        K = P.shape[0]
        times = np.linspace(0.0, s.step_duration, s.samples) if times is None else np.asarray(times, dtype=float)
        q_int, q0, closure, qd_T, bd = self.double_supports(P)
        q_T, qd0 = bd.q_T, bd.qd0
        # Step 4: splines (eqs 38-42)
        nodes = np.concatenate([q0[None], np.moveaxis(q_int, 1, 0), q_T[None], qd0[None], qd_T[None]], axis=0)
        return self._evaluate_nodes(K, nodes, q_int, q0, closure, qd_T, bd, times, check)

    def double_supports(self, P):
        """Steps 2-3 for P (K, n_P): (q_int (K, m - 1, n), q0 (K, n), the IK residual (K,), qd_Ts (K, n),
        the :class:`Boundary`)."""
        robot = self.robot
        K = P.shape[0]
        q_int, qd_T, p = self.split(P)
        # Step 2: q0 by inverse kinematics, q_Ts = E q0 (eq 23)
        guess = self._q_guess if self._q_guess is not None else self.initial_configuration_guess()
        q0, closure = double_support_configuration(robot, p, guess)
        failed = closure > 1e-10
        if np.any(failed) and self._q_guess is not None and self.ik_fallback:
            # far from the last solution: start again from the bent-knee pose, keep the better one
            q_alt, closure_alt = double_support_configuration(robot, p[failed], self.initial_configuration_guess())
            better = closure_alt < closure[failed]
            idx = np.flatnonzero(failed)[better]
            q0[idx], closure[idx] = q_alt[better], closure_alt[better]
        if K == 1 and closure[0] < 1e-10:
            self._q_guess = q0[0].copy()
        # Step 3: q_Ts = E q0 (eq 23), the impact at Ts and the leg exchange (eqs 15-19, 24): qd0 = E qd+
        return q_int, q0, closure, qd_T, self.boundary(q0, qd_T, full_impact=True)

    def _evaluate_nodes(self, K, nodes, q_int, q0, closure, qd_T, bd, times, check) -> Evaluation:
        """Steps 4-6 from the spline nodes (m + 3, K, n) and the double supports."""
        robot, s, n = self.robot, self.settings, self.n
        q_T, qd0, imp = bd.q_T, bd.qd0, bd.impact
        basis = self.spline_basis(times)
        q, qd, qdd = basis.evaluate(nodes)  # (N, K, n)
        N = len(times)
        # Step 5: Newton-Euler on the grid
        tau, wrench = _inverse_dynamics_flat(robot, q.reshape(-1, n), qd.reshape(-1, n), qdd.reshape(-1, n))
        tau, wrench = tau.reshape(N, K, n), wrench.reshape(N, K, 6)
        # the swing sole during single support
        Ts = s.step_duration
        foot_times, in_air = self._foot_times(times, check)
        q_foot = self.spline_basis(foot_times).evaluate(nodes)[0]
        foot = forward_kinematics(robot, q_foot)[..., -1, :, :] @ robot.swing_foot_frame
        corners = np.einsum("nkab,cb->nkca", foot[..., :3, :3], robot.sole_corners()) + foot[..., None, :3, 3]
        corners_air = corners[in_air]
        d = bd.step_length
        # Step 6: cost (eq 44), trapezoidal rule
        power = np.sum(tau ** 2, axis=-1)  # (N, K)
        integral = np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(times)[:, None], axis=0)
        cost = integral / np.maximum(d, s.min_step_length)

        lay = self._layout(N, check, len(foot_times), int(np.count_nonzero(in_air)))
        values = lay.empty(K)  # the flat constraint vector, written group by group
        tmax, vmax = robot.torque_limits, robot.velocity_limits
        # joint positions and rates: at their closed-form extrema on each cubic piece, so the bounds hold at
        # every instant (the dense re-check samples them on its grid instead, independently)
        if check:
            q_k, qd_k = q, qd
        else:
            q_k, qd_k = extreme_values(Ts, s.segments, nodes)
        # (samples, K, bound, joint) -> (K, samples, bound, joint)
        lay.put(values, "torque", np.moveaxis(np.stack([(tmax - tau) / tmax, (tmax + tau) / tmax], axis=-2), 0, 1))
        lay.put(values, "joint_velocity", np.moveaxis(np.stack([(vmax - qd_k) / vmax, (vmax + qd_k) / vmax], axis=-2),
                                                      0, 1))
        span = robot.upper_limits - robot.lower_limits
        lay.put(values, "joint_limits", np.moveaxis(np.stack([(q_k - robot.lower_limits) / span,
                                                               (robot.upper_limits - q_k) / span], axis=-2), 0, 1))
        for name, group in bd.groups.items():  # hip_foot_distance, landing, impact, takeoff, step length
            lay.put(values, name, group)
        L = robot.foot_length
        if not robot.planar:
            lay.put(values, "lateral_foot_clearance", np.moveaxis((-self.a - corners[..., 1]) / L, 0, 1))
        # clearance envelope h_c (4 s (1 - s))^2, s = t / Ts: zero at lift-off and landing, h_c at mid-swing
        # (the dense check asks for half of it, so that the foot never dips between grid samples)
        u = foot_times[in_air] / Ts
        envelope = s.swing_clearance * L * (4 * u * (1 - u)) ** 2 * (0.5 if check else 1.0)
        lay.put(values, "swing_foot_height",
                np.moveaxis((corners_air[..., 0] - envelope[:, None, None]) / L, 0, 1))
        F = wrench[..., :3]
        M = wrench[..., 3:]
        mg = self.mg
        tangential2 = F[..., 2] ** 2 + (0.0 if robot.planar else F[..., 1] ** 2)
        lay.put(values, "friction", ((self.mu * F[..., 0]) ** 2 - tangential2).T / mg ** 2)
        lay.put(values, "unilateral", F[..., 0].T / mg)
        W = robot.foot_width
        # y_zmp Fx = -Mz, z_zmp Fx = My (eqs 11-12): the CoP bounds multiplied by Fx > 0 (heel, toe, outer,
        # inner edge)
        cop = [L * F[..., 0] + M[..., 1], -M[..., 1]]
        if not robot.planar:
            cop += [W / 2 * F[..., 0] + M[..., 2], W / 2 * F[..., 0] - M[..., 2]]
        lay.put(values, "cop", np.moveaxis(np.stack(cop, axis=-1), 0, 1) / (mg * L))
        # the IK residual, in units of a millimetre per 0.24 m of leg: smooth enough for the solver to
        # steer back from an unreachable target, strict enough for the dense check (1e-6 -> ~1e-9 m)
        if "double_support_closure" in lay:
            lay.put(values, "double_support_closure", (1e-10 - closure) / (1e-3 * self.leg_reach / 0.24))
        return Evaluation(cost=cost, layout=lay, values=values, constraints=lay.split(values), q0=q0, qd0=qd0,
                          q_T=q_T, qd_T=qd_T, step_length=d, times=times, q=q, qd=qd, qdd=qdd, tau=tau, wrench=wrench,
                          impact=imp, closure_residual=closure, foot_times=foot_times, air_times=foot_times[in_air])

    def boundary(self, q0, qd_T, full_impact: bool = False) -> "Boundary":
        """Everything that depends on the double-support configuration q0 (K, n) and the pre-impact rates
        qd_T (K, n) only (one of them may have one row for all K): q_Ts = E q0 (eq 23), the impact and
        leg exchange (eqs 15-19, 24), the step length and the constraint groups of the two double
        supports. Real or complex (the complex-step derivatives of :mod:`reference.optimal.derivatives`
        run it); ``full_impact`` also returns the :class:`~reference.dynamics.impact.ImpactResult` (real
        inputs)."""
        robot, s = self.robot, self.settings
        q_T = q0 @ self.E.T
        if full_impact:
            imp = impact_map(robot, q_T, qd_T, friction_coefficient=self.mu)
            qd0, impulse, rear = imp.qd_plus, imp.impulse, imp.rear_sole_vertical_velocity
        else:
            imp = None
            _, V_plus, _, impulse, rear, _ = impact_velocities(robot, q_T, qd_T)
            qd0 = V_plus[..., 6:] @ self.E.T
        # swing-foot tip frames at landing (q_T) and at take-off (q0), and q0's link frames for eq 28
        frames_0 = forward_kinematics(robot, q0)
        F_T = forward_kinematics(robot, q_T)[:, -1] @ robot.swing_foot_frame
        F_0 = frames_0[:, -1] @ robot.swing_foot_frame
        # landing: every swing-sole corner comes down onto the ground (vertical velocity <= 0 at Ts-)
        twist = (swing_foot_jacobian(robot, q_T)[:, :, 6:] @ qd_T[..., None])[..., 0]
        lever = np.einsum("kab,cb->kca", F_T[:, :3, :3], robot.sole_corners())
        corner_speed = twist[:, None, :3] + np.cross(twist[:, None, 3:], lever)
        d = half_step_length(F_T, F_0)
        # eq 28 at q0 (and so at q_Ts by symmetry): both legs
        reach = s.leg_extension * self.leg_reach
        gaps = [frames_0[:, h, :3, 3] - frames_0[:, a, :3, 3] for h, a in zip(self.hip_links, self.ankle_links)]
        dist = np.stack([np.sqrt((g * g).sum(axis=-1)) for g in gaps], axis=-1)
        Ix = impulse[:, 0]
        I_t2 = impulse[:, 2] ** 2 + (0.0 if robot.planar else impulse[:, 1] ** 2)
        rate = self.leg_reach / s.step_duration
        momentum = robot.total_mass * max(rate, 1e-9)
        groups = {"hip_foot_distance": (reach - dist) / self.leg_reach,
                  "landing": -corner_speed[..., 0] / rate,
                  "impact_friction": ((self.mu * Ix) ** 2 - I_t2) / momentum ** 2,
                  "impact_unilateral": Ix / momentum,
                  "takeoff": rear / rate,
                  "step_length": (d - s.min_step_length) / robot.foot_length}
        if s.speed is not None:
            groups["speed"] = (d / s.step_duration - s.speed) / max(s.speed, 1e-3)
        return Boundary(q_T, qd0, d, groups, imp)

    # ------------------------------------------------------------------ initial guess
    def initial_configuration_guess(self):
        """A bent-knee standing pose, mirrored on both legs (the IK's first starting point)."""
        return crouch(self.robot, 0.7)

    def initial_guess(self, step_length=None):
        """A robust default P: a bent-knee stance, the swing foot half a sole behind, the hips between
        the feet, the swing knee flexed in the intermediate configurations, average end rates."""
        robot, s = self.robot, self.settings
        n, m = self.n, s.segments
        frames0 = forward_kinematics(robot, np.zeros(n))
        foot0 = frames0[-1] @ robot.swing_foot_frame
        d = (s.speed * s.step_duration if s.speed is not None else 0.5 * robot.foot_length) \
            if step_length is None else step_length
        ankle_z = frames0[1, 2, 3]
        hip_height = 0.92 * (frames0[1, 0, 3] + self.leg_reach)
        value = {"x_h": hip_height, "y_h": 0.5 * foot0[1, 3], "z_h": ankle_z - 0.5 * d, "theta_h": 0.0,
                 "y_lf": foot0[1, 3], "z_lf": -d, "phi_lf": 0.0}
        p = np.array([value[k] for k in self.geometry.names])
        q0, closure = double_support_configuration(robot, p[None], self.initial_configuration_guess())
        q0 = q0[0]
        q_T = self.E @ q0
        half = n // 2
        lift = crouch(robot, 0.5, legs="swing")  # swing-leg flexion clears the foot
        q_int = [q0 + (k / m) * (q_T - q0) + lift for k in range(1, m)]
        # pre-impact rates: the stance leg at its mean rate; the swing leg such that its foot comes down
        # flat onto the ground (a tenth of the leg length per Ts, no slip, no rotation), so that the
        # impact pushes up on it and the rear foot can take off
        qd_T = (q_T - q0) / s.step_duration
        rows = [0, 2, 4] if robot.planar else ([0, 1, 2, 4, 5] if half == 5 else list(range(6)))
        J = swing_foot_jacobian(robot, q_T)[rows]
        target = np.zeros(6)
        target[0] = -0.1 * self.leg_reach / s.step_duration
        rhs = target[rows] - J[:, 6:6 + half] @ qd_T[:half]
        qd_T[half:] = np.linalg.lstsq(J[:, 6 + half:], rhs, rcond=None)[0]
        lo, hi = self.bounds()
        return np.clip(np.concatenate(q_int + [qd_T, p]), lo, hi)
