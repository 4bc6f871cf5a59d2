"""The imitation teacher (TrainConfig.teacher, train.data.make_teacher): the planner's expert or the
waiting clock, which slows the reference after a backward push; bad teachers are refused."""
import math

import numpy as np
import pytest

from biped_envs.timing import WaitingClock
from train.config import TrainConfig
from train.data import make_env, make_teacher


def test_the_waiting_clock_teacher_slows_the_reference_after_a_backward_push():
    config = TrainConfig(robot="planar7", control="residual", teacher="waiting_clock",
                         env_kwargs={"feedforward": True, "timing_scale": 0.5})
    env = make_env(config, max_episode_steps=10 ** 5)
    teacher = make_teacher(config, env)
    assert isinstance(teacher, WaitingClock)
    hp = env.unwrapped.gait.half_period
    obs, _ = env.reset(seed=0, options={"push": {"time": 2 * hp, "dv": 0.2, "direction": math.pi, "duration": 0.1}})
    first, _ = teacher.predict(obs)
    assert first[-1] == 0.0  # no lag at the start
    timing = []
    for _ in range(int(3 * hp / env.unwrapped.dt)):
        action, _ = teacher.predict(obs)
        timing.append(action[-1])
        obs, _, terminated, _, _ = env.step(action)
        assert not terminated
    before, after = np.array(timing[:int(2 * hp / env.unwrapped.dt)]), np.array(timing[-20:])
    assert np.abs(before).max() < 0.2 and after.mean() < -0.1  # pushed behind: the clock waits
    env.close()


def test_bad_teachers_are_refused():
    with pytest.raises(ValueError, match="teacher must be one of"):
        TrainConfig(teacher="oracle")
    with pytest.raises(ValueError, match="timing_scale"):
        TrainConfig(robot="planar7", teacher="waiting_clock")
