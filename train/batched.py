"""Stable-Baselines3 on the native vector env: one process, N robots a call.

:class:`BatchedVecEnv` is SB3's :class:`~stable_baselines3.common.vec_env.VecEnv` over a Gymnasium vector env
with SAME_STEP autoreset (:class:`biped_envs.vector_env.BipedWalkVectorEnv`): its observations optionally
normalised by the pipeline's fixed :class:`~train.data.Normalizer` (or wrap it in SB3's ``VecNormalize``),
each robot's ended episode's last observation in its info as ``terminal_observation`` (SB3's
bootstrapping of a truncated episode reads it) with ``TimeLimit.truncated``, and the reward terms of the
batch, summed over the robots, for :class:`train.learning.RewardTerms`. Wrap it in ``VecMonitor`` for
SB3's episode statistics.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv


def batched_vec_env(config, normalizer, count: int):
    """PPO's env of a :class:`~train.config.TrainConfig` with ``ppo_batched``: its training world's native
    vector env of ``count`` robots, normalised, with SB3's episode statistics (VecMonitor). Seeded as SB3
    seeds its vector envs: the model's seed s (``PPO(seed=s)``, :func:`train.learning.new_model`) gives
    robot i the seed s + i at the first reset, as a DummyVecEnv's or SubprocVecEnv's env i; seed + 1000 + i
    if the env is used unseeded."""
    from stable_baselines3.common.vec_env import VecMonitor

    from .data import env_keywords

    vec = gym.make_vec(config.env_id, num_envs=count, vectorization_mode="vector_entry_point",
                       threads=batch_threads(), **env_keywords(config, world=True))
    return VecMonitor(BatchedVecEnv(vec, normalizer, seed=config.seed + 1000))  # PPO(seed=s) then seeds s + i


def batch_threads() -> int:
    """The MuJoCo batch's threads for a run in this process: the CPUs Ray assigned to it when it runs as a
    Ray task (a sweep's run: 1, so that runs side by side do not share cores twice over), else 0 (every
    core)."""
    import sys

    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized() and ray.get_runtime_context().worker.mode == ray.WORKER_MODE:
        cpus = ray.get_runtime_context().get_assigned_resources().get("CPU")
        if cpus:
            return max(1, int(cpus))
    return 0


class BatchedVecEnv(VecEnv):
    """SB3's vector-env interface over a Gymnasium vector env stepping every robot in one call.

    Args:
        vec: a Gymnasium VectorEnv with ``metadata["autoreset_mode"] == AutoresetMode.SAME_STEP``.
        normalizer: a :class:`~train.data.Normalizer` applied to every observation (None: raw).
        seed: the first reset's seed (robot i: seed + i) unless :meth:`seed` gives others first (SB3's model
            does); None: unseeded.
    """

    def __init__(self, vec, normalizer=None, seed: int | None = None):
        mode = vec.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ValueError(f"vec must reset its robots in the step that ends their episode (autoreset_mode "
                             f"SAME_STEP), got {mode!r}")
        self.vec, self.normalizer = vec, normalizer
        space = vec.single_observation_space
        if normalizer is not None:
            low, high = normalizer(space.low), normalizer(space.high)
            space = gym.spaces.Box(np.minimum(low, high), np.maximum(low, high), dtype=np.float32)
        super().__init__(vec.num_envs, space, vec.single_action_space)
        self._first_seed = seed
        self._actions = None

    def _normalized(self, obs) -> np.ndarray:
        return obs if self.normalizer is None else self.normalizer(obs)

    def reset(self):
        """Every robot's new episode: seeded by :meth:`seed`'s seeds if it was called since the last reset
        (SB3 calls it with the model's seed), else at the first reset by the constructor's ``seed`` (robot
        i: seed + i), else from each robot's own generator."""
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        if seeds is None and self._first_seed is not None:
            seeds = [self._first_seed + i for i in range(self.num_envs)]
        self._first_seed = None  # the first reset only, whatever seeded it
        obs, _ = self.vec.reset(seed=seeds)
        self._reset_seeds()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._normalized(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.vec.step(self._actions)
        dones = terminated | truncated
        infos = [{} for _ in range(self.num_envs)]
        if "reward_terms" in info:  # summed over the robots: one entry for the whole batch
            infos[0]["reward_terms_batch"] = {name: float(np.sum(value)) for name, value in info["reward_terms"].items()
                                              if not name.startswith("_")}
            infos[0]["reward_terms_count"] = self.num_envs
        if dones.any():
            final = self._normalized(info["final_obs"])
            for i in np.flatnonzero(dones):
                infos[i]["terminal_observation"] = final[i]
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return self._normalized(obs), rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.vec.close()

    # the attribute calls SB3 makes of its envs: answered for every robot by the one vector env
    def get_attr(self, attr_name: str, indices=None) -> list:
        value = getattr(self.vec.unwrapped, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        if indices is not None and list(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError(f"set_attr sets {attr_name!r} for every robot of the batch at once, got indices {indices}")
        setattr(self.vec.unwrapped, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        if indices is not None and list(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError(f"env_method calls {method_name!r} for every robot of the batch at once, "
                             f"got indices {indices}")
        result = getattr(self.vec.unwrapped, method_name)(*method_args, **method_kwargs)
        return [result for _ in range(self.num_envs)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list:
        return [False for _ in self._get_indices(indices)]
