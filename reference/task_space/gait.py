"""The task-space gait: a reference gait whose joint motion is the inverse kinematics of task-space
trajectories, tabulated on a fine grid of the half step and interpolated by quintic Hermite polynomials,
with its dynamics (a finite double support shares the load; a stance foot may turn about its heel)."""
from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..dynamics.newton_euler import _inverse_dynamics_flat, backward_pass, link_motion, link_wrenches
from ..errors import InfeasibleGaitError
from ..gait import ReferenceGait
from ..kinematics import forward_kinematics
from ..robots import get_robot
from ..robots.model import GRAVITY
from ..validation import check_array
from .frames import task_frames
from .hermite import quintic_hermite
from .ik import knee_cosine, solve_inverse_kinematics
from .load_split import share_with_rear_foot, zmp_on_ground
from .targets import Targets


def robot_meta(robot) -> dict:
    """The robot's name and parameters, for a gait file (JSON-able)."""
    params = json.loads(json.dumps(asdict(robot.parameters),
                                   default=lambda o: list(o) if isinstance(o, tuple) else str(o)))
    return {"robot": robot.name, "robot_parameters": params}


def robot_from_meta(meta: dict, path):
    """The robot a gait file was planned for; ValueError if the current description differs from it."""
    robot = get_robot(meta["robot"])
    if robot_meta(robot)["robot_parameters"] != meta.get("robot_parameters"):
        raise ValueError(f"{path} was planned for other {meta['robot']} parameters than the current description")
    return robot


TURNING = 1e-9
"""[rad] a foot pitched by more than this is turning about an edge (:meth:`TaskSpaceGait.pivot_twists`)."""


class TaskSpaceGait(ReferenceGait):
    """A reference gait from task-space trajectories: the joint motion is solved by inverse kinematics
    on a uniform grid of the half step (``grid_step`` [s], default 1 ms) with exact rates and
    accelerations, and interpolated between the knots by C2 quintic Hermite polynomials.

    Subclasses provide :meth:`targets` (the task motion at half-step times) and the timing attributes,
    and call :meth:`_build_table`, which refuses (InfeasibleGaitError, every violation named) a motion
    that is not cyclic by leg exchange or leaves the joint, velocity or torque limits. In a finite
    double support (the first ``double_support_duration`` of each half step) the planned ground reaction
    is shared between the feet (:func:`share_with_rear_foot`: the linear transition of Al-Shuka Remark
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

    def targets(self, t_step) -> Targets:  # pragma: no cover - abstract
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
        t_step = np.linspace(0.0, self.half_period, count)
        cos = knee_cosine(self.robot, self.targets(t_step))
        i, leg = np.unravel_index(np.argmin(cos), cos.shape)
        worst = float(cos[i, leg])
        if worst <= -1.0 + 1e-4:
            which = ("stance", "swing")[leg]
            raise InfeasibleGaitError(
                f"the legs cannot reach: the {which} knee is straight (singular) at t_step = {t_step[i]:.3f} s with "
                f"{parameters} (eq 1-45 needs cos Omega > -1; it is {worst:.4f})",
                [("knee_singularity", worst, -1.0, f"{which} leg at t_step = {t_step[i]:.3f} s")])

    # ------------------------------------------------------------------ persistence
    def save(self, path) -> None:
        """The planner's settings and the robot's parameters, as JSON in an .npz (the gait is re-planned
        when loaded, in 20-40 ms)."""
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
        t_check = np.linspace(0.0, self.half_period, 241)
        torques = self.half_step_dynamics(t_check)[0]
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

    def half_step(self, t_step):
        t_step = check_array(t_step, "t_step")
        return quintic_hermite(np.clip(t_step, 0.0, self.half_period), self._knots, *self._table)

    def end_configuration(self):
        return self._table[0][-1].copy()

    def rear_foot_share(self, t_step) -> np.ndarray:
        return self._dynamics(t_step)[2]

    def rear_foot_reaction(self, t_step):
        """The planned ground force on the rear foot (..., 3) [N] and its point of application (..., 3)
        [m], both in the stance frame R0 (zero outside the double support)."""
        return self._dynamics(t_step)[3:]

    def half_step_dynamics(self, t_step):
        return self._dynamics(t_step)[:2]

    # ------------------------------------------------------------------ the turning stance foot
    def stance_pitch(self, t_step) -> np.ndarray:
        """(3, ...) stance-foot pitch about its heel, rate, acceleration [rad, rad/s, rad/s^2] (0: flat)."""
        if not self._stance_turns:
            return np.zeros((3,) + np.shape(t_step))
        t = self.targets(np.atleast_1d(np.asarray(t_step, dtype=float)).ravel())
        return t.stance_pitch.reshape((3,) + np.shape(t_step))

    def pivot_twists(self, t_step):
        """The base twists [v; w] (K, 6) of R0, in R0 axes, per unit rate of a stance foot turning (1 rad/s)
        about its heel (``front``) and of the rear foot turning about its toe (``rear``, for the model
        rooted at the rear foot: R0's origin is the toe, so v = 0), with the masks (K,) of the half-step
        times t_step [s] at which each turns (Al-Shuka cases 3 and 4: the front foot flat after heel
        strike, the rear foot's toe-off, both in the double support). Returns (front, front_turns, rear,
        rear_turns)."""
        flat = np.ravel(np.asarray(t_step, dtype=float))
        T, _, _ = self._stance_frame(flat)
        axis_in_G = np.array([0.0, 1.0, 0.0])
        RT = np.swapaxes(T[:, :3, :3], 1, 2)
        r = T[:, :3, 3] - np.array([self._stance_pivot, 0.0, 0.0])  # O_0 about the heel, in G
        front = np.concatenate([np.einsum("kab,kb->ka", RT, np.cross(axis_in_G, r)),
                                np.einsum("kab,b->ka", RT, axis_in_G)], axis=1)
        # turning: pitched by more than float noise (the foot-angle polynomials end at pi - pi)
        front_turns = np.abs(self.stance_pitch(flat)[0]) > TURNING  # (0 where the stance foot stays flat)
        rear = np.zeros((flat.shape[0], 6))
        rear[:, 3:] = task_frames(self.robot).R0_from_G @ axis_in_G
        rear_turns = (np.abs(self.targets(flat).pitch[0]) > TURNING) & (flat < self.double_support_duration)
        return front, front_turns, rear, rear_turns

    def _stance_frame(self, t_step):
        """Pose (K, 4, 4) of R0 in the ground frame G of the flat footprint, and the base motion (K, 6),
        (K, 6) of R0 [v; w], [a; wd] in R0 axes, for flattened t_step."""
        geo = task_frames(self.robot)
        th, thd, thdd = self.stance_pitch(np.ravel(t_step))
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

    def _dynamics(self, t_step):
        t_step = check_array(t_step, "t_step")
        n, robot = self.robot.n_joints, self.robot
        q, qd, qdd = (a.reshape(-1, n) for a in self.half_step(t_step))
        T, velocity, acceleration = self._stance_frame(t_step)
        motion = link_motion(robot, q, qd, qdd, velocity, acceleration, gravity=False)
        force, moment = link_wrenches(robot, motion)
        total_tau, wrench = backward_pass(robot, motion, force, moment)
        Td = self.double_support_duration
        flat = np.ravel(t_step)
        share = np.zeros(flat.shape)
        f_rear, point = np.zeros((flat.size, 3)), np.zeros((flat.size, 3))
        if Td > 0.0 and np.any(flat < Td):
            ramp = np.where(flat < Td, np.clip(1.0 - flat / Td, 0.0, 1.0), 0.0)  # the rear foot's, Remark 1-10
            force, moment, share, f_rear, point = share_with_rear_foot(robot, motion, wrench, ramp, force, moment, T)
            total_tau, wrench = backward_pass(robot, motion, force, moment)
        shape = np.shape(t_step)  # the full 6-D wrench, also for a planar robot (as the optimal gait's)
        return (total_tau.reshape(shape + (n,)), wrench.reshape(shape + wrench.shape[-1:]), share.reshape(shape),
                f_rear.reshape(shape + (3,)), point.reshape(shape + (3,)))

    def total_zmp(self, t_step) -> np.ndarray:
        """The multibody ZMP (..., 2) = (x, y) on the ground of G [m]: where the total ground reaction the
        planned motion needs (both feet together) has no horizontal moment (Cuevas eqs 8-9)."""
        t_step = check_array(t_step, "t_step")
        n = self.robot.n_joints
        q, qd, qdd = (a.reshape(-1, n) for a in self.half_step(t_step))
        T, velocity, acceleration = self._stance_frame(t_step)
        _, wrench = _inverse_dynamics_flat(self.robot, q, qd, qdd, velocity, acceleration, gravity=False)
        p = zmp_on_ground(T, wrench)
        return p.reshape(np.shape(t_step) + (2,))

    def contact_points(self, t_step):
        """Sole corners on the ground (|height| <= 1 um) at each half-step time: a list of (m, 2) arrays of
        (x, y) in G — the support polygon's vertices (eq 1-46)."""
        t_step = check_array(t_step, "t_step")
        robot = self.robot
        corners = np.c_[np.asarray(robot.sole_corners(), dtype=float), np.ones(4)]
        q, _, _ = self.half_step(np.ravel(t_step))
        T, _, _ = self._stance_frame(t_step)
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
        k, t_step = self.split(t)
        th = self.stance_pitch(np.ravel(t_step))[0]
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
    geo = task_frames(gait.robot)
    F = forward_kinematics(gait.robot, np.zeros(gait.robot.n_joints))
    heel_R0 = np.array([0.0, F[1, 1, 3], -gait.robot.foot_length]) - F[1, :3, 3]  # the stance foot, flat
    heel_G = geo.R0_from_G.T @ heel_R0
    c, s = np.cos(pitch), np.sin(pitch)
    R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return R @ heel_G


