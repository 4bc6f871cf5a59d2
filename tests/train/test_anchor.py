"""The fine-tuning's anchor (train.anchor): its KL is the Gaussians' closed form, its gradient reaches
PPO's steps and holds the policy near the anchor (against the same PPO without it), nothing of it is
left on the model after, and bad weights are refused."""
import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

from train.anchor import Anchor, anchored
from train.config import TrainConfig


def _model(seed=0, log_std=-1.0):
    torch.manual_seed(seed)
    return PPO("MlpPolicy", gym.make("Pendulum-v1"), n_steps=256, batch_size=64, n_epochs=5, learning_rate=3e-3,
               seed=seed, device="cpu", policy_kwargs={"log_std_init": log_std, "net_arch": [32, 32]})


def _observations(n=200, seed=1):
    rng = np.random.default_rng(seed)
    theta, rate = rng.uniform(-np.pi, np.pi, n), rng.uniform(-8, 8, n)
    return torch.as_tensor(np.stack([np.cos(theta), np.sin(theta), rate], axis=1), dtype=torch.float32)


def test_the_kl_is_the_closed_form_of_two_gaussians_of_the_policys_std():
    model = _model(log_std=-2.0)
    anchor = Anchor(model.policy, weight=1.0)
    obs = _observations()
    assert float(anchor.kl(obs).detach()) == pytest.approx(0.0, abs=1e-12)
    with torch.no_grad():
        model.policy.action_net.bias += 0.05  # every mean shifted by 0.05
    sigma = np.exp(-2.0)
    assert float(anchor.kl(obs).detach()) == pytest.approx(0.05 ** 2 / (2 * sigma ** 2), rel=1e-5)


def _drift(weight):
    """The policy's mean-action RMS change over 4 PPO updates on Pendulum, with the anchor at ``weight``."""
    model = _model()
    obs = _observations()
    with torch.no_grad():
        before = model.policy.get_distribution(obs).distribution.mean.clone()
    if weight:
        with anchored(model, weight) as anchor:
            model.learn(1024)
        assert anchor.last == anchor.last and anchor.last >= 0  # the hook ran
    else:
        model.learn(1024)
    with torch.no_grad():
        after = model.policy.get_distribution(obs).distribution.mean
    return float(((after - before) ** 2).mean().sqrt()), model


def test_the_anchor_holds_the_policy_near_the_clone_and_leaves_nothing_behind():
    free, _ = _drift(0.0)
    held, model = _drift(50.0)
    assert free > 0.05  # PPO moves the mean at this learning rate...
    assert held < 0.3 * free  # ...and the penalty's gradient reaches its steps
    assert "evaluate_actions" not in vars(model.policy)  # the class's method again
    assert not model.policy.optimizer._optimizer_step_pre_hooks


@pytest.mark.parametrize("weight", [-1.0, float("nan"), float("inf"), True])
def test_bad_anchor_weights_are_refused(weight):
    with pytest.raises(ValueError, match="ppo_anchor_kl"):
        TrainConfig(ppo_anchor_kl=weight)
    if weight is not True:
        with pytest.raises(ValueError, match="anchor's weight"):
            Anchor(_model().policy, weight)


class _TwoActions(gym.Env):
    """A do-nothing env with a 2-entry action, for the per-entry weights."""
    observation_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(3, np.float32), {}

    def step(self, action):
        return np.zeros(3, np.float32), 0.0, False, False, {}


def test_per_entry_weights_leave_a_zero_weight_entry_free():
    torch.manual_seed(0)
    model = PPO("MlpPolicy", _TwoActions(), n_steps=64, batch_size=32, seed=0, device="cpu",
                policy_kwargs={"log_std_init": -2.0, "net_arch": [16]})
    anchor = Anchor(model.policy, weight=[2.0, 0.0])
    obs = torch.as_tensor(np.random.default_rng(0).uniform(-1, 1, (50, 3)), dtype=torch.float32)
    with torch.no_grad():
        model.policy.action_net.bias += torch.tensor([0.05, 0.1])
    sigma = np.exp(-2.0)
    assert float(anchor.kl(obs).detach()) == pytest.approx(0.05 ** 2 / (2 * sigma ** 2), rel=1e-5)  # entry 0 only
    model.policy.optimizer.zero_grad()
    anchor.observations = obs
    anchor.add_gradient()
    grad = model.policy.action_net.bias.grad
    # d/db0 of 2 x (b0 shift)^2 / (2 sigma^2) = 2 x 0.05 / sigma^2; entry 1 feels nothing
    assert float(grad[0]) == pytest.approx(2.0 * 0.05 / sigma ** 2, rel=1e-4)
    assert float(grad[1]) == 0.0
    with pytest.raises(ValueError, match="3 entries, the action 2"):
        Anchor(model.policy, weight=[1.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="anchor's weight"):
        Anchor(model.policy, weight=[0.0, 0.0])
    assert TrainConfig(ppo_anchor_kl=[0.1, 0.0]).ppo_anchor_kl == (0.1, 0.0)
    with pytest.raises(ValueError, match="ppo_anchor_kl"):
        TrainConfig(ppo_anchor_kl=[0.1, -1.0])
