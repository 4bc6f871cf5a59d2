"""Expert datasets with DART noise, the fixed observation normalisation, and the env factory.

A dataset holds raw observations (what the expert reads), the expert's noise-free actions (the labels)
and the actions executed (label + DART noise), with the metadata that made it.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

import biped_envs


@dataclass(frozen=True)
class Normalizer:
    """Observation normalisation (obs - mean) / std, fixed from the first expert dataset."""

    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def fit(cls, obs, floor: float = 1e-2) -> "Normalizer":
        """Mean and std of the observations; std floored at ``floor`` (SI units), so that an entry the
        expert barely moves is not magnified when the student's states stray from it."""
        obs = np.asarray(obs, dtype=np.float64)
        return cls(obs.mean(axis=0), np.maximum(obs.std(axis=0), floor))

    def __call__(self, obs) -> np.ndarray:
        return ((np.asarray(obs, dtype=np.float64) - self.mean) / self.std).astype(np.float32)

    def save(self, path) -> None:
        np.savez(path, mean=self.mean, std=self.std)

    @classmethod
    def load(cls, path) -> "Normalizer":
        with np.load(path) as f:
            return cls(f["mean"], f["std"])


class NormalizedObservation(gym.ObservationWrapper):
    """The env with its observations normalised by a fixed :class:`Normalizer`; ``raw_obs`` keeps the
    last raw observation (the expert reads it)."""

    def __init__(self, env, normalizer: Normalizer):
        super().__init__(env)
        self.normalizer = normalizer
        space = env.observation_space
        low, high = normalizer(space.low), normalizer(space.high)
        self.observation_space = gym.spaces.Box(np.minimum(low, high), np.maximum(low, high), dtype=np.float32)
        self.raw_obs = None

    def observation(self, obs):
        self.raw_obs = obs
        return self.normalizer(obs)


def env_keywords(config, world: bool = False, **extra) -> dict:
    """The ``gym.make`` keywords of the config's env (``world``: in the training world)."""
    return dict(config.env_kwargs, **(config.train_world if world else {}), control=config.control,
                planner=config.planner, **extra)


def make_env(config, normalizer: Normalizer | None = None, max_episode_steps: int | None = None,
             world: bool = False, **extra):
    """The config's env (gym.make), normalised if a normaliser is given; ``world``: in the training world
    (``config.train_world``'s randomisation and pushes), else the nominal task."""
    kwargs = env_keywords(config, world, **extra)
    if max_episode_steps is not None:
        kwargs["max_episode_steps"] = max_episode_steps
    env = gym.make(config.env_id, **kwargs)
    return env if normalizer is None else NormalizedObservation(env, normalizer)


def make_teacher(config, env):
    """The expert that labels ``env``'s states (``config.teacher``), with an SB3-like ``predict``."""
    if config.teacher == "waiting_clock":
        from biped_envs.timing import WaitingClock

        return WaitingClock(env)
    return biped_envs.make_expert(env)


def collect(config, episodes: int, steps: int, dart_sigma: float, seed: int, student=None, normalizer=None,
            log=print) -> dict:
    """Roll out the expert (or ``student``, a function of the normalised obs) and label every visited
    state with the expert's action. The executed action is the expert's (or the student's) plus Gaussian
    noise of std ``dart_sigma``, clipped to the action space. With ``config.ppo_batched`` the episodes run
    side by side on the native vector env (:func:`collect_batched`)."""
    if config.ppo_batched:
        return collect_batched(config, episodes, steps, dart_sigma, seed, student, normalizer, log)
    env = make_env(config, max_episode_steps=steps, world=config.imitate_in_train_world)
    expert = make_teacher(config, env)
    rng = np.random.default_rng(seed)
    obs_list, labels, executed, episode = [], [], [], []
    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e)
        for _ in range(steps):
            label, _ = expert.predict(obs, deterministic=True)
            act = label if student is None else student(normalizer(obs))
            act = np.clip(act + dart_sigma * rng.standard_normal(act.shape), -1.0, 1.0).astype(np.float32)
            obs_list.append(obs)
            labels.append(label)
            executed.append(act)
            episode.append(e)
            obs, _, term, trunc, _ = env.step(act)
            if term or trunc:
                break
        log(f"  {'expert' if student is None else 'student'} episode {e + 1}/{episodes}: {len(obs_list)} samples")
    env.close()
    return {"obs": np.array(obs_list, dtype=np.float32), "actions": np.array(labels, dtype=np.float32),
            "executed": np.array(executed, dtype=np.float32), "episode": np.array(episode, dtype=np.int64)}


def collect_batched(config, episodes: int, steps: int, dart_sigma: float, seed: int, student=None, normalizer=None,
                    log=print) -> dict:
    """:func:`collect` on the native vector env: the ``episodes`` episodes as its robots, side by side (robot
    e seeded ``seed + e``, as :func:`collect`'s episode e), each labelled by the expert — every robot's
    state relabelled in one call — and driven by it or by ``student`` (one call for the batch), with the
    DART noise; each robot's samples up to its episode's end, the episodes in order."""
    if config.teacher != "planner":
        raise ValueError(f"a batched collection's teacher is the planner's expert, got teacher={config.teacher!r}")
    from .batched import batch_threads

    vec = gym.make_vec(config.env_id, num_envs=episodes, vectorization_mode="vector_entry_point",
                       max_episode_steps=steps, threads=batch_threads(),
                       **env_keywords(config, world=config.imitate_in_train_world))
    try:
        task = vec.unwrapped.task
        if not task.gait.periodic:
            raise ValueError("a batched collection needs a cyclic gait (a speed ladder's expert reads its env's "
                             "episode)")
        expert = biped_envs.make_expert(task)
        rng = np.random.default_rng(seed)
        obs, _ = vec.reset(seed=seed)
        alive = np.ones(episodes, dtype=bool)
        rows = []  # (which robots are still in their episode, obs, label, executed) at each step
        for _ in range(steps):
            labels, _ = expert.predict(obs, deterministic=True)
            act = labels if student is None else student(normalizer(obs))
            act = np.clip(act + dart_sigma * rng.standard_normal(act.shape), -1.0, 1.0).astype(np.float32)
            rows.append((alive.copy(), obs.copy(), labels, act))
            obs, _, terminated, truncated, _ = vec.step(act)
            alive &= ~(terminated | truncated)
            if not alive.any():
                break
    finally:  # the batch's threads and simulations, whatever happened
        vec.close()
    kept = np.stack([r[0] for r in rows], axis=1)  # (episodes, steps taken)
    pick = lambda j: np.stack([r[j] for r in rows], axis=1)[kept]  # noqa: E731  (episode-major order)
    episode = np.repeat(np.arange(episodes), kept.sum(axis=1))
    log(f"  {'expert' if student is None else 'student'}: {episodes} episodes side by side, {kept.sum()} samples")
    return {"obs": pick(1).astype(np.float32), "actions": pick(2).astype(np.float32),
            "executed": pick(3).astype(np.float32), "episode": episode.astype(np.int64)}


def save_dataset(path, data: dict, metadata: dict) -> None:
    """``.npz`` with the arrays and a ``metadata`` JSON string (robot, planner, env kwargs, seed, ...)."""
    np.savez_compressed(path, metadata=json.dumps(metadata, sort_keys=True), **data)


def load_dataset(path):
    """(arrays, metadata) of :func:`save_dataset`."""
    with np.load(Path(path), allow_pickle=False) as f:
        data = {k: f[k] for k in f.files if k != "metadata"}
        metadata = json.loads(str(f["metadata"]))
    return data, metadata
