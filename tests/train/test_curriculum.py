"""The world curriculum: an env's world changed between episodes equals an env made in that world, a
world turned off is off, bad keywords are refused; the scaled world at its ends and between; PPO's
callback sets the envs' world from the steps done."""
import pickle

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs.registry import ENV_IDS
from train.learning import WorldCurriculum
from train.world import scaled_world

SPEJBL = ENV_IDS["spejbl"]
WORLD = dict(mass_scale=(0.8, 1.2), friction_scale=(0.5, 1.1), com_offset=0.01, action_noise=0.02,
             observation_noise={"joint_velocity": 0.1}, action_latency=2, push_interval=(0.2, 0.4),
             push_dv=(0.1, 0.3), push_direction="backward")


def _rollout(env, seed, steps=40):
    obs, info = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, term, trunc, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        out.append(np.append(obs, reward))
        if term or trunc:
            break
    return np.concatenate(out)


def test_a_world_set_between_episodes_equals_an_env_made_in_it_and_turns_off():
    env = gym.make(SPEJBL).unwrapped
    nominal_mass = env.sim.total_mass()
    nominal = _rollout(env, 3)
    env.set_world(**WORLD)
    assert env.sim.total_mass() == nominal_mass and env.config.randomization.mass_scale is None  # not yet
    copy = pickle.loads(pickle.dumps(env))  # a copy is made in the world the env runs next
    assert copy.config.randomization.mass_scale == (0.8, 1.2) and copy.config == env.world_config
    copy.close()
    made = gym.make(SPEJBL, **WORLD).unwrapped
    assert np.array_equal(_rollout(env, 5), _rollout(made, 5))  # from the next reset on: that world
    assert env.sim.total_mass() != nominal_mass and env.config == made.config
    env.set_world(mass_scale=None, friction_scale=None, com_offset=0.0, action_noise=0.0, observation_noise=None,
                  action_latency=0, push_interval=None)
    assert np.array_equal(_rollout(env, 3), nominal)  # every entry off again: the nominal episode, bit for bit
    assert env.sim.total_mass() == pytest.approx(nominal_mass, rel=1e-12)
    with pytest.raises(ValueError, match="slope_pitch"):
        env.set_world(slope_pitch=0.1)
    with pytest.raises(ValueError, match="mass_scale"):
        env.set_world(mass_scale=(1.2, 0.8))
    env.close()
    made.close()


def test_scaled_world_at_its_ends_and_between():
    assert scaled_world(WORLD, 1.0) == WORLD
    zero = scaled_world(WORLD, 0.0)
    assert zero["mass_scale"] == (1.0, 1.0) and zero["push_dv"] == (0.0, 0.0) and zero["com_offset"] == 0.0
    assert zero["action_latency"] == 0 and zero["observation_noise"] == {"joint_velocity": 0.0}
    half = scaled_world(WORLD, 0.5)
    assert half["mass_scale"] == pytest.approx((0.9, 1.1)) and half["friction_scale"] == pytest.approx((0.75, 1.05))
    assert half["push_dv"] == pytest.approx((0.05, 0.15)) and half["action_latency"] == 1
    assert half["push_interval"] == (0.2, 0.4) and half["push_direction"] == "backward"
    gym.make(SPEJBL, **zero).close()  # the scaled worlds are valid envs
    with pytest.raises(ValueError, match="roughness"):
        scaled_world({"roughness": 0.01}, 0.5)
    with pytest.raises(ValueError, match="fraction"):
        scaled_world(WORLD, 1.5)


def test_the_callback_sets_the_training_envs_world_from_the_steps_done():
    from train.config import load_config
    from train.data import Normalizer, make_env
    from train.learning import make_vec_env, new_model

    config = load_config("spejbl", quick=True, ppo_n_steps=128, ppo_batch_size=128,
                         train_world={"mass_scale": [0.6, 1.4]})
    probe = make_env(config)
    size = probe.observation_space.shape[0]
    probe.close()
    vec = make_vec_env(config, Normalizer(np.zeros(size), np.ones(size)), n_envs=1)
    model = new_model(config, vec)
    model.learn(384, callback=WorldCurriculum(config.train_world, 1024))  # rollouts start at 0, 128, 256 steps
    world = vec.env_method("get_wrapper_attr", "world_config")[0].randomization.mass_scale
    assert world == pytest.approx((1.0 - 0.4 * 0.25, 1.0 + 0.4 * 0.25))
    vec.reset()  # a reset takes it: the episode's draw lies in the quarter-spread range
    env = vec.envs[0].unwrapped
    assert env.config.randomization.mass_scale == pytest.approx(world)
    assert np.all((env.world.mass_scale >= 0.9) & (env.world.mass_scale <= 1.1))
    vec.close()
    with pytest.raises(ValueError, match="slope_pitch"):
        WorldCurriculum({"slope_pitch": 0.1}, 100)
