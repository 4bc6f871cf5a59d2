"""The env configuration: one tree, every field a keyword, validated in one place."""
from dataclasses import fields

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs.config import GROUPS, EnvConfig, RewardScales, RewardWeights
from biped_envs.registry import ROBOT_ENVS
from biped_envs.rewards import TERMS


def test_every_nested_field_has_one_keyword_and_they_do_not_collide():
    table = EnvConfig.keywords()
    fields_count = sum(len(fields(g)) for g in (*GROUPS.values(), RewardWeights, RewardScales))
    assert len(table) == fields_count  # no two fields share a keyword
    top = {f.name for f in fields(EnvConfig)} - set(GROUPS) - {"reward"}  # the keywords of EnvConfig itself
    assert top == {"robot", "planner", "step_duration", "speed"} and not set(table) & top


def test_the_reward_weights_are_the_terms():
    assert tuple(f.name for f in fields(RewardWeights)) == TERMS


def test_flat_keywords_round_trip_and_reach_the_env():
    config = EnvConfig.from_kwargs(robot="dany_walker", frame_skip=4, reset_noise_scale=0.02, fall_tilt=0.5,
                                   progress=0.7, tracking_joint_velocity_scale=0.2, control="pd")
    assert EnvConfig.from_kwargs(**config.to_kwargs()) == config
    env = gym.make(ROBOT_ENVS["dany_walker"].env_id, frame_skip=4, reset_noise_scale=0.02, fall_tilt=0.5,
                   progress=0.7, tracking_joint_velocity_scale=0.2, control="pd")
    assert env.unwrapped.config == config
    assert env.unwrapped.dt == pytest.approx(0.004)
    env.close()


@pytest.mark.parametrize("robot", list(ROBOT_ENVS))
def test_the_pd_bandwidth_defaults_to_the_robot_table(robot):
    env = gym.make(ROBOT_ENVS[robot].env_id)
    assert env.unwrapped.config.control.pd_frequency == ROBOT_ENVS[robot].pd_frequency
    assert env.unwrapped.controller.schedule.frequency == ROBOT_ENVS[robot].pd_frequency
    env.close()
    assert EnvConfig.from_kwargs(robot=robot).replace(robot="planar7").control.pd_frequency == 20.0


def test_errors_name_the_keyword_the_value_and_what_is_allowed():
    with pytest.raises(ValueError, match=r"frame_skip must be an integer in \[1, 1000\], got 0 \(int\)"):
        EnvConfig.from_kwargs(frame_skip=0)
    with pytest.raises(ValueError, match=r"stance_ankle_gain must be a finite number in \(0.0, 1.0\], got 1.5"):
        EnvConfig.from_kwargs(stance_ankle_gain=1.5)
    with pytest.raises(ValueError, match=r"feedforward must be a bool \(True or False\), got 'yes' \(str\)"):
        EnvConfig.from_kwargs(feedforward="yes")
    with pytest.raises(ValueError, match=r"control must be one of \('torque', 'pd', 'residual'\)"):
        EnvConfig.from_kwargs(control="position")
    with pytest.raises(ValueError, match="unknown keyword"):
        EnvConfig.from_kwargs(tracking_everything=1.0)
    with pytest.raises(ValueError, match="2 zeta w dt"):
        EnvConfig.from_kwargs(pd_frequency=400.0)


def test_values_are_normalised_to_plain_python_types():
    config = EnvConfig.from_kwargs(frame_skip=np.int32(3), sim_timestep=np.float32(0.002), feedforward=np.bool_(False))
    assert type(config.sim.frame_skip) is int and type(config.sim.timestep) is float
    assert config.control.feedforward is False
