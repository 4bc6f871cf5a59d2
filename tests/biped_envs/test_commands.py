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


def test_observation_info_and_reward_read_the_command_at_the_right_step_across_a_change():
    """The observation and info: the half step the robot is now in; the progress term: the command the
    step was taken under (the observation's before it)."""
    env = make(progress=1.0, max_episode_steps=10 ** 6)
    u = env.unwrapped
    grid = u.commands.speeds
    obs, info = env.reset(seed=0, options={"command": [grid[1]] * 2 + [grid[2]] * 4})
    layout = u.observation_layout
    seen = []
    while u.t < 3.2 * u.gait.half_period:
        command_before = float(layout.get(obs, "command")[0])
        x_prev = u.frame.hip[0]
        obs, _, _, _, info = env.step(np.zeros(env.action_space.shape))
        k = int(u.gait.split(np.array([u.t]))[0][0])
        assert info["command"]["half_step"] == k
        assert float(layout.get(obs, "command")[0]) == pytest.approx(u.plan.command(k), rel=1e-6)
        assert info["command"]["speed"] == u.plan.command(k)
        speed = (u.frame.hip[0] - x_prev) / u.dt
        assert info["reward_terms"]["reward_progress"] == pytest.approx(reward_progress(speed, command_before),
                                                                         rel=1e-6)
        seen.append((command_before, info["command"]["speed"]))
    # the command changed under the walk (at the start of half step 2), the observation first
    assert (pytest.approx(grid[1], rel=1e-6), grid[2]) in seen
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
    for bad in ([0.1, -0.1], "fast", [0.1, True], [], 5.0):
        with pytest.raises(ValueError, match="command"):
            env.reset(seed=0, options={"command": bad})
    env.close()
    one_gait = gym.make(ENV_IDS["dany_walker"])
    with pytest.raises(ValueError, match="speed-command env"):
        one_gait.reset(seed=0, options={"command": 0.1})
    one_gait.close()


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
    ({"command": 2.0}, "must ask speeds in"),
    ({"command": (0.05, 1.0)}, "must ask speeds in"),
])
def test_bad_commands_are_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make(**kwargs)


def test_the_commandable_range_starts_above_zero_where_the_grid_widened_would_not():
    # SPEJBL's slowest grid speed, 0.018 m/s, less half its spacing is below 0: the range says (0, ...]
    with pytest.raises(ValueError, match=r"must ask speeds in \(0\.0000, 0\.3630\] m/s"):
        make("spejbl", command=2.0)
    with pytest.raises(ValueError, match=r"must ask speeds in \[0\.3142, "):
        make("planar7", command=2.0)


def test_commands_need_a_library_and_a_ladder_is_no_one_gait_planner():
    with pytest.raises(ValueError, match="gait library"):
        gym.make(ENV_IDS["dany_walker"], command=0.2)
    from reference.optimal.ladder import LadderGait

    with pytest.raises(ValueError, match="speed ladder"):
        gym.make(ENV_IDS["dany_walker"], planner=LadderGait(reference_library("dany_walker")))


@pytest.mark.parametrize("control", ["pd", "torque", "residual"])
def test_the_expert_of_a_ladder_that_holds_a_speed_is_that_gaits_expert(control):
    """Every control mode's expert on a ladder (reading its env's half step) against the one-gait env's
    expert (reading the phase), on the same observations at the same times along a seeded walk."""
    library = reference_library("dany_walker")
    gait = library.feasible[3].gait
    kwargs = {"control": control, "frame_skip": 1 if control == "torque" else 10,
              "feedforward": control != "residual"}
    ladder, single = make(**kwargs), gym.make(ENV_IDS["dany_walker"], planner=gait, **kwargs)
    experts = PlannerExpert(ladder), PlannerExpert(single)
    obs_l, _ = ladder.reset(seed=4, options={"command": gait.speed})
    obs_s, _ = single.reset(seed=4)
    n = single.observation_space.shape[0]
    steps = 1200 if control == "torque" else 120  # 2 half steps of Ts = 0.6 s, over a boundary
    for _ in range(steps):
        assert np.abs(obs_l[:n] - obs_s).max() <= 1e-2  # the two walks stay together (contacts amplify 1e-12)
        a_s = experts[1].predict(obs_s)[0]
        same = np.concatenate([obs_s, obs_l[n:]])  # the one-gait env's state, seen by the ladder's expert
        # (1e-3: the one-gait expert snaps the phase's time to the control grid, 0.91 where the env has
        # 0.9099999..., and can take the neighbouring gain row at a row's boundary: 1.5e-4 measured; the
        # neighbouring speed's piece instead: 6.6e-2 in pd control, 0.57 in torque control)
        assert np.abs(experts[0].predict(same)[0] - a_s).max() <= 1e-3
        obs_l, _, term_l, _, _ = ladder.step(experts[0].predict(obs_l)[0])
        obs_s, _, term_s, _, _ = single.step(a_s)
        assert not term_l and not term_s
    assert ladder.unwrapped.t > 2 * gait.half_period
    ladder.close()
    single.close()


def test_the_pd_expert_follows_a_random_schedule():
    env = make("spejbl", control="pd", max_episode_steps=10 ** 6)
    expert = PlannerExpert(env)
    obs, _ = env.reset(seed=3)
    u = env.unwrapped
    assert len(set(u.plan.schedule[:16])) >= 3
    while u.t < 16 * u.gait.half_period:
        obs, _, terminated, _, _ = env.step(expert.predict(obs)[0])
        assert not terminated
    with pytest.raises(ValueError, match="one observation at a time"):
        expert.predict(np.stack([obs, obs]))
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
