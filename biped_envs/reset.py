"""Where an episode starts: a phase of the reference and a perturbed state on it, placed in the world.

The phase is random on the control-step grid (``reference_state_init``) or the start of the cycle.
Control steps then start on half-step boundaries whenever the half period is a whole number of them
(the shipped gaits: 58 x 10 ms), so no step mixes two stance legs and two PD gain regimes. The state is
the reference plus uniform noise; a draw that would put the swing sole into the ground is redrawn, and
the root is placed so that the stance foot lies still on its footprint.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reference.dynamics import swing_foot_jacobian
from reference.kinematics import KinematicsError, solve_swing_leg, swing_foot_pose

from .config import ResetConfig

REDRAWS = 20
"""Noise draws tried before the reset falls back to the unperturbed reference."""


@dataclass(frozen=True)
class ResetState:
    """A sampled start: joints and the root's world pose and twist."""

    q: np.ndarray
    """(n,) [rad]"""
    qd: np.ndarray
    """(n,) [rad/s]"""
    root_pose: np.ndarray
    """(4, 4) world pose of the root link (the right foot)."""
    root_twist: np.ndarray
    """(6,) (v of the root origin [m/s], w [rad/s]), world axes."""


class ResetSampler:
    """Samples episode starts of a gait (see the module docstring).

    Args:
        gait: the reference gait. config: the :class:`~biped_envs.config.ResetConfig`.
        control_timestep: [s], the grid of random phases.
    """

    def __init__(self, gait, config: ResetConfig, control_timestep: float):
        self.gait, self.robot, self.config = gait, gait.robot, config
        self.control_timestep = float(control_timestep)

    def phase(self, rng) -> float:
        """The start time t0 [s] of an episode: random on the control-step grid, or 0."""
        if not self.config.reference_state_init:
            return 0.0
        dt = self.control_timestep
        return dt * float(rng.integers(0, max(int(self.gait.period / dt), 1)))

    def state(self, rng, t0: float, q_ref, qd_ref) -> ResetState:
        """The perturbed start at t0 [s] on the reference (q_ref, qd_ref = the reference at t0)."""
        gait = self.gait
        q, qd = self._perturbed(rng, t0, q_ref, qd_ref)
        # the root's pose and twist that keep the *stance* foot flat and still on its footprint for the
        # perturbed q, qd (a finite difference along qd [s]); the time advances too (a stance foot
        # turning about its heel turns the root), within the half step of t0: backwards when t0 + eps
        # would be in the next one
        eps = 1e-6
        k = gait.split(np.array([t0, t0 + eps]))[0]
        if k[1] != k[0]:
            eps = -eps
        poses = gait.root_pose(np.array([t0, t0 + eps]), np.stack([q, q + eps * qd]))
        twist = np.concatenate([(poses[1, :3, 3] - poses[0, :3, 3]) / eps, _angular_rate(poses[0], poses[1], eps)])
        return ResetState(q, qd, poses[0], twist)

    def _perturbed(self, rng, t0, q_ref, qd_ref):
        """q, qd: the reference plus the uniform reset noise; a draw that would put the swing sole into
        the ground (the reference's clearance can be millimetres), or from which a swing foot on the
        ground cannot stay on its footprint, is redrawn, up to REDRAWS times, then none."""
        noise, robot = self.config.noise_scale, self.robot
        leg = int(self.gait.stance_leg(np.array(t0)))
        _, t_step = self.gait.split(np.array([t0]))
        # at the very start of a half step (and in a finite double support) the swing sole is on the
        # ground by construction: no draw is rejected there
        swing_on_ground = bool(t_step[0] < 1e-9 or self.gait.in_double_support(np.array([t0]))[0])
        E = np.asarray(robot.leg_exchange)
        for _ in range(REDRAWS):
            q = np.clip(q_ref + rng.uniform(-noise, noise, q_ref.shape), robot.lower_limits, robot.upper_limits)
            qd = qd_ref + rng.uniform(-noise, noise, qd_ref.shape)
            if noise == 0.0:
                return q, qd
            if swing_on_ground:
                if not self.config.keep_feet_on_ground:
                    return q, qd
                kept = self._feet_kept(leg, q, qd, q_ref, qd_ref)
                if kept is not None:
                    return kept
                continue  # the swing foot cannot stay on its footprint from this draw: another
            T = swing_foot_pose(robot, E @ q if leg == 1 else q)  # in the stance foot's R0 (x up)
            height = (np.asarray(robot.sole_corners()) @ T[:3, :3].T + T[:3, 3])[:, 0]
            if height.min() >= 0.0:
                return q, qd
        return np.clip(q_ref, robot.lower_limits, robot.upper_limits), qd_ref.copy()


    def _feet_kept(self, leg, q, qd, q_ref, qd_ref):
        """A perturbed start with both feet on the ground, its swing leg re-solved: the swing foot at its
        reference pose (inverse kinematics within the limits) and moving at its reference velocity
        (least squares on the leg's rates); None if the foot cannot be reached from this draw."""
        robot = self.robot
        E = np.asarray(robot.leg_exchange)
        to_stance = (lambda a: E @ a) if leg == 1 else (lambda a: a)  # E E = I: its own inverse
        qs, qds, qs_ref, qds_ref = (to_stance(a) for a in (q, qd, q_ref, qd_ref))
        try:
            qs = solve_swing_leg(robot, qs, swing_foot_pose(robot, qs_ref), tol=1e-9)
        except KinematicsError:
            return None
        half = robot.n_joints // 2
        rows = _task_rows(robot)
        J, J_ref = (swing_foot_jacobian(robot, a)[rows, 6:] for a in (qs, qs_ref))
        twist = J_ref @ qds_ref  # the reference swing foot's, with the stance foot still
        qds[half:] = np.linalg.lstsq(J[:, half:], twist - J[:, :half] @ qds[:half], rcond=None)[0]
        return to_stance(qs), to_stance(qds)


def _task_rows(robot) -> list:
    """The swing-foot twist components a leg's joints can set: as many as it has joints."""
    half = robot.n_joints // 2
    return [0, 2, 4] if robot.planar else ([0, 1, 2, 4, 5] if half == 5 else list(range(6)))


def _angular_rate(T0, T1, dt):
    """The angular velocity (3,) [rad/s] that turns pose T0 into T1 in dt [s] (first order)."""
    W = (T1[:3, :3] - T0[:3, :3]) / dt @ T0[:3, :3].T
    return np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / 2
