"""The reference's clock under a timing action: a policy that sets how fast the planned gait runs.

A planner's reference is a function of time, and the envs replay it on the physics clock: a robot pushed
behind its reference is pulled towards where the reference has gone on, not where it would be had it
been pushed. Measured on planar7's optimal-gait expert (residual control, backward pushes of 0.1 s at
four phases of the third half step, three seeds each, eight half steps walked): with the physics clock
it survives 3 of 12 pushes of 0.13 m/s; with its clock slowed in proportion to its lag behind the
reference's hip (a hand-made law, ``tests/biped_envs/test_timing.py``) 12 of 12 at 0.13 and at 0.2 m/s.
Where the reference *is* in time is what a learned policy can set and a time-indexed expert cannot.

With ``timing_scale`` s > 0 the env's action has one more entry a_t (last) and over the control step the
reference advances at the rate r = 1 + s a_t (reference seconds per second, in [1 - s, 1 + s]): the
timing modulation of Policies Modulating Trajectory Generators (Iscen et al., 2018) on an analytic gait.
The PD's set points are the reference at those times, q_ref(tau), with velocity r qd_ref(tau) (the chain
rule), and the planned torques at tau (the planner's for rate 1: at r != 1 the motion is another, and the
residual is what corrects it). Between the physics steps' grid the reference is linear (an error of at
most dt^2 / 8 |q_ddot|: 1.25e-7 s^2 x |q_ddot|, a few microradians at dt = 1 ms); on the grid — a_t = 0
from a whole tick — it is the track's own value, bit for bit. The gain schedule's row is the nearest
tick's. With ``timing_time_constant`` T the rate follows the action's through a first-order lag,
r_k = r_{k-1} + (1 - exp(-dt / T)) (1 + s a_t - r_{k-1}) per control step dt: white exploration noise
on a_t jolts the PD's velocity set point r qd_ref at every step, and planar7's expert falls under a
rate noise of +-5 % in 3 of 6 seeds (12 s walked) — smoothed by T = 0.1 s it walks 10 s under +-10 %
and +-20 % in 7 of 8 (at T = 0.05 s in 3 of 8; measured).
"""
from __future__ import annotations

import math

import numpy as np


class ReferenceClock:
    """The reference's time in physics ticks (a float), advanced one control step at a time.

    Args:
        track: the env's :class:`~biped_envs.reference_track.ReferenceTrack` (with its ``gain_row`` extra).
        frame_skip: physics steps per control step.
        scale: s, the rate's change per unit of the timing action.
        smoothing: exp(-dt / T), the share of the last rate kept at a control step (0: no lag).
    """

    def __init__(self, track, frame_skip: int, scale: float, smoothing: float = 0.0):
        self.track, self.frame_skip, self.scale = track, int(frame_skip), float(scale)
        self.smoothing = float(smoothing)
        """The share of the old rate kept at a control step (0: the action's rate at once)."""
        self._offsets = np.arange(self.frame_skip + 1, dtype=float)
        self._lookahead = np.arange(1, self.frame_skip + 1, dtype=float)
        self.start()

    def start(self) -> None:
        """An episode's start: the reference at its tick 0 (the track's t0), rate 1."""
        self.ticks, self.rate = 0.0, 1.0

    @property
    def tick(self) -> int:
        """The nearest whole tick (the tables looked up rather than interpolated)."""
        return int(math.floor(self.ticks + 0.5))

    def advance(self, timing: float):
        """One control step at the rate 1 + s ``timing``: the reference (q, qd, tau or None) (2 fs + 1, n)
        at the fs substeps, at the step's end and one control step after it at rate 1 (the next action
        sets its own), as :meth:`ReferenceTrack.window` serves them on the physics clock, and the gain
        rows (fs,) of the substeps; the clock then stands at the step's end."""
        fs = self.frame_skip
        rate = 1.0 + self.scale * float(timing)
        if self.smoothing:  # a first-order lag towards the action's rate
            rate = self.rate + (1.0 - self.smoothing) * (rate - self.rate)
        points = np.empty(2 * fs + 1)
        points[:fs + 1] = self.ticks + rate * self._offsets
        points[fs + 1:] = points[fs] + self._lookahead
        first = int(math.floor(points[0]))
        count = int(math.floor(points[-1])) - first + 2
        q, qd, tau = self.track.window(first, count)
        x = points - first
        i = np.minimum(x.astype(np.int64), count - 2)
        a = (x - i)[:, None]
        q_at = q[i] + a * (q[i + 1] - q[i])
        qd_at = qd[i] + a * (qd[i + 1] - qd[i])
        qd_at[:fs + 1] *= rate
        tau_at = None if tau is None else tau[i] + a * (tau[i + 1] - tau[i])
        rows = self.track.extra("gain_row", first, count)[np.floor(x[:fs] + 0.5).astype(np.int64)]
        self.ticks, self.rate = float(points[fs]), rate
        return q_at, qd_at, tau_at, rows


class WaitingClock:
    """The planner's expert with a clock that waits for the robot: the timing entry set to run the
    reference at 1 - (lag -+ ``deadband``) / ``lag_time`` beyond the deadband (1 within it), the lag [s]
    the env's reference lead (the hip's distance behind the reference hip's along x, counted as the
    env's ``reference_lead_frame`` says) over the gait's speed — a hand-made timing law, the baseline a
    learned timing policy is measured against. Reads its env's state (a controller factory's ``predict(obs)``, as
    :func:`biped_envs.robustness.expert_controller`'s).

    Why the deadband (20 ms): the robot tracks the reference, so the clock pulled towards the robot and
    the robot pulled towards the clock drift together. Without it planar7 walked 10 half steps at 0.90-
    1.10 x the planned speed and up to 4.2 x the expert's torque cost (3 seeds); with it at the expert's
    speed and torque cost to 0.5 %, one seed 4 % slower — and it survived backward pushes of 0.16, 0.2 and
    0.25 m/s in 12, 12 and 11 of 12 trials (without: 10, 11, 10; the expert: 1, 0, 2; measured).

    Counted in the world (the default) the lead also holds every offset of the robot's footprints from
    the reference's, which waiting cannot remove: on planar7 it stays after a push, and from one start of
    seven the clock slowed to half speed and fell. Counted over the feet (``reference_lead_frame="feet"``)
    it walks those seven starts at the expert's torque cost or below, and its critical pushes are
    0.35 / 0.23 m/s forward / backward against 0.47 / 0.26 in the world (the expert: 0.18 / 0.12;
    5 seeds x 4 phases a point, measured)."""

    def __init__(self, env, lag_time: float = 0.3, deadband: float = 0.02):
        from . import make_expert

        self.env = env.unwrapped
        if self.env.clock is None:
            raise ValueError("the waiting clock sets the timing entry: make the env with timing_scale > 0")
        if not (math.isfinite(lag_time) and lag_time > 0):
            raise ValueError(f"lag_time must be a finite number > 0 [s], got {lag_time!r}")
        if not (math.isfinite(deadband) and deadband >= 0):
            raise ValueError(f"deadband must be a finite number >= 0 [s], got {deadband!r}")
        self.lag_time, self.deadband, self.expert = float(lag_time), float(deadband), make_expert(env)

    def lag(self) -> float:
        """[s] how far the robot's hip is behind the reference's, in time at the gait's speed: the env's
        reference lead (:meth:`~biped_envs.walk_env.BipedWalkEnv.reference_lead`, the observation's entry
        with ``observe_reference_lead``) over the speed."""
        return self.env.reference_lead() / self.env.gait.speed

    def __call__(self, obs) -> np.ndarray:
        action = self.expert.predict(obs)[0]
        lag = self.lag()
        beyond = math.copysign(max(abs(lag) - self.deadband, 0.0), lag)
        action[-1] = np.clip(-beyond / self.lag_time / self.env.clock.scale, -1.0, 1.0)
        return action

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        """(action, None) for one observation of its env now, like an SB3 model."""
        return self(obs), None


def waiting_clock_controller(env, lag_time: float = 0.3, deadband: float = 0.02):
    """:class:`WaitingClock` of ``env`` as a panel's controller factory (picklable: a module function)."""
    return WaitingClock(env, lag_time, deadband)
