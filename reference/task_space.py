"""Task-space gaits: hip, torso and swing-foot trajectories turned into joint motion by inverse kinematics.

The pattern generators (:mod:`reference.lipm`, :mod:`reference.cubic`) plan the hip centre and the swing
ankle in Cartesian space; this module solves the inverse kinematics of every robot (Al-Shuka et al.
2019, Remark 1-8; Cuevas et al. 2004, section 3.4) and wraps the joint motion as a
:class:`~reference.gait.ReferenceGait`.

Frames. Targets are written in the *stance ground frame* G: origin at the stance ankle projected on
the ground, x forward, y left, z up (the papers' sagittal x, z). The dynamics' stance frame R0 (x0 up,
y0 to the right, z0 forward, origin at the stance toe) is G turned and shifted.

Tasks imposed, per robot, as many as its legs have joints (as :mod:`reference.optimal.geometry`):

* planar7 (3-joint legs): hip centre (forward, up), torso pitch, swing-foot tip (forward, up), pitch;
* Dany Walker (5-joint legs, no hip yaw): hip centre (3), torso roll and pitch, swing-foot tip (3),
  its roll and pitch (the yaws follow);
* SPEJBL (6-joint legs): hip centre, torso orientation, swing-foot pose (all six each).

The swing foot is given by its ankle point and its pitch phi about the lateral axis (positive: toe
down); the torso stays upright. Joint rates and accelerations are exact, not differentiated numerically
from positions: qd = J^-1 xd, qdd = J^-1 (xdd - Jd qd), with Jd qd a central difference of J along qd.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .gait import ReferenceGait
from .errors import InfeasibleGaitError
from .kinematics import KinematicsError, forward_kinematics
from .pose_tasks import hip_centre_pose, layout, pose_residual_jacobian
from .robots.model import GRAVITY
from .spatial import rot_y
from .validation import check_array

# G -> R0 axes: x_G (forward) = z0, y_G (left) = -y0, z_G (up) = x0
_R0_FROM_G = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class Targets:
    """Task-space motion of a half step at K instants, in the stance ground frame G (see module doc).

    Each field has a value, its rate and its second derivative: shapes (3, K, 3) for points and (3, K)
    for angles, stacked as [value, rate, acceleration].
    """

    hip: np.ndarray
    """Hip centre (midpoint of the hip joints) [m, m/s, m/s^2]."""
    ankle: np.ndarray
    """Swing ankle point [m, m/s, m/s^2]."""
    pitch: np.ndarray
    """Swing-foot pitch about the lateral axis, toe down positive [rad, rad/s, rad/s^2]."""
    stance_pitch: np.ndarray | None = None
    """Stance-foot pitch (toe down positive) [rad, rad/s, rad/s^2] about its heel, which stays on the
    ground at (stance_pivot, 0, 0): a front foot turning flat after heel strike (Al-Shuka cases 3, 4).
    None: the stance foot is flat."""
    stance_pivot: float = 0.0
    """x of the stance heel in G [m] (used with ``stance_pitch``)."""

    def in_stance_foot(self) -> "Targets":
        """The same motion seen from the (turning) stance foot: G carried along by the stance foot, so the
        stance foot is flat in it. Points p: r = p - o about the pivot o (fixed), rel = R^T r,
        rel' = R^T (v - w x r), rel'' = R^T (a - wd x r - 2 w x v + w x (w x r)); angles minus the
        stance pitch (all rotations are about the same lateral axis)."""
        if self.stance_pitch is None:
            return self
        th, thd, thdd = self.stance_pitch
        c, s = np.cos(th), np.sin(th)
        K = th.shape
        R = np.zeros(K + (3, 3))  # rotation by th about y_G (left): x -> (c, 0, -s)
        R[..., 0, 0], R[..., 0, 2], R[..., 1, 1], R[..., 2, 0], R[..., 2, 2] = c, s, 1.0, -s, c
        w = np.zeros(K + (3,))
        wd = np.zeros(K + (3,))
        w[..., 1], wd[..., 1] = thd, thdd
        o = np.array([self.stance_pivot, 0.0, 0.0])

        def carried(point):
            r, v, a = point[0] - o, point[1], point[2]
            RT = np.swapaxes(R, -1, -2)
            rel = np.einsum("...ab,...b->...a", RT, r) + o
            rel_v = np.einsum("...ab,...b->...a", RT, v - np.cross(w, r))
            rel_a = np.einsum("...ab,...b->...a", RT, a - np.cross(wd, r) - 2 * np.cross(w, v)
                              + np.cross(w, np.cross(w, r)))
            return np.stack([rel, rel_v, rel_a])

        torso = -self.stance_pitch if self.torso_pitch is None else self.torso_pitch - self.stance_pitch
        return Targets(carried(self.hip), carried(self.ankle), self.pitch - self.stance_pitch, None, 0.0, torso)

    torso_pitch: np.ndarray | None = None
    """Torso pitch from upright, forward positive, in G [rad, rad/s, rad/s^2]; None: upright."""


@dataclass(frozen=True)
class _Geometry:
    R0_from_G: np.ndarray
    G_origin_in_R0: np.ndarray
    tip_from_ankle_in_G: np.ndarray
    R_torso0: np.ndarray
    R_tip0: np.ndarray
    leg_points: tuple
    """((hip, knee, ankle) frame indices of the stance leg, of the swing leg)."""


def pitch_joint(robot, word: str, stance: bool = True) -> int:
    """Index of the stance (right, in the stance convention) or swing leg's ``word`` ("hip", "knee",
    "ankle") pitch joint — the one about the lateral axis, not a roll or yaw joint."""
    side = "r_" if stance else "l_"
    for i, name in enumerate(robot.joint_names):
        if name.startswith(side) and word in name and "roll" not in name and "yaw" not in name:
            return i
    raise ValueError(f"robot {robot.name} has no {side}{word} pitch joint")


@lru_cache(maxsize=None)
def _geometry(robot) -> _Geometry:
    F = forward_kinematics(robot, np.zeros(robot.n_joints))
    origin = F[1, :3, 3].copy()
    origin[0] = 0.0  # the stance ankle's ground projection
    tip0 = F[-1] @ robot.swing_foot_frame
    tip_from_ankle = _R0_FROM_G.T @ (tip0[:3, 3] - F[-1, :3, 3])
    # joint j (0-based) turns about the z axis of frame j + 1
    stance = tuple(pitch_joint(robot, word, stance=True) + 1 for word in ("hip", "knee", "ankle"))
    swing = (pitch_joint(robot, "hip", stance=False) + 1, pitch_joint(robot, "knee", stance=False) + 1, robot.n_joints)
    return _Geometry(_R0_FROM_G, origin, tip_from_ankle, F[robot.torso_link, :3, :3].copy(), tip0[:3, :3].copy(),
                     (stance, swing))


def _pitch_rotation_in_R0(phi):
    """Rotation by phi about G's left axis, in R0 axes: about -y0."""
    return rot_y(-np.asarray(phi, dtype=float))


def _desired(robot, targets: Targets):
    """Hip centre, torso orientation, swing-tip pose and their velocities/accelerations in R0."""
    geo = _geometry(robot)
    targets = targets.in_stance_foot()
    R = geo.R0_from_G
    hip = targets.hip @ R.T
    hip[0] += geo.G_origin_in_R0
    ankle = targets.ankle @ R.T
    ankle[0] += geo.G_origin_in_R0
    phi, phid, phidd = targets.pitch
    Rp = _pitch_rotation_in_R0(phi)  # (K, 3, 3)
    r = Rp @ (R @ geo.tip_from_ankle_in_G)  # tip - ankle, R0
    axis = np.array([0.0, -1.0, 0.0])  # G's left axis in R0
    w = phid[:, None] * axis
    wd = phidd[:, None] * axis
    tip = ankle[0] + r
    tip_v = ankle[1] + np.cross(w, r)
    tip_a = ankle[2] + np.cross(wd, r) + np.cross(w, np.cross(w, r))
    R_tip = Rp @ geo.R_tip0
    K = phi.shape[0]
    if targets.torso_pitch is None:
        R_torso = np.broadcast_to(geo.R_torso0, (K, 3, 3))
        torso_w = np.zeros((2, K, 3))
    else:
        R_torso = _pitch_rotation_in_R0(targets.torso_pitch[0]) @ geo.R_torso0
        torso_w = targets.torso_pitch[1:, :, None] * axis
    return dict(hip=hip, R_torso=R_torso, tip=np.stack([tip, tip_v, tip_a]), R_tip=R_tip,
                torso_w=torso_w, tip_w=np.stack([w, wd]))


def _pose_targets(des):
    """The pose-task targets of :func:`reference.pose_tasks.pose_residual_jacobian` from :func:`_desired`."""
    return des["hip"][0], des["R_torso"], des["tip"][0], des["R_tip"]


def _task_rates(robot, des, order):
    lay = layout(robot)
    pos, rot = list(lay.position_components), list(lay.rotation_components)
    return np.concatenate([des["hip"][order][:, pos], des["torso_w"][order - 1][:, rot],
                           des["tip"][order][:, pos], des["tip_w"][order - 1][:, rot]], axis=1)


def solve_inverse_kinematics(robot, targets: Targets, q_guess, tol: float = 1e-10, max_iter: int = 50,
                             rates: bool = True):
    """Joint motion (q, qd, qdd), each (K, n) in the stance convention, for the task motion ``targets``
    (qd, qdd None unless ``rates``).

    Damped Newton iterations on all K instants at once from ``q_guess`` ((n,) or (K, n) [rad]).

    Raises:
        KinematicsError: where the pose error stays above ``tol`` [m, rad] — the target is out of the
            legs' reach (a straight, singular knee; eqs 1-44/1-45) — naming the worst instant.
    """
    des = _desired(robot, targets)
    K = des["hip"].shape[1]
    q = np.array(q_guess, dtype=float).reshape(-1, robot.n_joints)
    q = np.repeat(q, K, axis=0) if q.shape[0] == 1 else q.copy()
    n = robot.n_joints
    for _ in range(max_iter):
        r, J = pose_residual_jacobian(robot, q, _pose_targets(des))
        err = np.abs(r).max(axis=1)
        if err.max() <= tol:
            break
        lam = 1e-12 + 1e-3 * np.minimum(err, 1.0) ** 2
        JT = np.swapaxes(J, 1, 2)
        step = -np.linalg.solve(JT @ J + lam[:, None, None] * np.eye(n), JT @ r[..., None])[..., 0]
        q += step * np.minimum(1.0, 0.3 / np.maximum(np.abs(step).max(axis=1), 1e-300))[:, None]
    else:
        r, J = pose_residual_jacobian(robot, q, _pose_targets(des))
        err = np.abs(r).max(axis=1)
    if err.max() > tol:
        i = int(np.argmax(err))
        cos_knee = knee_cosine(robot, targets)[i]
        raise KinematicsError(f"inverse kinematics: pose error {err[i]:.3g} > tol {tol:.3g} at sample {i} (hip "
                              f"{targets.hip[0, i].round(4).tolist()} m, swing ankle {targets.ankle[0, i].round(4).tolist()} "
                              f"m in the stance ground frame); knee cosines (eq 1-44) {cos_knee.round(4).tolist()}: the "
                              "legs cannot reach (eq 1-45 needs -1 < cos < 1)")
    if not rates:
        return q, None, None
    qd = np.linalg.solve(J, _task_rates(robot, des, 1)[..., None])[..., 0]
    eps = 1e-6
    _, Jp = pose_residual_jacobian(robot, q + eps * qd)
    _, Jm = pose_residual_jacobian(robot, q - eps * qd)
    Jd_qd = ((Jp - Jm) @ qd[..., None])[..., 0] / (2 * eps)
    qdd = np.linalg.solve(J, (_task_rates(robot, des, 2) - Jd_qd)[..., None])[..., 0]
    return q, qd, qdd


def knee_cosine(robot, targets: Targets) -> np.ndarray:
    """cos Omega of each leg (K, 2) = (Q1^2 + Q2^2 - D^2) / (2 Q1 Q2) (Al-Shuka eq 1-44 with thigh Q1 and
    shank Q2), D the hip-joint-to-ankle distance the targets ask for. Eq 1-45: the knee is regular only
    for -1 < cos Omega < 1; cos Omega -> -1 is the straight, singular knee."""
    geo = _geometry(robot)
    targets = targets.in_stance_foot()
    F = forward_kinematics(robot, np.zeros(robot.n_joints))
    centre0, _ = hip_centre_pose(robot, F[None])
    des = _desired(robot, targets)
    swing_ankle = des["tip"][0] - np.einsum("kab,b->ka", _pitch_rotation_in_R0(targets.pitch[0]),
                                            geo.R0_from_G @ geo.tip_from_ankle_in_G)
    out = []
    for leg, ankle in zip(geo.leg_points, (np.broadcast_to(F[1, :3, 3], swing_ankle.shape), swing_ankle)):
        h, k, a = (F[i, :3, 3] for i in leg)
        Q1, Q2 = np.linalg.norm(h - k), np.linalg.norm(k - a)
        # the hip joint keeps its offset from the hip centre in the torso (turned with it)
        hip = des["hip"][0] + np.einsum("kab,b->ka", des["R_torso"] @ geo.R_torso0.T, h - centre0[0])
        D2 = np.sum((hip - ankle) ** 2, axis=-1)
        out.append((Q1 ** 2 + Q2 ** 2 - D2) / (2 * Q1 * Q2))
    return np.stack(out, axis=-1)


# ---------------------------------------------------------------------------- quintic Hermite table
def _hermite(tau, knots, Q, QD, QDD):
    """C2 quintic Hermite interpolation of (q, qd, qdd) tabulated at uniform ``knots``."""
    h = knots[1] - knots[0]
    flat = np.ravel(tau)
    i = np.clip(((flat - knots[0]) / h).astype(np.int64), 0, len(knots) - 2)
    s = ((flat - knots[i]) / h)[:, None]
    p0, v0, a0 = Q[i], QD[i] * h, QDD[i] * h * h
    p1, v1, a1 = Q[i + 1], QD[i + 1] * h, QDD[i + 1] * h * h
    # p(s) = sum c_j s^j with p, p', p'' matching both ends
    c0, c1, c2 = p0, v0, a0 / 2
    c3 = 10 * (p1 - p0) - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1
    c4 = -15 * (p1 - p0) + 8 * v0 + 7 * v1 + 1.5 * a0 - a1
    c5 = 6 * (p1 - p0) - 3 * v0 - 3 * v1 - 0.5 * a0 + 0.5 * a1
    q = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    qd = (c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))) / h
    qdd = (2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))) / (h * h)
    shape = np.shape(tau) + (Q.shape[1],)
    return q.reshape(shape), qd.reshape(shape), qdd.reshape(shape)


@dataclass(frozen=True)
class LegGeometry:
    """What the pattern generators need of a robot's legs [m], from its standing pose."""

    ankle_height: float
    """The ankle joint above the sole."""
    width: float
    """Lateral distance between the ankles."""
    toe_to_ankle: float
    """l7a (Al-Shuka eq 1-29): the ankle behind the toe."""
    heel_to_ankle: float
    """l7b = l7 - l7a: the ankle in front of the heel."""
    leg_length: float
    """The straight-leg height of the hip centre above the ground."""


@lru_cache(maxsize=None)
def leg_geometry(robot) -> LegGeometry:
    F = forward_kinematics(robot, np.zeros(robot.n_joints))
    centre, _ = hip_centre_pose(robot, F[None])
    toe_to_ankle = float(-F[1, 2, 3])
    return LegGeometry(float(F[1, 0, 3]), float(abs(F[-1, 1, 3] - F[1, 1, 3])), toe_to_ankle,
                       float(robot.foot_length - toe_to_ankle), float(centre[0, 0]))


def flat_foot_swing(gait, tau, x, z) -> np.ndarray:
    """Swing-ankle targets (3, ..., 3) of a flat-foot walk: on its footprint (-S, W, ankle height) in the
    double support, then (x(t, k), W, ankle height + z(t, k)) over the single support, t from its start;
    x, z callables giving the k-th derivative."""
    tau = np.asarray(tau, dtype=float)
    geo = leg_geometry(gait.robot)
    Td, Ts, S = gait.double_support_duration, gait.single_support_duration, gait.step_length
    ankle = np.zeros((3,) + tau.shape + (3,))
    swing = tau >= Td
    t = np.clip(tau - Td, 0.0, Ts)
    for k in range(3):
        ankle[k, ..., 0] = np.where(swing, x(t, k), -S if k == 0 else 0.0)
        ankle[k, ..., 2] = np.where(swing, z(t, k), 0.0)
    ankle[0, ..., 2] += geo.ankle_height
    ankle[0, ..., 1] = geo.width
    return ankle


def robot_meta(robot) -> dict:
    """The robot's name and parameters, for a gait file (JSON-able)."""
    import json
    from dataclasses import asdict

    params = json.loads(json.dumps(asdict(robot.parameters), default=lambda o: list(o) if isinstance(o, tuple) else str(o)))
    return {"robot": robot.name, "robot_parameters": params}


def robot_from_meta(meta: dict, path):
    """The robot a gait file was planned for; ValueError if the current description differs from it."""
    from .robots import get_robot

    robot = get_robot(meta["robot"])
    if robot_meta(robot)["robot_parameters"] != meta.get("robot_parameters"):
        raise ValueError(f"{path} was planned for other {meta['robot']} parameters than the current description")
    return robot


class TaskSpaceGait(ReferenceGait):
    """A reference gait from task-space trajectories: the joint motion is solved by inverse kinematics
    on a uniform grid of the half step (``grid_step`` [s], default 1 ms) with exact rates and
    accelerations, and interpolated between the knots by C2 quintic Hermite polynomials.

    Subclasses provide :meth:`targets` (the task motion at half-step times) and the timing attributes,
    and call :meth:`_build_table`, which refuses (InfeasibleGaitError, every violation named) a motion
    that is not cyclic by leg exchange or leaves the joint, velocity or torque limits. In a finite
    double support (the first ``double_support_duration`` of each half step) the planned ground reaction
    is shared between the feet (:func:`_share_with_rear_foot`: the linear transition of Al-Shuka Remark
    1-10 where both CoPs can follow it); a stance foot turning about its heel (cases 3, 4) gets its base
    motion in the Newton-Euler recursion and its pose in :meth:`root_pose`.
    """

    grid_step: float = 1e-3
    settings = None
    """The planner's settings; their ``single_support``, ``double_support`` [s] and ``step_length`` [m]
    (resolved) are the gait's timing."""
    settings_class = None
    """The planner's settings dataclass (its fields are saved with the gait)."""
    file_version: int = 1

    def targets(self, tau) -> Targets:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def single_support_duration(self) -> float:
        return self.settings.single_support

    @property
    def double_support_duration(self) -> float:
        return self.settings.double_support

    @property
    def step_length(self) -> float:
        return self.settings.step_length

    def _check_reach(self, parameters: str, count: int = 201):
        """InfeasibleGaitError when a knee would have to be straight (eq 1-45: cos Omega > -1), naming the
        leg, the instant and the planner ``parameters`` (text) that ask for it."""
        tau = np.linspace(0.0, self.half_period, count)
        cos = knee_cosine(self.robot, self.targets(tau))
        i, leg = np.unravel_index(np.argmin(cos), cos.shape)
        worst = float(cos[i, leg])
        if worst <= -1.0 + 1e-4:
            which = ("stance", "swing")[leg]
            raise InfeasibleGaitError(
                f"the legs cannot reach: the {which} knee is straight (singular) at tau = {tau[i]:.3f} s with "
                f"{parameters} (eq 1-45 needs cos Omega > -1; it is {worst:.4f})",
                [("knee_singularity", worst, -1.0, f"{which} leg at tau = {tau[i]:.3f} s")])

    # ------------------------------------------------------------------ persistence
    def save(self, path) -> None:
        """The planner's settings and the robot's parameters, as JSON in an .npz (the gait is re-planned
        when loaded, in 20-40 ms)."""
        import json
        from dataclasses import asdict
        from pathlib import Path

        meta = {"version": self.file_version, "planner": self.planner, **robot_meta(self.robot),
                "settings": asdict(self.settings)}
        with open(Path(path), "wb") as fh:
            np.savez(fh, meta=np.array(json.dumps(meta)))

    @classmethod
    def _settings_for_load(cls, settings: dict) -> dict:
        return settings

    @classmethod
    def load(cls, path):
        """The gait saved by :meth:`save`; ValueError for another planner's file or other robot parameters."""
        import json
        from pathlib import Path

        with np.load(Path(path), allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
        if meta.get("planner") != cls.planner or meta.get("version") != cls.file_version:
            raise ValueError(f"{path} is not a version-{cls.file_version} {cls.planner} gait file")
        robot = robot_from_meta(meta, path)
        return cls(robot, cls.settings_class(**cls._settings_for_load(dict(meta["settings"]))))

    def _build_table(self, q_guess, check_limits: bool = True):
        probe = self.targets(np.zeros(1))  # does the stance foot turn (cases 3, 4), and about which heel
        self._stance_turns, self._stance_pivot = probe.stance_pitch is not None, probe.stance_pivot
        T = self.half_period
        count = max(int(np.ceil(T / self.grid_step)), 4)
        knots = np.linspace(0.0, T, count + 1)
        coarse = knots[:: max(count // 40, 1)]
        if coarse[-1] != knots[-1]:
            coarse = np.append(coarse, knots[-1])
        # continuation: a coarse grid from the guess, then the fine grid from the coarse solution
        qc, _, _ = solve_inverse_kinematics(self.robot, self.targets(coarse), q_guess, rates=False)
        guess = np.stack([np.interp(knots, coarse, qc[:, j]) for j in range(self.robot.n_joints)], axis=1)
        self._knots = knots
        self._table = solve_inverse_kinematics(self.robot, self.targets(knots), guess)
        violations = self._cyclicity_violations() + (self.limit_violations() if check_limits else [])
        if violations:
            listed = "; ".join(f"{name}: {value:.4g} against {bound:.4g} ({where})"
                               for name, value, bound, where in violations)
            raise InfeasibleGaitError(f"the planned {self.planner} gait of {self.robot.name} violates {listed}",
                                      violations)

    landing_impact: bool = False
    """True when the swing foot lands with velocity (the joint rates jump at the leg exchange)."""

    def _cyclicity_violations(self):
        """The joint motion must be cyclic by leg exchange: q(T) = E q(0), and its rates unless the
        landing is an impact."""
        E = np.asarray(self.robot.leg_exchange, dtype=float)
        q, qd, _ = self._table
        jump = np.abs(q[-1] - E @ q[0]).max()
        if not self.landing_impact:
            jump = max(jump, np.abs(qd[-1] - E @ qd[0]).max() * self.grid_step)
        return [("cyclicity", float(jump), 1e-7, "|q(T) - E q(0)| [rad]")] if jump > 1e-7 else []

    def limit_violations(self) -> list:
        """(constraint, worst value, bound, joint) for each of the joint, velocity and torque limits the
        planned motion exceeds over the cycle (the stance-convention half step and its mirror image E q);
        empty when it keeps them all."""
        robot = self.robot
        E = np.asarray(robot.leg_exchange, dtype=float)
        q, qd, _ = self._table
        violations = []
        tau_check = np.linspace(0.0, self.half_period, 241)
        torques = self.half_step_dynamics(tau_check)[0]
        names = robot.joint_names
        for label, values, low, high in (
                ("joint_limit", q, robot.lower_limits, robot.upper_limits),
                ("velocity_limit", qd, -robot.velocity_limits, robot.velocity_limits),
                ("torque_limit", torques, -robot.torque_limits, robot.torque_limits)):
            for side in (values, values @ E.T):  # right stance, then the left stance's physical values
                excess = np.maximum(side - high, low - side)
                i, j = np.unravel_index(np.argmax(excess), excess.shape)
                if excess[i, j] > 1e-9:
                    violations.append((label, float(side[i, j]), float(high[j] if side[i, j] > high[j] else low[j]),
                                       f"{names[j]}"))
                    break
        return violations

    def half_step(self, tau):
        tau = check_array(tau, "tau")
        return _hermite(np.clip(tau, 0.0, self.half_period), self._knots, *self._table)

    def end_configuration(self):
        return self._table[0][-1].copy()

    def rear_foot_share(self, tau) -> np.ndarray:
        return self._dynamics(tau)[2]

    def rear_foot_reaction(self, tau):
        """The planned ground force on the rear foot (..., 3) [N] and its point of application (..., 3)
        [m], both in the stance frame R0 (zero outside the double support)."""
        return self._dynamics(tau)[3:]

    def half_step_dynamics(self, tau):
        return self._dynamics(tau)[:2]

    # ------------------------------------------------------------------ the turning stance foot
    def stance_pitch(self, tau) -> np.ndarray:
        """(3, ...) stance-foot pitch about its heel, rate, acceleration [rad, rad/s, rad/s^2] (0: flat)."""
        if not self._stance_turns:
            return np.zeros((3,) + np.shape(tau))
        t = self.targets(np.atleast_1d(np.asarray(tau, dtype=float)).ravel())
        return t.stance_pitch.reshape((3,) + np.shape(tau))

    def _stance_frame(self, tau):
        """Pose (K, 4, 4) of R0 in the ground frame G of the flat footprint, and the base motion (K, 6),
        (K, 6) of R0 [v; w], [a; wd] in R0 axes, for flattened tau."""
        geo = _geometry(self.robot)
        th, thd, thdd = self.stance_pitch(np.ravel(tau))
        K = th.shape[0]
        o = np.array([self._stance_pivot, 0.0, 0.0])
        R = np.zeros((K, 3, 3))
        c, s = np.cos(th), np.sin(th)
        R[:, 0, 0], R[:, 0, 2], R[:, 1, 1], R[:, 2, 0], R[:, 2, 2] = c, s, 1.0, -s, c
        # the flat R0 in G: axes R0_from_G^T, origin at the toe
        flat_R = geo.R0_from_G.T
        flat_o = -flat_R @ geo.G_origin_in_R0
        T = np.zeros((K, 4, 4))
        T[:, :3, :3] = R @ flat_R
        T[:, :3, 3] = o + np.einsum("kab,b->ka", R, flat_o - o)
        T[:, 3, 3] = 1.0
        # base twist and acceleration of O_0 (the toe), in R0 axes
        wG = np.zeros((K, 3))
        wdG = np.zeros((K, 3))
        wG[:, 1], wdG[:, 1] = thd, thdd
        r = T[:, :3, 3] - o
        vG = np.cross(wG, r)
        aG = np.cross(wdG, r) + np.cross(wG, vG)
        RT = np.swapaxes(T[:, :3, :3], 1, 2)
        to_R0 = lambda v: np.einsum("kab,kb->ka", RT, v)  # noqa: E731
        gravity = to_R0(np.broadcast_to([0.0, 0.0, -GRAVITY], (K, 3)))
        velocity = np.concatenate([to_R0(vG), to_R0(wG)], axis=1)
        acceleration = np.concatenate([to_R0(aG) - gravity, to_R0(wdG)], axis=1)  # gravity folded in (eq 2)
        return T, velocity, acceleration

    def _dynamics(self, tau):
        from .dynamics.newton_euler import backward_pass, link_motion, link_wrenches

        tau = check_array(tau, "tau")
        n, robot = self.robot.n_joints, self.robot
        q, qd, qdd = (a.reshape(-1, n) for a in self.half_step(tau))
        T, velocity, acceleration = self._stance_frame(tau)
        motion = link_motion(robot, q, qd, qdd, velocity, acceleration, gravity=False)
        force, moment = link_wrenches(robot, motion)
        total_tau, wrench = backward_pass(robot, motion, force, moment)
        Td = self.double_support_duration
        flat = np.ravel(tau)
        share = np.zeros(flat.shape)
        f_rear, point = np.zeros((flat.size, 3)), np.zeros((flat.size, 3))
        if Td > 0.0 and np.any(flat < Td):
            ramp = np.where(flat < Td, np.clip(1.0 - flat / Td, 0.0, 1.0), 0.0)  # the rear foot's, Remark 1-10
            force, moment, share, f_rear, point = _share_with_rear_foot(robot, motion, wrench, ramp, force, moment, T)
            total_tau, wrench = backward_pass(robot, motion, force, moment)
        shape = np.shape(tau)  # the full 6-D wrench, also for a planar robot (as the optimal gait's)
        return (total_tau.reshape(shape + (n,)), wrench.reshape(shape + wrench.shape[-1:]), share.reshape(shape),
                f_rear.reshape(shape + (3,)), point.reshape(shape + (3,)))

    def total_zmp(self, tau) -> np.ndarray:
        """The multibody ZMP (..., 2) = (x, y) on the ground of G [m]: where the total ground reaction the
        planned motion needs (both feet together) has no horizontal moment (Cuevas eqs 8-9)."""
        from .dynamics.newton_euler import _inverse_dynamics_flat

        tau = check_array(tau, "tau")
        n = self.robot.n_joints
        q, qd, qdd = (a.reshape(-1, n) for a in self.half_step(tau))
        T, velocity, acceleration = self._stance_frame(tau)
        _, wrench = _inverse_dynamics_flat(self.robot, q, qd, qdd, velocity, acceleration, gravity=False)
        p = _zmp_on_ground(T, wrench)
        return p.reshape(np.shape(tau) + (2,))

    def contact_points(self, tau):
        """Sole corners on the ground (|height| <= 1 um) at each half-step time: a list of (m, 2) arrays of
        (x, y) in G — the support polygon's vertices (eq 1-46)."""
        tau = check_array(tau, "tau")
        robot = self.robot
        corners = np.c_[np.asarray(robot.sole_corners(), dtype=float), np.ones(4)]
        q, _, _ = self.half_step(np.ravel(tau))
        T, _, _ = self._stance_frame(tau)
        tips = forward_kinematics(robot, q)[:, -1] @ robot.swing_foot_frame
        out = []
        for Tk, tip in zip(T, tips):
            pts = np.concatenate([(Tk @ corners.T).T, (Tk @ tip @ corners.T).T])[:, :3]
            out.append(pts[np.abs(pts[:, 2]) <= 1e-6, :2])
        return out

    def _compute_footprint_transforms(self):
        """Footprints of flat feet. A foot that lands on its heel (cases 3, 4) is not flat at the end of
        the half step, so the footprints come from the flat configuration it turns into: the same hip,
        the swing foot flat on its next footprint (the heel where it landed)."""
        if not np.any(self.stance_pitch(np.array([0.0]))):
            return super()._compute_footprint_transforms()
        t = self.targets(np.array([self.half_period]))
        heel = t.ankle[0, 0] + _flat_heel_offset(self, t.pitch[0, 0])  # where the landing heel is
        ankle = np.zeros_like(t.ankle)
        ankle[0, 0] = heel - _flat_heel_offset(self, 0.0)  # the ankle once the foot is flat about it
        flat = Targets(t.hip, ankle, np.zeros((3, 1)))
        q_flat, _, _ = solve_inverse_kinematics(self.robot, flat, self._table[0][-1])
        return super()._compute_footprint_transforms(q_flat[0])

    def root_pose(self, t, q=None):
        """As :meth:`ReferenceGait.root_pose`, with the stance foot turned about its heel on its footprint
        while it rotates flat (cases 3, 4)."""
        base = super().root_pose(t, q)
        k, tau = self._split(t)
        th = self.stance_pitch(np.ravel(tau))[0]
        if not np.any(th):
            return base
        flat_k, flat_base = np.ravel(k), base.reshape(-1, 4, 4)
        heel = np.array([0.0, 0.0, -self.robot.foot_length, 1.0])  # in R0 and in the left tip frame alike
        out = flat_base.copy()
        for i in np.flatnonzero(th):
            F = self.footprint(int(flat_k[i]))
            pivot = (F @ heel)[:3]
            # toe down positive: about the footprint's left axis, up x forward (its z axis is forward)
            left = np.cross([0.0, 0.0, 1.0], F[:3, 2])
            left /= np.linalg.norm(left)
            S = np.eye(4)
            S[:3, :3] = _rotation_about(left, th[i])
            S[:3, 3] = pivot - S[:3, :3] @ pivot
            out[i] = S @ flat_base[i]
        return out.reshape(base.shape)


def _rotation_about(axis, angle):
    """Rodrigues: rotation by ``angle`` [rad] about the unit ``axis`` (3,)."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def _flat_heel_offset(gait, pitch):
    """Heel minus ankle (3,) in G for a foot pitched by ``pitch`` (toe down positive) [m]."""
    geo = _geometry(gait.robot)
    F = forward_kinematics(gait.robot, np.zeros(gait.robot.n_joints))
    heel_R0 = np.array([0.0, F[1, 1, 3], -gait.robot.foot_length]) - F[1, :3, 3]  # the stance foot, flat
    heel_G = geo.R0_from_G.T @ heel_R0
    c, s = np.cos(pitch), np.sin(pitch)
    R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return R @ heel_G


def _zmp_on_ground(T, wrench):
    """(K, 2) ZMP on the ground z = 0 of G from the wrench (K, 6) at O_0 in R0 axes, R0 posed by T."""
    R, o = T[:, :3, :3], T[:, :3, 3]
    F = np.einsum("kab,kb->ka", R, wrench[:, :3])
    M = np.einsum("kab,kb->ka", R, wrench[:, 3:])
    # M_p = M + (o - p) x F with horizontal components zero, p = (px, py, 0)
    px = o[:, 0] - (M[:, 1] + o[:, 2] * F[:, 0]) / F[:, 2]
    py = o[:, 1] + (M[:, 0] - o[:, 2] * F[:, 1]) / F[:, 2]
    return np.stack([px, py], axis=-1)


SOLE_INSET = 0.25
"""Fraction of the sole's extent the double-support split keeps each CoP inside its edges, where it can."""


def _feasible_shares(p, rear, front, coords):
    """The interval [lo, hi] of rear shares r for which p = r p_r + (1 - r) p_f with p_r, p_f in their
    boxes (lo, hi) — per coordinate c: r lo_r + (1 - r) lo_f <= p_c <= r hi_r + (1 - r) hi_f, linear in r.
    Empty (lo > hi) where no share can do it."""
    K = len(p)
    lo, hi = np.zeros(K), np.ones(K)
    for c in coords:
        # r (lo_r - lo_f) <= p - lo_f   and   r (hi_r - hi_f) >= p - hi_f
        for a, b, upper_if_positive in ((rear[0][:, c] - front[0][:, c], p[:, c] - front[0][:, c], True),
                                        (rear[1][:, c] - front[1][:, c], p[:, c] - front[1][:, c], False)):
            flat = np.abs(a) < 1e-12
            with np.errstate(divide="ignore", invalid="ignore"):
                bound = np.where(flat, 0.0, b / np.where(flat, 1.0, a))
            as_upper = (a > 0) == upper_if_positive
            hi = np.where(~flat & as_upper, np.minimum(hi, bound), hi)
            lo = np.where(~flat & ~as_upper, np.maximum(lo, bound), lo)
            violated = flat & ((b < 0) if upper_if_positive else (b > 0))
            lo, hi = np.where(violated, 1.0, lo), np.where(violated, 0.0, hi)
    return lo, hi


def _share_with_rear_foot(robot, motion, wrench, ramp, force, moment, T):
    """Link wrenches with the rear foot's ground reaction taken off the last link.

    The rear foot carries the share r of the total force F at a point p_r of its contact with the ground,
    the stance foot 1 - r at p_f of its own, r p_r + (1 - r) p_f being the total ZMP p (ground frame G).
    r follows the linear ramp of Remark 1-10 where both CoPs stay on their contacts, the stance foot's a
    quarter of its contact's extent inside the edges (a stance foot whose planned CoP sits on its heel
    turns over at the slightest error: its ankle is the compliant one); elsewhere r moves to the nearest
    share that allows it, or failing that the nearest that keeps both CoPs on their contacts at all. Where even that is impossible the ZMP is outside the support
    polygon — the plan cannot be executed there, which :func:`reference.lipm.compensation.zmp_check`
    reports — and the ramp is kept. p_r is the feasible point nearest p.
    """
    K = len(ramp)
    p = _zmp_on_ground(T, wrench)
    corners = np.c_[np.asarray(robot.sole_corners(), dtype=float), np.ones(4)]
    R_last, O_last = motion.R[:, -1], motion.origin[:, -1]
    tip = np.zeros((K, 4, 4))
    tip[:, :3, :3], tip[:, :3, 3], tip[:, 3, 3] = R_last, O_last, 1.0
    tip = T @ tip @ robot.swing_foot_frame
    boxes = []
    for pose in (T, tip):
        pts = np.einsum("kab,cb->kca", pose, corners)[..., :3]
        on = np.abs(pts[..., 2]) <= 1e-6
        on |= ~on.any(axis=1, keepdims=True)  # a foot in the air (no share: ramp 0 there) keeps its sole
        xy = np.where(on[..., None], pts[..., :2], np.nan)
        boxes.append((np.nanmin(xy, axis=1), np.nanmax(xy, axis=1)))
    front, rear = boxes
    coords = (0,) if robot.planar else (0, 1)

    def shrunk(box):
        inset = SOLE_INSET * (box[1] - box[0])
        return box[0] + inset, box[1] - inset

    # the inset is asked of the stance foot only: its ankle is the compliant one, and the rear foot
    # carries everything at the start (as the stance foot did in single support, edge to edge)
    lo, hi = _feasible_shares(p, rear, shrunk(front), coords)
    inner = lo <= hi
    lo_full, hi_full = _feasible_shares(p, rear, front, coords)
    lo, hi = np.where(inner, lo, lo_full), np.where(inner, hi, hi_full)
    feasible = lo <= hi
    share = np.where((ramp > 0) & feasible, np.clip(ramp, lo, hi), ramp)
    r_box = rear
    f_box = tuple(np.where(inner[:, None], a, b) for a, b in zip(shrunk(front), front))
    point = np.zeros((K, 3))
    for c in coords:
        pr = np.clip(p[:, c], r_box[0][:, c], r_box[1][:, c])
        with np.errstate(divide="ignore", invalid="ignore"):
            a = (p[:, c] - (1 - share) * f_box[1][:, c]) / share  # p_f <= hi_f  <=>  p_r >= a
            b = (p[:, c] - (1 - share) * f_box[0][:, c]) / share  # p_f >= lo_f  <=>  p_r <= b
        use = (share > 0) & feasible
        pr = np.where(use, np.clip(np.clip(pr, np.where(use, a, -np.inf), np.where(use, b, np.inf)),
                                   r_box[0][:, c], r_box[1][:, c]), pr)
        point[:, c] = pr
    if robot.planar:
        point[:, 1] = tip[:, 1, 3]
    # to R0: the rear foot's force and its point
    RT = np.swapaxes(T[:, :3, :3], 1, 2)
    F_R0 = wrench[:, :3]
    point_R0 = np.einsum("kab,kb->ka", RT, point - T[:, :3, 3])
    f_rear = share[:, None] * F_R0
    force, moment = force.copy(), moment.copy()
    force[:, -1] -= f_rear
    moment[:, -1] -= np.cross(point_R0 - motion.com[:, -1], f_rear)
    return force, moment, share, f_rear, point_R0
