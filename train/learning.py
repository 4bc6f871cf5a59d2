"""Behaviour cloning into the SB3 policy that PPO trains, DAgger, and PPO fine-tuning with a critic
warm-up and an optional curriculum on the training world; PPO from scratch (by default with the same
budget); checkpoints.

The student *is* ``model.policy`` of a :class:`stable_baselines3.PPO` (an ``ActorCriticPolicy``): BC fits
its Gaussian actor to the expert's actions by maximum likelihood, and PPO continues from those weights.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from .anchor import anchored
from .config import check_ppo_overrides
from .data import Normalizer, make_env
from .world import scaled_world


def _env_factory(config, normalizer, rank):
    def make():
        env = Monitor(make_env(config, normalizer, world=True))
        env.reset(seed=config.seed + 1000 * (rank + 1))
        return env
    return make


def make_vec_env(config, normalizer, n_envs: int | None = None):
    """PPO's vector env: ``n_envs`` normalised envs, in subprocesses (spawn) when more than one; with
    ``config.ppo_batched``, the native vector env of ``n_envs`` robots in this process
    (:func:`train.batched.batched_vec_env`)."""
    n = config.ppo_n_envs if n_envs is None else n_envs
    if config.ppo_batched:
        from .batched import batched_vec_env

        return batched_vec_env(config, normalizer, n)
    factories = [_env_factory(config, normalizer, i) for i in range(n)]
    return SubprocVecEnv(factories, start_method="spawn") if n > 1 else DummyVecEnv(factories)


def new_model(config, vec_env, learning_rate: float | None = None, seed: int | None = None,
              tensorboard_log=None, **overrides) -> PPO:
    """The PPO model whose ``policy`` is the student; ``tensorboard_log``: the directory of SB3's
    TensorBoard runs (None: no TensorBoard); ``overrides``: any of :data:`train.config.PPO_OVERRIDES`
    (checked by :func:`train.config.check_ppo_overrides`) over the config's ``ppo_*`` (SB3's defaults
    otherwise: gamma 0.99, gae_lambda 0.95, log_std_init 0); ``target_kl="off"``: no early stop."""
    check_ppo_overrides("overrides", overrides)
    overrides = dict(overrides) if learning_rate is None else {**overrides, "learning_rate": learning_rate}
    torch.manual_seed(config.seed if seed is None else seed)
    arch = list(config.net_arch)
    policy_kwargs = {"net_arch": {"pi": arch, "vf": arch}, "activation_fn": torch.nn.Tanh}
    if "log_std_init" in overrides:
        policy_kwargs["log_std_init"] = float(overrides.pop("log_std_init"))
    if overrides.get("target_kl") == "off":  # TOML has no null: "off" is SB3's None (no early stop)
        overrides["target_kl"] = None
    settings = {"learning_rate": config.ppo_learning_rate, "n_epochs": config.ppo_epochs,
                "clip_range": config.ppo_clip_range, "target_kl": config.ppo_target_kl, **overrides}
    return PPO("MlpPolicy", vec_env, n_steps=config.ppo_n_steps, batch_size=config.ppo_batch_size,
               seed=config.seed if seed is None else seed, policy_kwargs=policy_kwargs,
               tensorboard_log=None if tensorboard_log is None else str(tensorboard_log),
               device="cpu", verbose=0, **settings)


def behaviour_cloning(policy, obs, actions, epochs: int, batch_size: int, learning_rate: float, seed: int,
                      log=print, logger=None, first_step: int = 0) -> list:
    """Fit the policy's actor (mean and log std) to (normalised obs, expert action) pairs by maximum
    likelihood; returns the mean loss per epoch. Deterministic for a seed (one thread). ``logger``: an SB3
    logger (:func:`imitation_logger`) given ``imitation/nll`` and ``imitation/action_mse`` per epoch, at
    steps ``first_step`` + epoch."""
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    obs_t = torch.as_tensor(obs, dtype=torch.float32)
    act_t = torch.as_tensor(actions, dtype=torch.float32)
    critic = ("value_net", "mlp_extractor.value_net")
    params = [p for name, p in policy.named_parameters() if not name.startswith(critic)]
    optimizer = torch.optim.Adam(params, lr=learning_rate)
    policy.set_training_mode(True)
    history = []
    started = time.perf_counter()
    for epoch in range(epochs):
        order = rng.permutation(len(obs_t))
        total = 0.0
        for start in range(0, len(order), batch_size):
            idx = torch.as_tensor(order[start:start + batch_size])
            distribution = policy.get_distribution(obs_t[idx])
            loss = -distribution.log_prob(act_t[idx]).mean()
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(idx)
        history.append(total / len(order))
        report = epoch % max(1, epochs // 5) == 0 or epoch == epochs - 1
        if report or logger is not None:
            with torch.no_grad():
                mse = float(((policy.get_distribution(obs_t).distribution.mean - act_t) ** 2).mean())
        if logger is not None:
            logger.record("imitation/nll", history[-1])
            logger.record("imitation/action_mse", mse)
            logger.record("imitation/samples", len(obs_t))
            logger.dump(first_step + epoch)
        if report:
            log(f"  BC epoch {epoch + 1}/{epochs}: NLL {history[-1]:.3f}, action MSE {mse:.2e} "
                f"({time.perf_counter() - started:.1f} s)")
    policy.set_training_mode(False)
    return history


def student_function(policy):
    """Deterministic action of the policy for one normalised observation."""
    def act(obs):
        action, _ = policy.predict(obs, deterministic=True)
        return action
    return act


class LearningCurve(BaseCallback):
    """Mean episode return and length of the last episodes after every rollout: rows (timesteps, return,
    length), printed as progress."""

    def __init__(self, label: str, total: int, log=print):
        super().__init__()
        self.label, self.total, self.log = label, total, log
        self.rows = []
        """(timesteps, mean episode return, mean episode length) after each rollout."""
        self.seconds = []
        """Wall time [s] since the curve began, after each rollout."""
        self.started = time.perf_counter()

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        buffer = self.model.ep_info_buffer
        if buffer:
            ret = float(np.mean([e["r"] for e in buffer]))
            length = float(np.mean([e["l"] for e in buffer]))
        else:
            ret = length = float("nan")
        self.rows.append((int(self.model.num_timesteps), ret, length))
        self.seconds.append(time.perf_counter() - self.started)
        fps = self.model.num_timesteps / max(time.perf_counter() - self.started, 1e-9)
        self.log(f"  {self.label}: {self.model.num_timesteps}/{self.total} steps, episode return {ret:.1f}, "
                 f"length {length:.0f} ({fps:.0f} steps/s)")


class RewardTerms(BaseCallback):
    """The env's named reward terms (``info["reward_terms"]``) averaged over each rollout's steps, logged
    as ``reward_terms/<name>`` beside SB3's own ``rollout/`` and ``train/`` scalars."""

    def _on_rollout_start(self) -> None:
        self._sums, self._count = {}, 0

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            terms = info.get("reward_terms")
            if terms:
                for name, value in terms.items():
                    self._sums[name] = self._sums.get(name, 0.0) + float(value)
                self._count += 1
            batch = info.get("reward_terms_batch")  # a batched env's terms, summed over its robots
            if batch:
                for name, value in batch.items():
                    self._sums[name] = self._sums.get(name, 0.0) + value
                self._count += info["reward_terms_count"]
        return True

    def _on_rollout_end(self) -> None:
        for name, total in self._sums.items():
            self.logger.record(f"reward_terms/{name}", total / max(self._count, 1))


class WorldCurriculum(BaseCallback):
    """At each rollout's start, the training envs' world set to :func:`scaled_world` of ``world`` at
    fraction min(1, steps done / ``timesteps``), taken at each env's next reset (``set_world``); the
    fraction is logged as ``curriculum/world_fraction``."""

    def __init__(self, world: dict, timesteps: int):
        super().__init__()
        if int(timesteps) != timesteps or timesteps < 1:
            raise ValueError(f"timesteps must be a positive integer, got {timesteps!r}")
        scaled_world(world, 1.0)  # every keyword scalable, before any training
        self.world, self.timesteps = dict(world), int(timesteps)
        self.fraction = None

    def _on_rollout_start(self) -> None:
        fraction = min(1.0, self.model.num_timesteps / self.timesteps)
        if fraction != self.fraction:
            self.training_env.env_method("set_world", **scaled_world(self.world, fraction))
            self.fraction = fraction
        self.logger.record("curriculum/world_fraction", fraction)

    def _on_step(self) -> bool:
        return True


def imitation_logger(directory):
    """An SB3 logger writing TensorBoard events to ``directory`` (the BC and DAgger fits, evaluations)."""
    from stable_baselines3.common.logger import configure

    return configure(str(directory), ["tensorboard"])


def log_evaluation(logger, name: str, summary: dict, step: int) -> None:
    """The numbers of an evaluation summary as ``eval/<name>/<entry>`` scalars at ``step``."""
    if logger is None:
        return
    for key, value in summary.items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            logger.record(f"eval/{name}/{key.split(' [')[0].replace(' ', '_')}", float(value))
    logger.dump(step)


def _actor_parameters(policy):
    return [p for name, p in policy.named_parameters()
            if name.startswith(("mlp_extractor.policy_net", "action_net", "log_std"))]


def finetune(model: PPO, config, log=print) -> list:
    """PPO from the cloned policy: log std set to ``ppo_log_std`` (per action entry if a list), the
    critic warmed up alone for ``critic_warmup_timesteps`` (actor frozen), then PPO on everything for the
    rest of the budget — with ``ppo_anchor_kl``, under the KL penalty to the cloned policy
    (:mod:`train.anchor`, logged as ``train/anchor_kl``); with ``curriculum_timesteps``, the training
    world widened from the nominal over those steps. Returns the learning curve's rows (timesteps,
    episode return, episode length, anchor KL [nat]): the KL is the mean over the minibatches of the
    update before that rollout, nan where no anchored update ran (warm-up, or no anchor)."""
    with torch.no_grad():
        log_std = model.policy.log_std
        if isinstance(config.ppo_log_std, tuple) and len(config.ppo_log_std) != log_std.numel():
            raise ValueError(f"ppo_log_std has {len(config.ppo_log_std)} entries, the action {log_std.numel()}")
        log_std.copy_(torch.as_tensor(config.ppo_log_std, dtype=log_std.dtype).expand_as(log_std))
    curve = [LearningCurve("PPO fine-tuning", config.ppo_timesteps, log), RewardTerms()]
    if config.curriculum_timesteps and config.train_world:
        curve.append(WorldCurriculum(config.train_world, config.curriculum_timesteps))
    bar = config.progress_bar
    warmup = min(config.critic_warmup_timesteps, config.ppo_timesteps)
    actor = _actor_parameters(model.policy)
    for p in actor:
        p.requires_grad_(False)
    if warmup > 0:
        model.lr_schedule = lambda _: config.critic_warmup_learning_rate
        _learn(model, warmup, callback=curve, reset_num_timesteps=True, tb_log_name="finetune", progress_bar=bar)
        model.lr_schedule = lambda _: config.ppo_learning_rate
    for p in actor:
        p.requires_grad_(True)
    remaining = config.ppo_timesteps - model.num_timesteps
    kl = {}
    if remaining > 0:
        def learn(callbacks):
            _learn(model, remaining, callback=callbacks, reset_num_timesteps=warmup == 0, tb_log_name="finetune",
                   progress_bar=bar)
        if config.anchored:
            with anchored(model, config.ppo_anchor_kl) as anchor:
                anchor_log = AnchorLog(anchor)
                learn(curve + [anchor_log])
            for steps, value in anchor_log.rows:  # the first at a step count: the update before that rollout
                kl.setdefault(steps, value)
        else:
            learn(curve)
    return [(*row, kl.get(row[0], float("nan")), seconds) for row, seconds in zip(curve[0].rows, curve[0].seconds)]


class AnchorLog(BaseCallback):
    """The anchor's mean KL [nat] over each update's minibatches, as ``train/anchor_kl`` beside SB3's
    ``train/`` scalars of the same update, and in ``rows``: (timesteps, mean KL) at each record."""

    def __init__(self, anchor):
        super().__init__()
        self.anchor = anchor
        self.rows = []

    def _record(self) -> None:
        if self.anchor.mean_kl == self.anchor.mean_kl:  # an update has run since the last record
            self.logger.record("train/anchor_kl", self.anchor.mean_kl)
            self.rows.append((int(self.model.num_timesteps), self.anchor.mean_kl))
        self.anchor.reset_stats()

    def _on_rollout_end(self) -> None:
        self._record()

    def _on_training_end(self) -> None:
        self._record()

    def _on_step(self) -> bool:
        return True


def from_scratch(model: PPO, config, log=print) -> list:
    """PPO from a fresh policy for the config's ``scratch_budget`` env steps."""
    steps = config.scratch_budget
    curve = LearningCurve("PPO from scratch", steps, log)
    _learn(model, steps, callback=[curve, RewardTerms()], tb_log_name="scratch", progress_bar=config.progress_bar)
    return [(*row, float("nan"), seconds) for row, seconds in zip(curve.rows, curve.seconds)]


def _learn(model: PPO, steps: int, **kwargs) -> None:
    """``model.learn(steps, **kwargs)``, then the last update's train/ scalars written (SB3 writes an
    update's at the next rollout, which never comes after the last)."""
    model.learn(steps, **kwargs)
    model.logger.dump(model.num_timesteps)


# ---------------------------------------------------------------------- checkpoints
def save_checkpoint(model: PPO, normalizer: Normalizer, config, path) -> Path:
    """``<path>.zip`` (SB3), ``<path>.normalizer.npz`` and ``<path>.json`` (the config)."""
    path = Path(path)
    model.save(path.with_suffix(".zip"))
    normalizer.save(path.with_suffix(".normalizer.npz"))
    path.with_suffix(".json").write_text(json.dumps(config.to_dict(), indent=1, sort_keys=True))
    return path.with_suffix(".zip")


def checkpoint_stem(path) -> Path:
    """A saved policy's path without suffix (given without, or with ``.zip``, ``.json`` or ``.onnx``);
    FileNotFoundError naming the path unless :func:`save_checkpoint`'s files are there."""
    stem = Path(path)
    stem = stem.with_suffix("") if stem.suffix in (".zip", ".json", ".onnx") else stem
    missing = [suffix for suffix in (".zip", ".json", ".normalizer.npz") if not stem.with_suffix(suffix).is_file()]
    if missing:
        raise FileNotFoundError(f"no policy checkpoint at {stem} (no {', '.join(stem.name + m for m in missing)}): "
                                f"give the path of one train.pipeline saved, without suffix or with .zip, "
                                f"e.g. runs/spejbl_optimal/bc_dagger_ppo")
    return stem


def checkpoint_config(path) -> dict:
    """The training config (a dict, :meth:`~train.config.TrainConfig.to_dict`) saved beside the checkpoint
    ``path`` (:func:`checkpoint_stem`'s errors)."""
    return json.loads(checkpoint_stem(path).with_suffix(".json").read_text())


def load_checkpoint(path, env=None):
    """(model, normalizer) of :func:`save_checkpoint`. With ``env`` (a vector env or an env), its spaces
    must be the checkpoint's: a mismatch raises ValueError naming both."""
    path = Path(path)
    normalizer = Normalizer.load(path.with_suffix(".normalizer.npz"))
    model = PPO.load(path.with_suffix(".zip"), device="cpu")
    if env is not None:
        for name in ("observation_space", "action_space"):
            ours, theirs = getattr(model, name), getattr(env, name)
            if ours != theirs:
                raise ValueError(f"checkpoint {path.with_suffix('.zip')} was trained with {name} {ours}, "
                                 f"the env has {theirs}")
        # loaded with the env (not set_env): a model trained on 2 envs then runs, or trains on, 1
        vec = env if hasattr(env, "num_envs") else DummyVecEnv([lambda: env])
        model = PPO.load(path.with_suffix(".zip"), env=vec, device="cpu")
    return model, normalizer
