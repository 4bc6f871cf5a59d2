"""Floor 3 of the house: expert datasets, behaviour cloning, PPO fine-tuning and evaluation.

It imports both lower floors (:mod:`reference`, :mod:`biped_envs`). The training pipeline arrives with
the imitation/PPO issue; until then this package holds no code.
"""
