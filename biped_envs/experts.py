"""Expert policies from the planners: the env action that makes the robot follow the reference.

The expert is a pure function of the observation (it reads the gait phase from it, by name in the
env's observation layout, so it runs in vectorised envs too) and of what it took from the env when it
was made: the reference gait and the env's control law (:mod:`biped_envs.control`: its mode and PD
gain schedule). In a speed-command env, whose half steps differ, the phase does not say which half step
of the ladder the robot is in: that expert reads it from its env, to which it is bound (it predicts
that env's latest observation, one at a time). Per control mode:

* ``residual``: 0 when the env adds the planned torques (its PD on the reference plus the
  inverse-dynamics feed-forward is the expert's law, run at every physics step); otherwise the residual
  that puts the planned torque into the PD, Kp^-1 tau_ff / residual_scale.
* ``pd``: the joint targets q_des = q_ref + Kp^-1 (Kd qd_ref + tau_ff) that make the env's PD towards
  q_des equal PD on the reference plus the feed-forward at the step's first substep (the targets are
  held over the step; a step that mixed two stance legs would mix two gain regimes, which the env's
  control-step grid avoids for the shipped gaits).
* ``torque``: tau_ff + PD on the reference, evaluated once per control step (held over the substeps),
  at the env's PD bandwidth where the control step lets a held PD be stable (``torque_frequency``,
  default min(w_env, 0.25 / dt)). It walks at a control step of 1 ms (every robot) or 2 ms (SPEJBL, Dany
  Walker), not at 5 or 10 ms (measured: tests/biped_envs/test_experts.py); the earlier fixed 8 rad/s,
  chosen for the 10 ms step, was too soft to walk at any rate (1.0-5.4 half steps at 1 ms).

The feed-forward is the planner's inverse dynamics with the stance foot flat (Tlalolini section 2.3,
:meth:`reference.gait.ReferenceGait.torques`), from the half-step table of
:class:`~biped_envs.reference_track.ReferenceTrack` (one sample per physics step), made with the
expert. Actions are clipped to the action space; an expert action outside [-1, 1] before clipping is
counted in ``clipped_fraction``.
"""
from __future__ import annotations

import math

import numpy as np

from .control import AIRBORNE, ControlLaw
from .reference_track import ReferenceTrack


class PlannerExpert:
    """The planner's expert for one env (see the module docstring).

    Args:
        env: a :class:`~biped_envs.walk_env.BipedWalkEnv` (or a wrapper of one, as ``gym.make`` returns).
        torque_frequency: PD bandwidth [rad/s] of the torque-control expert (its PD runs at the control
            step, so it must stay well below 1 / (2 zeta dt_control)); None: the env's PD bandwidth, capped
            at 0.25 / dt_control.
    """

    def __init__(self, env, torque_frequency: float | None = None):
        env = env.unwrapped
        law: ControlLaw = env.controller
        self.law, self.control, self.robot, self.gait = law, law.mode, env.robot, env.gait
        self.n = self.robot.n_joints
        # a timing entry (env.clock): the expert keeps the planner's clock, rate 1
        self._timing = getattr(env, "clock", None) is not None
        self.observation_space, self.action_space = env.observation_space, env.action_space
        self.layout = env.observation_layout
        self.dt = env.dt
        self.residual_scale = law.config.residual_scale
        self.env_feedforward = bool(law.config.feedforward)
        self.schedule = law.schedule
        # a speed ladder's half steps differ, and the observation's phase says where in a cycle, not which
        # half step: that expert reads the env's own episode (bound to it)
        self._ladder_env = None if self.gait.periodic else env
        # Kp^-1 per gain row, for the modes that encode the planned torque in the PD's set point
        # (in the air the step's gains are the free-floating ones: solved for then)
        needs_inverse = self.control == "pd" or (self.control == "residual" and not self.env_feedforward)
        self._kp_inverse = np.linalg.inv(self.schedule.table[:, :, :self.n]) if needs_inverse else None
        if torque_frequency is None:
            torque_frequency = min(self.schedule.frequency, np.nextafter(0.25 / env.dt, 0.0))
        if not (np.isfinite(torque_frequency) and 0 < torque_frequency < 0.25 / env.dt):
            raise ValueError(f"torque_frequency must be in (0, {0.25 / env.dt:.0f}) rad/s, got {torque_frequency!r}")
        self.torque_frequency = float(torque_frequency)
        # the planned torques at every physics step of the cycle, read from the same half-step table as
        # the env's feed-forward, then looked up by index (predict runs every control step)
        timestep = env.config.sim.timestep
        self._track = ReferenceTrack(self.gait, timestep, torques=True)
        if self.gait.periodic:
            count = int(np.ceil(self.gait.period / timestep))
            self._tau_table = self._track.torques(self.gait.period * np.arange(count) / count)
        self.clipped_fraction = 0.0
        self._calls = 0

    # ------------------------------------------------------------------ helpers
    def reference_time(self, obs) -> float:
        """Reference time [s] modulo the period at which the observation was taken (its gait phase is
        the one of the next control step), snapped to the control-step grid the env's episodes run on
        (the float32 phase alone is off by up to 1e-7 s, enough to pick the wrong side of a switch)."""
        s, c = (float(v) for v in self.layout.get(obs, "phase"))
        phase = (math.atan2(s, c) / (2 * math.pi)) % 1.0
        t = (phase * self.gait.period - self.dt) % self.gait.period
        return (round(t / self.dt) * self.dt) % self.gait.period

    def _feedforward(self, t) -> np.ndarray:
        i = int(round(t / self.gait.period * len(self._tau_table))) % len(self._tau_table)
        return self._tau_table[i]

    # ------------------------------------------------------------------ SB3-like interface
    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        """(action, None) for one observation (obs_dim,) or a batch (k, obs_dim), like an SB3 model."""
        obs = np.asarray(obs, dtype=np.float64)
        if obs.shape[-1:] != self.observation_space.shape or obs.ndim not in (1, 2):
            shape = self.observation_space.shape
            raise ValueError(f"obs must have shape {shape} or (k, {shape[0]}), got {obs.shape}")
        if not np.all(np.isfinite(obs)):
            raise ValueError("obs must be finite")
        if self._ladder_env is not None and obs.ndim == 2 and len(obs) != 1:
            raise ValueError(f"the expert of a speed-command env reads its env's episode: one observation at a "
                             f"time, got a batch of {len(obs)}")
        if obs.ndim == 2:
            if self._ladder_env is None:  # a batch: every observation in one pass of array code
                return self._act_batch(obs).astype(np.float32), None
            return np.stack([self._act(o) for o in obs]).astype(np.float32), None
        return self._act(obs).astype(np.float32), None

    def reference_times(self, obs) -> np.ndarray:
        """:meth:`reference_time` of each observation of a batch (k, obs_dim) [s]."""
        phase_entry = self.layout.get(obs, "phase")
        period, dt = self.gait.period, self.dt
        phase = np.mod(np.arctan2(phase_entry[:, 0], phase_entry[:, 1]) / (2 * math.pi), 1.0)
        t = np.mod(phase * period - dt, period)
        return np.mod(np.round(t / dt) * dt, period)

    def _act_batch(self, obs) -> np.ndarray:
        """:meth:`_act` of every observation of a batch (k, obs_dim) of a cyclic gait, as array code (the
        DAgger relabelling of a vector env's robots in one call)."""
        n, count = self.n, len(obs)
        if self.control == "residual" and self.env_feedforward:
            raw = np.zeros((count, n))
        else:
            t = self.reference_times(obs)
            i = np.mod(np.round(t / self.gait.period * len(self._tau_table)).astype(np.int64), len(self._tau_table))
            tau_ff = self._tau_table[i]
            rows = self.schedule.rows(t)
            loads = self.layout.get(obs, "foot_forces").astype(float)
            airborne = np.zeros(count, dtype=bool)
            if self.law.free_when_airborne:
                airborne = ~(loads[:, 0] + loads[:, 1] >= AIRBORNE)
            G = np.where(airborne[:, None, None], self.schedule.free[rows], self.schedule.table[rows]) \
                if airborne.any() else self.schedule.table[rows]
            Kp, Kd = G[:, :, :n], G[:, :, n:]

            def kp_solve(b):  # (k, n), each row as _act solves it: Kp^-1 b, or a solve in the air
                if self._kp_inverse is None:
                    return np.linalg.solve(Kp, b[..., None])[..., 0]
                out = np.matmul(self._kp_inverse[rows], b[..., None])[..., 0]
                if airborne.any():
                    out[airborne] = np.linalg.solve(Kp[airborne], b[airborne][..., None])[..., 0]
                return out

            if self.control == "residual":
                raw = kp_solve(tau_ff) / self.residual_scale
            else:
                q, qd = self.layout.get(obs, "joint_position"), self.layout.get(obs, "joint_velocity")
                q_ref, qd_ref, _ = self.gait.sample(t)
                if self.control == "pd":
                    raw = self.law.pd_action(q_ref + kp_solve(np.matmul(Kd, qd_ref[..., None])[..., 0] + tau_ff))
                else:
                    ratio = self.torque_frequency / self.schedule.frequency
                    tau = (tau_ff + ratio ** 2 * np.matmul(Kp, (q_ref - q)[..., None])[..., 0]
                           + ratio / self.schedule.damping * np.matmul(Kd, (qd_ref - qd)[..., None])[..., 0])
                    raw = self.law.torque_action(tau)
        self._calls += count
        self.clipped_fraction += count * (float(np.mean(np.abs(raw) > 1.0)) - self.clipped_fraction) / self._calls
        if self._timing:
            raw = np.concatenate([raw, np.zeros((count, 1))], axis=1)
        return np.clip(raw, -1.0, 1.0)

    def _act(self, obs) -> np.ndarray:
        n = self.n
        if self.control == "residual" and self.env_feedforward:
            raw = np.zeros(n)  # the env's own law: PD on the reference plus the planned torques
        else:
            if self._ladder_env is None:
                t = self.reference_time(obs)
                tau_ff = self._feedforward(t)
                row = int(self.schedule.rows(np.array([t]))[0])
            else:  # the env's time now, which says the half step of the ladder
                t = self._ladder_env.t
                tau_ff = self._track.torques(np.array([t]))[0]
                row = int(self.schedule.rows(np.array([t]))[0])
            loads = self.layout.get(obs, "foot_forces")
            G = self.law.gains(np.array([row]), loads)  # the env's gains this step, from the loads it observed
            airborne = self.law.airborne(loads)
            kp_inverse = None if self._kp_inverse is None or airborne else self._kp_inverse[row]
            Kp, Kd = G[:, :n], G[:, n:]

            def kp_solve(b):
                return kp_inverse @ b if kp_inverse is not None else np.linalg.solve(Kp, b)

            if self.control == "residual":
                raw = kp_solve(tau_ff) / self.residual_scale
            else:
                q, qd = self.layout.get(obs, "joint_position"), self.layout.get(obs, "joint_velocity")
                q_ref, qd_ref, _ = (a[0] for a in self.gait.sample(np.array([t])))
                if self.control == "pd":
                    raw = self.law.pd_action(q_ref + kp_solve(Kd @ qd_ref + tau_ff))
                else:
                    # the env's gains scaled to the torque expert's bandwidth w (damping ratio 1):
                    # Kp' = w^2 M = (w / w_env)^2 Kp, Kd' = 2 w M = (w / w_env) / zeta_env Kd
                    ratio = self.torque_frequency / self.schedule.frequency
                    tau = (tau_ff + ratio ** 2 * (Kp @ (q_ref - q))
                           + ratio / self.schedule.damping * (Kd @ (qd_ref - qd)))
                    raw = self.law.torque_action(tau)
        self._calls += 1
        self.clipped_fraction += (float(np.mean(np.abs(raw) > 1.0)) - self.clipped_fraction) / self._calls
        if self._timing:
            raw = np.append(raw, 0.0)
        return np.clip(raw, -1.0, 1.0)
