"""The joint control of the envs and of the experts: the PD gain schedule and the three control laws.

A PD that acts on accelerations is what lets the references walk in physics (measured, see the expert
report): the gain matrices are Kp = w^2 M and Kd = 2 zeta w M, with M the joint-space inertia with the
reference's stance foot held, at the reference configuration, tabulated per control step of the half
step and switched with the stance leg (:class:`GainSchedule`). Every joint error then decays at the
bandwidth w whatever inertia it moves, and the explicit update is stable at the physics step
(2 zeta w dt << 2), which per-joint gains from the diagonal of M are not (the light links' coupled modes
chatter). The loaded foot's ankle — the centre-of-pressure actuator — keeps an uncoupled compliant PD
(``stance_ankle_gain`` x its diagonal gains) on top of the planned torque, so feedback does not tip
the foot.

The laws, per control mode (:class:`ControlLaw`), all evaluated at every physics substep:

| mode | joint torque |
|---|---|
| ``torque`` | a * tau_max |
| ``pd`` | PD towards q_des = mid-range + a * half-range of the joint limits, qd_des = 0 |
| ``residual`` | PD towards q_ref(t) + a * residual_scale, qd_ref(t), plus the planned torques when ``feedforward`` |

The expert (:mod:`biped_envs.experts`) inverts these laws with the same schedule.
"""
from __future__ import annotations

import numpy as np

from reference.dynamics import mass_matrix

from .config import ControlConfig
from .gait_tables import gait_table


def stance_ankle_joints(robot) -> tuple:
    """The ankle joints (indices) of the right and of the left leg (their roles in the description)."""
    return robot.ankle_joints(0), robot.ankle_joints(1)


class GainSchedule:
    """The PD gain matrices [Kp | Kd] (n, 2n) over one cycle of a reference gait.

    Rows: one per control step of a half step, at its start, for the right stance, then the same for the
    left stance (physical joint order). In a finite double support (the LIPM and cubic gaits) the gains
    are blended with those rooted at the rear foot by its planned share of the load: gains that treat a
    barely loaded front foot as the robot's root drive its light leg unstable.

    Args:
        robot, gait: the robot and its reference gait.
        frequency: w [rad/s]. damping: zeta. stance_ankle_gain: the loaded ankle's fraction of its
        diagonal gains. control_timestep: [s], the rows' spacing.
    """

    def __init__(self, robot, gait, frequency: float, damping: float, stance_ankle_gain: float,
                 control_timestep: float):
        self.robot, self.gait = robot, gait
        self.frequency, self.damping = float(frequency), float(damping)
        self.rows_per_half_step = max(int(np.ceil(gait.half_period / control_timestep)), 2)
        self.table = gait_table(gait, ("gains", self.frequency, self.damping, float(stance_ankle_gain),
                                       float(control_timestep)),
                                lambda: self._build(robot, gait, frequency, damping, stance_ankle_gain))
        """(2 K, n, 2n) [N m/rad | N m s/rad]: rows 0..K-1 the right stance's, K.. the left's."""

    def _build(self, robot, gait, frequency, damping, stance_ankle_gain) -> np.ndarray:
        count = self.rows_per_half_step
        t_step = gait.half_period * np.arange(count) / count  # [s] into the half step
        q_stance, _, _ = gait.half_step(t_step)
        E = np.asarray(robot.leg_exchange, dtype=float)
        M_front = mass_matrix(robot, q_stance)[:, 6:, 6:]  # rooted at the stance foot (stance convention)
        # in a finite double support the rear foot carries part of the robot: rooted at it (E q is the
        # same configuration with the legs' roles swapped), blended by its planned share of the load
        rear = gait.rear_foot_share(t_step)
        n = robot.n_joints
        ankles = stance_ankle_joints(robot)

        def table_of(M, compliant_leg):
            t = np.concatenate([frequency ** 2 * M, 2 * damping * frequency * M], axis=2)
            # the loaded foot's ankle keeps a compliant, uncoupled PD of its own (module docstring)
            for j in ankles[compliant_leg]:
                kp, kd = t[:, j, j].copy(), t[:, j, n + j].copy()
                t[:, j, :] = 0.0
                t[:, j, j], t[:, j, n + j] = stance_ankle_gain * kp, stance_ankle_gain * kd
            return t

        right, left = table_of(M_front, 0), table_of(E @ M_front @ E.T, 1)
        if np.any(rear > 0):  # (none for an instantaneous double support: no second mass matrix)
            M_rear = E @ mass_matrix(robot, q_stance @ E.T)[:, 6:, 6:] @ E.T
            w = rear[:, None, None]
            right = (1 - w) * right + w * table_of(M_rear, 1)
            left = (1 - w) * left + w * table_of(E @ M_rear @ E.T, 0)
        table = np.concatenate([right, left])
        table.setflags(write=False)
        return table

    def rows(self, times) -> np.ndarray:
        """Row of the table in force at each reference time [s]: the latest row of the same half step."""
        k, t_step = self.gait.split(times)
        count = self.rows_per_half_step
        row = np.minimum((t_step / self.gait.half_period * count).astype(np.int64), count - 1)
        return np.where(k % 2 == 1, count + row, row)

    def at(self, t) -> np.ndarray:
        """[Kp | Kd] (n, 2n) in force at reference time t [s]."""
        return self.table[int(self.rows(np.array([float(t)]))[0])]


class ControlLaw:
    """An env's control mode: action in [-1, 1]^n -> the torques of each physics substep.

    Args:
        robot, gait: the robot and its reference gait.
        config: the :class:`~biped_envs.config.ControlConfig`.
        control_timestep: [s] (the gain schedule's row spacing).
    """

    def __init__(self, robot, gait, config: ControlConfig, control_timestep: float):
        self.robot, self.config, self.mode = robot, config, config.mode
        self.schedule = GainSchedule(robot, gait, config.pd_frequency, config.pd_damping,
                                     config.stance_ankle_gain, control_timestep)
        self.torque_limits = np.asarray(robot.torque_limits, dtype=float)
        self.uses_feedforward = self.mode == "residual" and config.feedforward
        """The law adds the planned torques (the reference track must serve them)."""

    # ------------------------------------------------------------------ forward: action -> torques
    def run(self, sim, action, rows, q_refs, qd_refs, tau_refs, gain_scale=None, external=None) -> np.ndarray:
        """Run one action over the k physics substeps of a control step on ``sim``.

        ``q_refs``, ``qd_refs`` (k, n): the reference at each substep; ``rows``: the gain-schedule row of
        each substep (None in torque mode); ``tau_refs`` (k, n) the planned torques (or None);
        ``gain_scale`` (n,): each joint's PD gains x this (randomised gains); ``external`` (k, 3): world
        forces [N] on the torso at each substep (pushes). Returns the applied torques (k, n)."""
        if self.mode == "torque":
            taus = np.empty((len(q_refs), self.robot.n_joints))
            command = action * self.torque_limits  # the robot's limits: motor strength clips, not scales
            for k in range(len(q_refs)):
                taus[k] = sim.step(command, None if external is None else external[k])
            return taus
        table = self.schedule.table
        # [Kp | Kd] of each substep (one matrix, unless the stance leg changes within this step)
        G = table[rows[0]] if rows[0] == rows[-1] else table[rows]
        if gain_scale is not None:
            G = G * (gain_scale[:, None] if G.ndim == 2 else gain_scale[None, :, None])
        # tau = Kp (q_target - q) + Kd (qd_target - qd) = bias_k - G_k [q; qd], bias_k per substep
        if self.mode == "pd":
            targets = np.concatenate([self.pd_target(action), np.zeros(self.robot.n_joints)])
            bias = np.broadcast_to(G @ targets, (len(rows), self.robot.n_joints))  # one per substep
        else:
            targets = np.concatenate([q_refs + self.config.residual_scale * action, qd_refs], axis=1)
            bias = targets @ G.T if G.ndim == 2 else np.einsum("kij,kj->ki", G, targets)
            if self.uses_feedforward:
                bias = bias + tau_refs
        return sim.step_pd(bias, G, external)

    def pd_target(self, action) -> np.ndarray:
        """``pd`` mode: the joint target [rad] of an action, mid-range + a * half-range."""
        mid = 0.5 * (self.robot.upper_limits + self.robot.lower_limits)
        half = 0.5 * (self.robot.upper_limits - self.robot.lower_limits)
        return mid + action * half

    # ------------------------------------------------------------------ inverse: what an action must be
    def pd_action(self, q_des) -> np.ndarray:
        """``pd`` mode: the (unclipped) action whose joint target is q_des [rad]."""
        mid = 0.5 * (self.robot.upper_limits + self.robot.lower_limits)
        half = 0.5 * (self.robot.upper_limits - self.robot.lower_limits)
        return (q_des - mid) / half

    def torque_action(self, tau) -> np.ndarray:
        """``torque`` mode: the (unclipped) action of joint torques tau [N m]."""
        return tau / self.robot.torque_limits
