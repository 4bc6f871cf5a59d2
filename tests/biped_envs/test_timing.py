"""The timing action (biped_envs.timing): the reference's clock set by the last action entry.

Checked: with the entry at 0 the episodes are those of the env without it, bit for bit; at a constant
rate the reference time and the observed reference are the planner's at the closed-form clock; the PD's
velocity set point follows the chain rule; bad configs are refused; and a law that slows the clock as the
robot lags behind its reference survives a backward push the expert falls under (the reason the entry
exists).
"""
from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import biped_envs  # noqa: F401
from biped_envs import make_expert
from biped_envs.timing import WaitingClock

SPEJBL = "biped_envs/SpejblWalk-v2"
PLANAR7 = "biped_envs/Planar7Walk-v2"


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_zero_timing_is_the_physics_clock_bit_for_bit(engine):
    plain = gym.make(SPEJBL, engine=engine).unwrapped
    timed = gym.make(SPEJBL, timing_scale=0.5, engine=engine).unwrapped
    assert timed.action_space.shape == (plain.action_space.shape[0] + 1,)
    obs_a, _ = plain.reset(seed=7)
    obs_b, info = timed.reset(seed=7)
    assert np.array_equal(obs_a, obs_b) and info["reference_rate"] == 1.0
    rng = np.random.default_rng(0)
    for _ in range(150):
        action = (0.01 * rng.standard_normal(plain.action_space.shape)).astype(np.float32)
        obs_a, r_a, term_a, _, info_a = plain.step(action)
        obs_b, r_b, term_b, _, info_b = timed.step(np.append(action, np.float32(0.0)))
        assert np.array_equal(obs_a, obs_b) and r_a == r_b and term_a == term_b
        assert info_a["time"] == info_b["time"]
    plain.close()
    timed.close()


def _on_the_grid(env, ticks):
    """The planner's q, qd, tau at reference ticks (k,) as the track's grid samples, linear between
    them, and the true (q, qd) there."""
    lo = np.floor(ticks)
    a = (ticks - lo)[:, None]
    q_lo, qd_lo, tau_lo = (env.gait.sample(env.track.time(lo))[:2] + (env.track.torques(env.track.time(lo)),))
    q_hi, qd_hi, tau_hi = (env.gait.sample(env.track.time(lo + 1))[:2] + (env.track.torques(env.track.time(lo + 1)),))
    linear = tuple(x + a * (y - x) for x, y in ((q_lo, q_hi), (qd_lo, qd_hi), (tau_lo, tau_hi)))
    return linear, env.gait.sample(env.track.time(ticks))[:2]


@pytest.mark.parametrize("timing", [0.5, -0.6])
def test_constant_rate_runs_the_reference_on_the_closed_form_clock(timing):
    scale = 0.5
    env = gym.make(SPEJBL, timing_scale=scale, reset_noise_scale=0.0).unwrapped
    _, info = env.reset(seed=1)
    t0, steps = info["time"], 37
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    action[-1] = timing
    rate = 1.0 + scale * float(action[-1])  # the float32 entry's value
    for _ in range(steps):
        obs, _, terminated, _, info = env.step(action)
        assert not terminated
    assert info["reference_rate"] == rate
    assert info["time"] == pytest.approx(t0 + steps * env.dt * rate, abs=1e-12)
    # the observed reference: the planner's one control step after the clock, at rate 1
    ticks = np.array([(info["time"] - env.track.t0) / env.config.sim.timestep + env.frame_skip])
    (q_lin, qd_lin, _), (q_true, qd_true) = _on_the_grid(env, ticks)
    layout = env.observation_layout
    np.testing.assert_allclose(layout.get(obs, "reference_joint_position"), q_lin[0], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(layout.get(obs, "reference_joint_velocity"), qd_lin[0], rtol=1e-6, atol=1e-6)
    # and linear between 1 ms samples is close to the planner's own curve
    np.testing.assert_allclose(q_lin, q_true, atol=1e-5)
    np.testing.assert_allclose(qd_lin, qd_true, atol=1e-3)
    env.close()


def test_set_points_follow_the_chain_rule():
    env = gym.make(SPEJBL, timing_scale=0.8).unwrapped
    env.reset(seed=2)
    clock, fs = env.clock, env.frame_skip
    clock.ticks = 123.4
    q, qd, tau, rows = clock.advance(0.7)
    rate = 1.0 + 0.8 * 0.7
    ticks = 123.4 + rate * np.arange(fs + 1)
    (q_lin, qd_lin, tau_lin), _ = _on_the_grid(env, ticks)
    np.testing.assert_allclose(q[:fs + 1], q_lin, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(qd[:fs + 1], rate * qd_lin, rtol=1e-12, atol=1e-12)  # d/dt q(tau(t)) = r qd(tau)
    np.testing.assert_allclose(tau[:fs + 1], tau_lin, rtol=1e-12, atol=1e-9)
    nearest = np.floor(ticks[:fs] + 0.5)
    np.testing.assert_array_equal(rows, env.controller.schedule.rows(env.track.time(nearest)))
    assert clock.ticks == ticks[-1] and clock.rate == rate
    env.close()


@pytest.mark.parametrize("kwargs, match", [
    (dict(timing_scale=0.5, control="pd"), "timing_scale"),
    (dict(timing_scale=0.5, feedforward=False), "timing_scale"),
    (dict(timing_scale=0.95), "timing_scale"),
    (dict(timing_scale=-0.1), "timing_scale"),
    (dict(timing_scale=math.nan), "timing_scale"),
])
def test_bad_timing_configs_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(SPEJBL, **kwargs)


def test_checker_and_expert_with_a_timing_entry():
    env = gym.make(SPEJBL, timing_scale=0.5)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    action = make_expert(env).predict(obs)[0]
    assert action.shape == env.action_space.shape and action[-1] == 0.0
    env.close()


def _walk_after_push(env, controller, seed: int, phase: float, dv: float) -> bool:
    """Walks 8 half steps after a backward push at ``phase`` of the third half step."""
    u = env.unwrapped
    hp = u.gait.half_period
    obs, _ = env.reset(seed=seed, options={"push": {"time": (2 + phase) * hp, "dv": dv, "direction": math.pi,
                                                    "duration": 0.1}})
    for _ in range(int(math.ceil(8 * hp / u.dt))):
        obs, _, terminated, _, _ = env.step(controller(obs))
        if terminated:
            return False
    return True


def test_a_clock_that_waits_for_the_robot_survives_a_push_the_expert_falls_under():
    env = gym.make(PLANAR7, timing_scale=0.5, max_episode_steps=10 ** 6)
    expert = make_expert(env)
    assert not _walk_after_push(env, lambda obs: expert.predict(obs)[0], seed=0, phase=0.25, dv=0.2)
    waiting = WaitingClock(env, lag_time=0.3)
    assert _walk_after_push(env, waiting, seed=0, phase=0.25, dv=0.2)
    assert waiting.lag() > 0.0  # still behind its reference 8 half steps on, and walking
    with pytest.raises(ValueError, match="timing_scale"):
        WaitingClock(gym.make(PLANAR7))
    env.close()


def test_the_rate_follows_the_action_through_a_first_order_lag():
    constant = 0.05
    env = gym.make(SPEJBL, timing_scale=0.5, timing_time_constant=constant).unwrapped
    env.reset(seed=3)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    action[-1] = 1.0
    ticks, rates = 0.0, []
    for _ in range(6):
        env.step(action)
        rates.append(env.clock.rate)
        ticks += env.clock.rate * env.frame_skip
    k = np.arange(1, 7)
    np.testing.assert_allclose(rates, 1.0 + 0.5 * (1.0 - np.exp(-k * env.dt / constant)), rtol=1e-12)
    assert env.clock.ticks == pytest.approx(ticks, rel=1e-12)
    with pytest.raises(ValueError, match="timing_time_constant"):
        gym.make(SPEJBL, timing_scale=0.5, timing_time_constant=-0.1)
    env.close()
