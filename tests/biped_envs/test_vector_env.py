"""The native vector env (biped_envs.vector_env): robot i of ``gym.make_vec(..., vectorization_mode=
"vector_entry_point")`` seeded s is the single MuJoCo env seeded s + i — its observations, reward terms,
flags and info step for step —, N = 1 and N = 16 give robot 0 the same episode, autoreset is per robot
(SAME_STEP), and bad input is refused by name."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs import ENV_IDS

INFO_ARRAYS = ("zmp", "support_polygon", "support_polygon_size", "zmp_margin", "hip_centre", "reference_hip_height",
               "q_error", "foot_forces", "torso_tilt", "time", "torques", "torque_square_integral")
FLAGS = ("fall", "ground_contact", "diverged")


def make_vec(robot, count, **kwargs):
    return gym.make_vec(ENV_IDS[robot], num_envs=count, vectorization_mode="vector_entry_point", **kwargs)


def _actions(rng, count, size, scale):
    return (scale * rng.uniform(-1, 1, (count, size))).astype(np.float32)


def _compare_step(single_step, batch_step, i, atol):
    """Robot i's step against the single env's; a robot whose episode ended there is compared by its final
    observation and info (the returned ones are its next episode's)."""
    obs, reward, terminated, truncated, info = single_step
    b_obs, b_reward, b_terminated, b_truncated, b_info = batch_step
    if terminated or truncated:
        assert b_info["_final_obs"][i] and b_info["_final_info"][i]
        b_obs, b_info = b_info["final_obs"], b_info["final_info"]
    np.testing.assert_allclose(b_obs[i], obs, rtol=0, atol=atol, err_msg=f"robot {i}: observation")
    assert b_terminated[i] == terminated and b_truncated[i] == truncated, i
    for name, value in info["reward_terms"].items():
        assert b_info["reward_terms"][name][i] == pytest.approx(value, abs=atol), (i, name)
    assert b_reward[i] == pytest.approx(reward, abs=atol), i
    for name in FLAGS:
        assert b_info[name][i] == info[name], (i, name)
    for name in INFO_ARRAYS:
        np.testing.assert_allclose(np.asarray(b_info[name][i], dtype=float), np.asarray(info[name], dtype=float),
                                   rtol=0, atol=atol, err_msg=f"robot {i}: info[{name!r}]")
    assert all(b_info["_" + name][i] for name in INFO_ARRAYS + FLAGS + ("reward_terms",))


@pytest.mark.parametrize("robot, planner, control", [
    ("spejbl", "optimal", "residual"), ("spejbl", "optimal", "pd"), ("spejbl", "optimal", "torque"),
    ("planar7", "optimal", "residual"), ("planar7", "lipm", "residual"), ("dany_walker", "cubic", "residual"),
    ("dany_walker", "optimal", "pd")])
def test_robot_i_of_the_vector_env_is_the_single_env_of_seed_s_plus_i(robot, planner, control):
    """The same actions, 40 control steps: robot i's observation, reward and each term, flags and info equal
    the single MuJoCo env's of seed s + i to <= 1e-9 (the physics bit for bit; the task's arithmetic in
    another order), for each control mode and planner, from random noisy starts."""
    count, seed, steps = 4, 7, 40
    kwargs = {"planner": planner, "control": control}
    vec = make_vec(robot, count, engine="mujoco", **kwargs)
    singles = [gym.make(ENV_IDS[robot], engine="mujoco", **kwargs) for _ in range(count)]
    b_obs, b_info = vec.reset(seed=seed)
    for i, env in enumerate(singles):
        obs, info = env.reset(seed=seed + i)
        np.testing.assert_allclose(b_obs[i], obs, rtol=0, atol=1e-9)
        assert b_info["time"][i] == info["time"]
    rng = np.random.default_rng(0)
    scale = 0.05 if control == "torque" else 0.3
    alive = np.ones(count, dtype=bool)
    for _ in range(steps):
        actions = _actions(rng, count, vec.single_action_space.shape[0], scale)
        batch = vec.step(actions)
        for i, env in enumerate(singles):
            if alive[i]:
                single = env.step(actions[i])
                _compare_step(single, batch, i, 1e-9)
                alive[i] = not (single[2] or single[3])
    vec.close()
    for env in singles:
        env.close()


def test_n_1_and_n_16_give_robot_0_the_same_episode():
    big, small = make_vec("spejbl", 16), make_vec("spejbl", 1)
    a, _ = big.reset(seed=3)
    b, _ = small.reset(seed=3)
    assert np.array_equal(a[0], b[0])
    rng = np.random.default_rng(1)
    for _ in range(30):
        actions = _actions(rng, 16, 12, 0.3)
        a, ra, *_ = big.step(actions)
        b, rb, *_ = small.step(actions[:1])
        assert np.array_equal(a[0], b[0]) and ra[0] == rb[0]
    big.close()
    small.close()


def test_a_fallen_robot_restarts_in_the_same_step_while_the_others_carry_on():
    """SAME_STEP autoreset: robot 1, driven by full torques, falls; the step that ends its episode returns
    its next episode's first observation (its final one in info['final_obs']), the other robots' episodes go
    on untouched (equal to a vector env in which nobody fell), and the restarts' draws are each robot's own
    and reproducible (a second run gives the same)."""
    runs = []
    for _ in range(2):
        vec = make_vec("spejbl", 3)
        calm = make_vec("spejbl", 3)
        assert vec.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
        vec.reset(seed=11)
        calm.reset(seed=11)
        falls, restarts = 0, []
        for _ in range(200):
            actions = np.zeros((3, 12), dtype=np.float32)
            actions[1] = 1.0
            obs, _, terminated, truncated, info = vec.step(actions)
            quiet = np.zeros((3, 12), dtype=np.float32)
            calm_obs, *_ = calm.step(quiet)
            assert not terminated[0] and not terminated[2]
            assert np.array_equal(obs[[0, 2]], calm_obs[[0, 2]])
            if terminated[1]:
                falls += 1
                assert info["_final_obs"].tolist() == [False, True, False]
                assert not np.array_equal(info["final_obs"][1], obs[1])
                assert info["final_info"]["fall"][1] or info["final_info"]["ground_contact"][1] or \
                    info["final_info"]["diverged"][1]
                restarts.append(obs[1].copy())
        assert falls >= 2
        runs.append(restarts)
        vec.close()
        calm.close()
    assert all(np.array_equal(a, b) for a, b in zip(*runs))
    assert not np.array_equal(runs[0][0], runs[0][1])  # each restart a new draw


def test_episodes_are_truncated_at_the_ids_limit():
    vec = make_vec("spejbl", 2, max_episode_steps=5)
    vec.reset(seed=0)
    for k in range(5):
        _, _, terminated, truncated, info = vec.step(np.zeros((2, 12), dtype=np.float32))
    assert truncated.all() and not terminated.any() and info["_final_obs"].all()
    vec.close()


def test_bad_input_is_refused_by_name():
    for count in (0, -2, 2.5):
        with pytest.raises(ValueError, match="num_envs"):
            make_vec("spejbl", count)
    with pytest.raises(ValueError, match="engine"):
        make_vec("spejbl", 2, engine="pybullet")
    with pytest.raises(ValueError, match="no_such_keyword"):
        make_vec("spejbl", 2, no_such_keyword=1)
    with pytest.raises(ValueError, match="push_interval"):
        make_vec("spejbl", 2, push_interval=(1.0, 2.0))
    vec = make_vec("spejbl", 2)
    with pytest.raises(gym.error.ResetNeeded):
        vec.step(np.zeros((2, 12)))
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 12)))
    bad = np.zeros((2, 12))
    bad[1, 4] = np.nan
    with pytest.raises(ValueError, match=r"robots \[1\]"):
        vec.step(bad)
    with pytest.raises(ValueError, match="reset_mask"):
        vec.reset(options={"reset_mask": np.ones(3, dtype=bool)})
    vec.close()
    vec.close()  # idempotent
