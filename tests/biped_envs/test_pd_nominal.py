"""``pd`` control centred on the nominal pose (the legged-locomotion convention q_des = q_nominal + scale a):
the fair action space of a policy learned from scratch."""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs.control import nominal_pose
from biped_envs.experts import PlannerExpert
from biped_envs.registry import ENV_IDS


def test_the_nominal_pose_is_the_reference_mean_over_its_cycle():
    env = gym.make(ENV_IDS["dany_walker"], control="pd", pd_center="nominal", pd_scale=0.7)
    gait, law = env.unwrapped.gait, env.unwrapped.controller
    t = gait.period * (np.arange(400) + 0.5) / 400  # the physical cycle, both stance legs
    assert np.abs(nominal_pose(gait) - gait.sample(t)[0].mean(axis=0)).max() <= 1e-12
    a = np.linspace(-1, 1, gait.robot.n_joints)
    assert np.allclose(law.pd_target(a), nominal_pose(gait) + 0.7 * a, rtol=0, atol=1e-15)
    assert np.allclose(law.pd_action(law.pd_target(a)), a, rtol=0, atol=1e-12)
    env.close()


def _zero_action_lengths(env_id, **kwargs):
    env = gym.make(env_id, control="pd", **kwargs)
    lengths = []
    for seed in range(5):
        env.reset(seed=seed)
        n = 0
        while True:
            n += 1
            _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape))
            if terminated or truncated:
                break
        lengths.append(n)
    env.close()
    return np.median(lengths)


@pytest.mark.parametrize("robot", tuple(ENV_IDS))
def test_the_zero_action_stands_about_the_nominal_pose_not_in_the_mid_range_crouch(robot):
    """What a fresh policy does first (its mean action 0): mid-range targets fell within 2-85 control
    steps (measured), the nominal pose stands at least twice as long (medians of 5 seeds: SPEJBL 5 -> 303,
    planar7 49 -> 124, Dany Walker 26 -> 1000, the time limit)."""
    crouch = _zero_action_lengths(ENV_IDS[robot])
    nominal = _zero_action_lengths(ENV_IDS[robot], pd_center="nominal")
    assert nominal >= 2 * crouch, (crouch, nominal)


def test_the_pd_expert_walks_about_the_nominal_pose_without_clipping():
    env = gym.make(ENV_IDS["spejbl"], control="pd", pd_center="nominal")
    expert = PlannerExpert(env)
    obs, _ = env.reset(seed=0)
    for _ in range(300):
        obs, _, terminated, _, _ = env.step(expert.predict(obs)[0])
        assert not terminated
    assert expert.clipped_fraction == 0.0
    env.close()


def test_the_default_pd_action_is_unchanged():
    env = gym.make(ENV_IDS["spejbl"], control="pd")
    robot, law = env.unwrapped.robot, env.unwrapped.controller
    a = np.full(robot.n_joints, 0.3)
    mid, half = 0.5 * (robot.upper_limits + robot.lower_limits), 0.5 * (robot.upper_limits - robot.lower_limits)
    assert np.array_equal(law.pd_target(a), mid + a * half)
    env.close()
