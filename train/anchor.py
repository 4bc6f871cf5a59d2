"""An anchor for PPO fine-tuning: a KL penalty that keeps the policy near the cloned one.

Why: the walking reward is nearly flat about the expert — the tracking kernels are exp(-5 e) with
e in rad^2, the torque cost weighs 0.05 — so in the nominal world most of PPO's normalised-advantage
gradient is noise, and the mean action random-walks away from the clone (measured: J_r 1.43 x the
expert's on SPEJBL, 3.5 x on planar7, README). The penalty

    beta * E_s[ KL(pi_theta(.|s) || pi_anchor(.|s)) ],  KL = sum_i (mu_i - mu_anchor,i)^2 / (2 sigma_i^2)

(the KL of two Gaussians with the policy's own std sigma, so a deviation is measured in exploration
steps, whatever the std), over each PPO minibatch's observations, pulls the mean back where the reward
does not consistently say otherwise — the KL-to-reference regularisation of fine-tuning from a prior
(as in RLHF's PPO, or DAPG's demonstration term).

How, without copying SB3's update loop: the policy's ``evaluate_actions`` (called once per minibatch
by ``PPO.train``) is wrapped to keep the minibatch's observations, and a step pre-hook on the policy's
optimizer adds the penalty's gradient to the PPO loss's before each step (after SB3's gradient clip of
its own loss). :func:`anchored` installs both for a block of training and removes them after, so a
saved checkpoint is a plain PPO.
"""
from __future__ import annotations

import copy
import math
from contextlib import contextmanager

import torch


class Anchor:
    """The penalty of a frozen copy of ``policy`` (the anchor, taken now) with weight ``weight`` [1/nat]
    — one number, or one per action entry (0: that entry free, say a timing entry the clone never
    used, whose KL at a small std would forbid it); ``last`` the last minibatch's mean KL [nat] over the
    weighted entries and ``mean_kl`` the mean since :meth:`reset_stats`."""

    def __init__(self, policy, weight):
        weights = [weight] if isinstance(weight, (int, float)) else list(weight)
        if not weights or not all(isinstance(w, (int, float)) and not isinstance(w, bool) and math.isfinite(w)
                                  and w >= 0 for w in weights) or not any(w > 0 for w in weights):
            raise ValueError(f"the anchor's weight must be a finite number > 0, or a list of finite numbers >= 0 "
                             f"not all 0, got {weight!r}")
        size = policy.action_space.shape[0]
        if len(weights) not in (1, size):
            raise ValueError(f"the anchor's weight has {len(weights)} entries, the action {size}")
        self.weight = float(weights[0]) if isinstance(weight, (int, float)) else tuple(float(w) for w in weights)
        self._weights = torch.as_tensor(weights, dtype=torch.float32).expand(size).clone()
        self._anchored = self._weights > 0
        self.policy = policy
        self.frozen = copy.deepcopy(policy)
        self.frozen.set_training_mode(False)
        for p in self.frozen.parameters():
            p.requires_grad_(False)
        self.observations = None
        self.last = float("nan")
        self.reset_stats()

    def reset_stats(self) -> None:
        self._sum, self._count = 0.0, 0

    @property
    def mean_kl(self) -> float:
        return self._sum / self._count if self._count else float("nan")

    def _squared(self, observations) -> torch.Tensor:
        """((mu - mu_anchor) / sigma)^2 (batch, n) at pi's std (differentiable in pi)."""
        distribution = self.policy.get_distribution(observations).distribution
        with torch.no_grad():
            anchor_mean = self.frozen.get_distribution(observations).distribution.mean
        std = distribution.stddev.detach()
        return ((distribution.mean - anchor_mean) / std) ** 2

    def kl(self, observations) -> torch.Tensor:
        """Mean over ``observations`` of KL(pi || pi_anchor) with pi's std, over the weighted entries [nat]
        (differentiable in pi)."""
        squared = self._squared(observations)
        return (squared if isinstance(self.weight, float) else squared[:, self._anchored]).sum(dim=-1).mean() / 2

    def add_gradient(self) -> None:
        """The penalty's gradient added into the parameters' ``.grad`` (the minibatch kept last)."""
        if self.observations is None:
            return
        if isinstance(self.weight, float):  # one weight: the arithmetic of the anchored runs before per-entry weights
            kl = self.kl(self.observations)
            (self.weight * kl).backward()
        else:
            squared = self._squared(self.observations)
            ((squared * self._weights.to(squared.dtype)).sum(dim=-1).mean() / 2).backward()
            kl = squared[:, self._anchored].sum(dim=-1).mean() / 2
        self.last = float(kl.detach())
        self._sum += self.last
        self._count += 1
        self.observations = None


@contextmanager
def anchored(model, weight: float):
    """Within the block, ``model`` (an SB3 PPO) trains with :class:`Anchor` (anchored at the policy as it is
    on entry; yielded); nothing of it is left on the model after."""
    anchor = Anchor(model.policy, weight)
    policy = model.policy
    evaluate = policy.evaluate_actions

    def evaluate_actions(observations, actions):
        anchor.observations = observations
        return evaluate(observations, actions)

    policy.evaluate_actions = evaluate_actions
    handle = policy.optimizer.register_step_pre_hook(lambda optimizer, args, kwargs: anchor.add_gradient())
    try:
        yield anchor
    finally:
        handle.remove()
        del policy.evaluate_actions  # the instance's wrapper: the class's method again
