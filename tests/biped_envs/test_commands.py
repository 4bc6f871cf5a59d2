"""Speed-command envs: a gait library walked under commands, through its transitions, in physics."""
from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs.command_report import stretches, walk
from biped_envs.experts import PlannerExpert
from biped_envs.gaits import reference_library
from biped_envs.registry import ENV_IDS, ROBOT_ENVS
from biped_envs.rewards import reward_progress

ROBOTS = tuple(ROBOT_ENVS)


def make(robot="dany_walker", **kwargs):
    return gym.make(ENV_IDS[robot], planner="library", **kwargs)


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_expert_follows_a_random_schedule_of_40_half_steps(robot):
    """The acceptance: registered defaults (reset noise, a random phase), no fall in 40 half steps, and
    over each stretch of one command, after a half step of settling, the measured speed within 5 %."""
    w = walk(robot, 40, seed=0)
    assert w.fell_at is None and w.half_steps == 40
    measured = stretches(w)
    assert len({round(c, 6) for c, _, _, _ in measured}) >= 3  # it did walk several speeds
    worst = max(abs(v / c - 1) for c, v, _, _ in measured)
    assert worst <= 0.05, [(round(c, 4), round(v, 4)) for c, v, _, _ in measured]
    # the reference moved one grid step per half step, and so through the transitions
    grid = np.array(w.grid_speeds)
    speeds = reference_library(robot).speeds
    steps = np.abs(np.diff(np.searchsorted(speeds, grid)))
    assert steps.max() == 1


def test_command_observation_and_info_agree_and_the_progress_term_tracks_the_command():
    env = make(command=0.15)
    obs, info = env.reset(seed=1)
    u = env.unwrapped
    layout = u.observation_layout
    assert info["command"]["speed"] == 0.15
    grid = u.commands.speeds
    assert info["command"]["grid_speed"] == grid[np.abs(grid - 0.15).argmin()]
    x_prev = u.frame.hip[0]
    for _ in range(30):
        obs, _, terminated, _, info = env.step(np.zeros(env.action_space.shape))
        assert not terminated
        assert obs in env.observation_space
        assert float(layout.get(obs, "command")[0]) == pytest.approx(0.15, rel=1e-6)
        assert float(layout.get(obs, "reference_speed")[0]) == pytest.approx(info["command"]["reference_speed"],
                                                                              rel=1e-6)
        assert info["command"]["half_step"] == int(u.gait.split(np.array([u.t]))[0][0])
        speed = (u.frame.hip[0] - x_prev) / u.dt
        x_prev = u.frame.hip[0]
        assert info["reward_terms"]["reward_progress"] == pytest.approx(
            u.config.reward.weights.progress * reward_progress(speed, 0.15), rel=1e-9)
    env.close()


def test_a_schedule_given_at_reset_is_walked_one_grid_step_per_half_step():
    env = make()
    u = env.unwrapped
    grid = u.commands.speeds
    commands = [grid[0]] * 2 + [grid[4]] * 8
    env.reset(seed=0, options={"command": commands})
    assert list(u.plan.speeds) == commands
    assert list(u.plan.schedule) == [0, 0, 1, 2, 3, 4, 4, 4, 4, 4]
    # a commanded speed off the grid is walked at the nearest grid speed
    env.reset(seed=0, options={"command": 0.5 * (grid[2] + grid[3]) + 1e-4})
    assert set(u.plan.schedule) == {3}
    with pytest.raises(ValueError, match="command"):
        env.reset(seed=0, options={"command": [0.1, -0.1]})
    env.close()


def test_a_range_draws_one_speed_per_episode_and_seeded_episodes_repeat_bit_for_bit():
    env = make(command=(0.05, 0.25))
    drawn = set()
    for seed in range(6):
        _, info = env.reset(seed=seed)
        v = info["command"]["speed"]
        assert 0.05 <= v <= 0.25
        drawn.add(v)
    assert len(drawn) == 6

    def rollout():
        obs, _ = env.reset(seed=11)
        out = [obs]
        for _ in range(20):
            out.append(env.step(np.full(env.action_space.shape, 0.1))[0])
        return np.array(out)

    assert np.array_equal(rollout(), rollout())
    env.close()


def test_the_speed_command_env_passes_the_checkers():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = make("spejbl")
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    env.close()


@pytest.mark.parametrize("kwargs, match", [
    ({"command": "fast"}, "command must be"),
    ({"command": -0.1}, "command must be"),
    ({"command": (0.3, 0.1)}, "command must be"),
    ({"command_hold": (1.5, 3.0)}, "command_hold"),
    ({"command_speeds": (2.0, 3.0)}, "nothing to command"),
    ({"speed": 0.2}, "speed commands"),
])
def test_bad_commands_are_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make(**kwargs)


def test_commands_need_a_library_and_a_library_env_refuses_experts_it_cannot_be():
    with pytest.raises(ValueError, match="gait library"):
        gym.make(ENV_IDS["dany_walker"], command=0.2)
    env = make(control="pd")
    with pytest.raises(ValueError, match="residual control with feedforward"):
        PlannerExpert(env)
    env.close()


def test_a_library_object_is_a_planner_and_planar7_commands_only_the_speeds_it_walks():
    library = reference_library("planar7")
    env = gym.make(ENV_IDS["planar7"], planner=library)
    speeds = env.unwrapped.commands.speeds
    assert speeds.max() <= 0.75 < library.speeds.max()
    assert len(speeds) >= 6
    env.close()
    with pytest.raises(ValueError, match="not 'planar7'"):
        gym.make(ENV_IDS["planar7"], planner=reference_library("spejbl"))


def test_the_reference_torso_of_a_ladder_is_its_placed_kinematics():
    """The fall check's reference (hip height, torso axis) from the per-piece tables placed on each
    half step's footprint, against the forward kinematics of the placed ladder."""
    from biped_envs.simulation import body_points
    from reference.kinematics import forward_kinematics

    env = make("spejbl")
    env.reset(seed=2)
    u = env.unwrapped
    gait, robot = u.gait, u.robot
    t = np.linspace(0.0, 12 * gait.half_period, 333)
    q = gait.sample(t)[0]
    frames = gait.root_pose(t, q)[:, None] @ forward_kinematics(robot, q)
    k = robot.torso_link
    hip = 0.5 * (frames[:, k, 2, 3] + frames[:, k + 1, 2, 3])
    up = frames[:, k, :3, :3] @ np.asarray(body_points(robot).up_in_torso)
    rows = u.torso_reference.at(t)
    assert np.abs(rows[:, 0] - hip).max() <= 2e-5  # linear between rows 1 ms apart
    assert np.abs(rows[:, 1:] - up).max() <= 2e-4
    assert math.isfinite(u.reference_hip_height(3.0))
    env.close()
