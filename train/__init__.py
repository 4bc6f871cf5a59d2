"""Floor 3 of the house: expert datasets, behaviour cloning, PPO fine-tuning and evaluation.

It imports both lower floors (:mod:`reference`, :mod:`biped_envs`). Read top down:

* :mod:`train.config` — the configuration dataclass, from ``train/configs/<robot>.toml``;
* :mod:`train.data` — expert rollouts with DART noise, the observation normaliser, the env factory;
* :mod:`train.learning` — behaviour cloning into the SB3 PPO policy, DAgger, PPO fine-tuning with a
  critic warm-up, PPO from scratch, checkpoints;
* :mod:`train.evaluate` — distance, falls, torque cost per metre, ZMP margin, tracking, return;
* :mod:`train.pipeline` — ``python -m train.pipeline --robot spejbl --planner optimal [--quick]``.
"""
