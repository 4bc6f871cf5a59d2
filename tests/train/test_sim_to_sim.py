"""The sim-to-sim table runs a checkpoint in its own task on both engines, and the expert alike."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from train.config import load_config
from train.data import Normalizer, make_env
from train.learning import new_model, save_checkpoint
from train.sim_to_sim import expert_rows, policy_rows


@pytest.mark.parametrize("trained_in", ["pybullet", "mujoco"])
def test_a_zero_residual_policy_is_the_expert_on_both_engines(tmp_path, trained_in):
    """A policy whose action is 0 in residual control with the env's feed-forward is the expert's law:
    its rows equal the expert's on each engine (the same start, the same torques), whichever engine it
    was saved from — the table changes the engine and nothing else of the checkpoint's task."""
    config = load_config("spejbl", quick=True, control="residual",
                         env_kwargs={"feedforward": True, "engine": trained_in})
    env = make_env(config)
    normalizer = Normalizer.fit([env.reset(seed=s)[0] for s in range(3)])
    model = new_model(config, DummyVecEnv([lambda: make_env(config, normalizer)]))
    with torch.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.zero_()
    path = save_checkpoint(model, normalizer, config, tmp_path / "zero").with_suffix("")
    env.close()
    policy = policy_rows(str(path), half_steps=4)
    expert = expert_rows("spejbl", "optimal", half_steps=4)
    assert [r["run in"] for r in policy] == ["pybullet", "mujoco"] and {r["trained in"] for r in policy} == {trained_in}
    for p, e in zip(policy, expert):
        assert p["half steps"] == pytest.approx(4.0, abs=0.02) and p["falls"] == 0
        for key in ("speed / reference", "CoP inside [%]", "J_r measured / planned", "normal force measured / planned"):
            assert p[key] == e[key], key
    # and the engines differ: the same law walks measurably differently on them
    assert not np.isclose(policy[0]["J_r measured / planned"], policy[1]["J_r measured / planned"], rtol=1e-3)
