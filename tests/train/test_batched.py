"""SB3 on the native vector env (train.batched.BatchedVecEnv): the VecEnv contract (seeds, normalised
observations, terminal observations of ended episodes), VecNormalize and VecMonitor over it, and PPO
learning on it — a trained policy's episodes against the same run with a learning rate of 0, so that
the episodes' selection (short ones end first) is not taken for learning."""
import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs import ENV_IDS
from train.batched import BatchedVecEnv
from train.data import Normalizer


def make_vec(count, **kwargs):
    return gym.make_vec(ENV_IDS["spejbl"], num_envs=count, vectorization_mode="vector_entry_point", **kwargs)


def test_the_vec_env_contract_seeds_normalises_and_hands_over_terminal_observations():
    vec = make_vec(4, max_episode_steps=6)
    raw = make_vec(4)
    raw_obs, _ = raw.reset(seed=5)
    normalizer = Normalizer(mean=raw_obs.mean(axis=0), std=np.full(raw_obs.shape[1], 2.0))
    env = BatchedVecEnv(vec, normalizer, seed=5)
    assert env.num_envs == 4 and env.action_space == vec.single_action_space
    obs = env.reset()
    np.testing.assert_array_equal(obs, normalizer(raw_obs))  # robot i seeded 5 + i, normalised
    assert env.observation_space.contains(obs[0, :])
    actions = np.zeros((4, 12), dtype=np.float32)
    for step in range(6):
        obs, rewards, dones, infos = env.step(actions)
        raw_obs, raw_rewards, *_ = raw.step(actions)
        assert rewards.dtype == np.float32 and np.allclose(rewards, raw_rewards)
        assert infos[0]["reward_terms_count"] == 4
        assert infos[0]["reward_terms_batch"]["reward_alive"] == pytest.approx(4 * biped_envs_alive())
    assert dones.all()  # the time limit of 6 control steps
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"]
        np.testing.assert_array_equal(info["terminal_observation"], normalizer(raw_obs[i]))  # the ended episode's
        assert not np.array_equal(obs[i, :], info["terminal_observation"])  # the returned one is the next episode's
    with pytest.raises(ValueError, match="every robot"):
        env.env_method("reset", indices=[0])
    env.close()
    raw.close()
    with pytest.raises(ValueError, match="SAME_STEP"):
        BatchedVecEnv(gym.make_vec(ENV_IDS["spejbl"], num_envs=2, vectorization_mode="sync"))


def biped_envs_alive() -> float:
    """The alive term's weight (each robot's alive term is its weight x 1)."""
    from biped_envs.config import RewardWeights

    return RewardWeights().alive


def test_vec_normalize_and_vec_monitor_wrap_it():
    env = VecMonitor(VecNormalize(BatchedVecEnv(make_vec(3, max_episode_steps=4), seed=0)))
    env.reset()
    for _ in range(8):
        _, _, dones, infos = env.step(np.zeros((3, 12), dtype=np.float32))
        if dones.any():
            assert all("episode" in infos[i] for i in np.flatnonzero(dones))
    assert env.venv.obs_rms.count > 8  # VecNormalize saw every robot's observations
    env.close()


def _final_return(learning_rate: float, seed: int) -> float:
    """PPO on 32 robots for 40k steps from a policy of std 1: the mean return of the last episodes."""
    torch.set_num_threads(1)
    env = VecMonitor(BatchedVecEnv(make_vec(32, max_episode_steps=100), seed=seed))
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=256, seed=seed, device="cpu", learning_rate=learning_rate,
                policy_kwargs={"log_std_init": 0.0, "net_arch": [64, 64]})
    returns = []

    class Returns(BaseCallback):
        def _on_step(self):
            return True

        def _on_rollout_end(self):
            returns.append(float(np.mean([e["r"] for e in self.model.ep_info_buffer])))

    model.learn(40_000, callback=Returns())
    env.close()
    return returns[-1]


def test_ppo_on_the_vector_env_raises_its_return_over_an_unlearning_control():
    """PPO (lr 1e-3) learns in 40k steps what the same run at lr 0 does not (measured: final returns 16.0 and
    15.8 against 10.2 and 10.7 over seeds 0, 1; the first rollouts' 7.6, 7.3 rise in both, from which
    episodes end first)."""
    learned, control = _final_return(1e-3, 0), _final_return(0.0, 0)
    assert learned > 1.3 * control, (learned, control)


def test_a_batched_collection_is_the_single_envs_episode_by_episode():
    """Without DART noise the vector env's collection (its episodes side by side, the expert relabelling the
    batch in one call) equals the single MuJoCo env's episode after episode, bit for bit; with noise and a
    student driving, each episode's samples stay in order and within the action space."""
    from train.config import load_config, with_engine
    from train.data import collect

    single = with_engine(load_config("spejbl", quick=True), "mujoco")
    batched = with_engine(single, batched=8)
    alone = collect(single, 3, 40, 0.0, 5, log=lambda *a: None)
    together = collect(batched, 3, 40, 0.0, 5, log=lambda *a: None)
    assert all(np.array_equal(alone[k], together[k]) for k in alone)
    # a student that throws the robots down: episodes of different lengths, each cut at its fall as collect's
    def throw(obs):  # a function of each observation alone: full joint targets of the signs of its joints
        return np.where(np.asarray(obs)[..., :12] >= 0, 1.0, -1.0).astype(np.float32)

    alone = collect(single, 3, 80, 0.0, 5, student=throw, normalizer=lambda o: o, log=lambda *a: None)
    together = collect(batched, 3, 80, 0.0, 5, student=throw, normalizer=lambda o: o, log=lambda *a: None)
    lengths = np.bincount(together["episode"])
    assert lengths.max() < 80 and all(np.array_equal(alone[k], together[k]) for k in alone)
    noisy = collect(batched, 2, 30, 0.1, 5, log=lambda *a: None)
    assert np.abs(noisy["executed"]).max() <= 1.0 and not np.array_equal(noisy["executed"], noisy["actions"])
