"""The native vector env (biped_envs.vector_env): robot i of ``gym.make_vec(..., vectorization_mode=
"vector_entry_point")`` seeded s is the single MuJoCo env seeded s + i — its observations, reward terms,
flags and info step for step, with every randomisation, random and single pushes and set_world too, across
autoresets —, N = 1 and N = 16 give robot 0 the same episode, autoreset is per robot (SAME_STEP), and bad
input is refused by name."""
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
    assert b_terminated[i] == terminated and b_truncated[i] == truncated, i  # truncated as TimeLimit's
    for name, value in info["reward_terms"].items():
        assert b_info["reward_terms"][name][i] == pytest.approx(value, abs=atol), (i, name)
    assert b_reward[i] == pytest.approx(reward, abs=atol), i
    for name in FLAGS:
        assert b_info[name][i] == info[name], (i, name)
    for name in INFO_ARRAYS:
        np.testing.assert_allclose(np.asarray(b_info[name][i], dtype=float), np.asarray(info[name], dtype=float),
                                   rtol=0, atol=atol, err_msg=f"robot {i}: info[{name!r}]")
    assert all(b_info["_" + name][i] for name in INFO_ARRAYS + FLAGS + ("reward_terms", "push"))
    if "reference_rate" in info:  # the timing action's clock: the same arithmetic, the same bits
        assert b_info["_reference_rate"][i] and b_info["reference_rate"][i] == info["reference_rate"], i
    push, b_push = info["push"], b_info["push"]
    assert b_push["active"][i] == push["active"] and b_push["count"][i] == push["count"], (i, push)
    for name in ("force", "dv", "heading"):
        np.testing.assert_allclose(b_push[name][i], push[name], rtol=0, atol=atol, err_msg=f"robot {i}: push {name}")
    _compare_command(info, b_info, i)


def _compare_command(info, b_info, i):
    """A speed-command env's ``info["command"]``: robot i's entries are the single env's, bit for bit."""
    assert ("command" in info) == ("command" in b_info), i
    if "command" in info:
        assert b_info["_command"][i], i
        for name, value in info["command"].items():
            assert b_info["command"][name][i] == value and b_info["command"]["_" + name][i], (i, name)


def _compare_reset(obs, info, b_obs, b_info, i, atol):
    """Robot i's new episode (a reset or an autoreset) against the single env's reset."""
    np.testing.assert_allclose(b_obs[i], obs, rtol=0, atol=atol, err_msg=f"robot {i}: first observation")
    assert b_info["_randomization"][i]
    for name, value in info["randomization"].items():
        np.testing.assert_array_equal(b_info["randomization"][name][i], value, err_msg=f"robot {i}: {name}")
    _compare_command(info, b_info, i)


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


def test_n_1_and_n_64_give_robot_0_the_same_episode():
    big, small = make_vec("spejbl", 64), make_vec("spejbl", 1)
    a, _ = big.reset(seed=3)
    b, _ = small.reset(seed=3)
    assert np.array_equal(a[0], b[0])
    rng = np.random.default_rng(1)
    for _ in range(30):
        actions = _actions(rng, 64, 12, 0.3)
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
            others = [0, 2]
            assert np.array_equal(obs[others, :], calm_obs[others, :])
            if terminated[1]:
                falls += 1
                assert info["_final_obs"].tolist() == [False, True, False]
                assert not np.array_equal(info["final_obs"][1], obs[1, :])
                assert info["final_info"]["fall"][1] or info["final_info"]["ground_contact"][1] or \
                    info["final_info"]["diverged"][1]
                restarts.append(obs[1, :].copy())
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
    with pytest.raises(ValueError, match="slope_pitch"):
        make_vec("spejbl", 2, slope_pitch=0.05)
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
    with pytest.raises(ValueError, match="push"):
        vec.reset(options={"push": [{"time": 0.1, "dv": 0.2, "direction": "left"}]})  # a list of 1 for 2 robots
    with pytest.raises(ValueError, match="direction"):
        vec.reset(options={"push": {"time": 0.1, "dv": 0.2, "direction": "up"}})
    with pytest.raises(ValueError, match="speed-command env"):
        vec.reset(options={"command": 0.3})
    with pytest.raises(ValueError, match="set_world takes"):
        vec.set_world(slope_pitch=0.1)
    with pytest.raises(ValueError, match="mass_scale"):
        vec.set_world(mass_scale=(1.2, 0.8))
    vec.close()
    vec.close()  # idempotent


WORLD = {"mass_scale": (0.8, 1.2), "com_offset": 0.01, "friction_scale": (0.5, 1.5), "motor_strength": (0.6, 1.0),
         "pd_gain_scale": (0.7, 1.3), "action_latency": 2, "action_latency_min": 0, "action_noise": 0.1,
         "observation_noise": {"joint_position": 0.01, "joint_velocity": 0.1, "foot_forces": 0.05, "phase": 0.02}}
"""Every randomisation keyword on, wide."""
PUSHES = {"push_interval": (0.001, 0.12), "push_duration": 0.013, "push_dv": (0.1, 0.5), "push_direction": "any"}
"""Frequent random pushes of 13 physics steps, across control steps' boundaries (and next ones drawn to start
within the step the last one ended in)."""


def _run_against_singles(robot, count, kwargs, steps=40, seed=7, limit=12, scale=0.3, options=None, events=None,
                         timing=None, record=None, single_options=None, exact=False):
    """Robot i of a vector env against a single MuJoCo env of seed + i over ``steps`` steps of random actions,
    both truncated at ``limit`` steps, the singles reset (unseeded: their generators go on) where the robot's
    episode ended; ``events`` {step: fn(vec, singles)} before that step; ``timing``: the timing entry's
    random range (the last action entry, drawn apart from the joints'); ``record``: a list each step's
    vector env info is appended to; ``single_options``: each single env's first reset options (default: those
    of ``options["push"]``); ``exact``: also each robot's state (q, qd in float64) bit for bit after every step
    of its episode. Returns (episodes begun, pushes seen acting, per-robot latencies drawn)."""
    vec = make_vec(robot, count, max_episode_steps=limit, **kwargs)
    singles = [gym.make(ENV_IDS[robot], engine="mujoco", max_episode_steps=limit, **kwargs) for _ in range(count)]
    b_obs, b_info = vec.reset(seed=seed, options=options)
    for i, env in enumerate(singles):
        if single_options is not None:
            first_options = single_options[i]
        else:
            first_options = options if options is None or isinstance(options["push"], dict) else \
                (None if options["push"][i] is None else {"push": options["push"][i]})
        obs, info = env.reset(seed=seed + i, options=first_options)
        _compare_reset(obs, info, b_obs, b_info, i, 1e-9)
        if "reference_rate" in info:
            assert b_info["_reference_rate"][i] and b_info["reference_rate"][i] == info["reference_rate"] == 1.0
    rng, timing_rng = np.random.default_rng(0), np.random.default_rng(1)
    episodes, pushed, latencies = count, 0, set()
    for k in range(steps):
        if events and k in events:
            events[k](vec, singles)
        actions = _actions(rng, count, vec.single_action_space.shape[0], scale)
        if timing is not None:
            actions[:, -1] = timing_rng.uniform(-timing, timing, count).astype(np.float32)
        batch = vec.step(actions)
        if record is not None:
            record.append(batch[4])
        pushed += int(batch[4]["push"]["active"].sum())
        for i, env in enumerate(singles):
            single = env.step(actions[i])
            _compare_step(single, batch, i, 1e-9)
            if exact and not (single[2] or single[3]):
                frame, b_frame = env.unwrapped.frame, vec.unwrapped.frame
                assert np.array_equal(b_frame.q[i], frame.q) and np.array_equal(b_frame.qd[i], frame.qd), (k, i)
            if single[2] or single[3]:
                obs, info = env.reset()
                _compare_reset(obs, info, batch[0], batch[4], i, 1e-9)
                latencies.add(int(info["randomization"]["action_latency"]))
                episodes += 1
            else:
                assert not batch[4].get("_final_obs", np.zeros(count, dtype=bool))[i]
    vec.close()
    for env in singles:
        env.close()
    return episodes, pushed, latencies


@pytest.mark.parametrize("robot, control", [("spejbl", "residual"), ("spejbl", "pd"), ("spejbl", "torque"),
                                            ("planar7", "residual"), ("dany_walker", "residual")])
def test_with_every_randomisation_and_random_pushes_robot_i_is_still_the_single_env_of_seed_s_plus_i(robot,
                                                                                                    control):
    """Every randomisation keyword and frequent random pushes on, 40 steps of random actions with episodes of
    12 steps (so that robots restart in the run, by truncation or a fall): robot i's observation, reward
    and terms, flags, info (its push's too) and each new episode's first observation and world equal the
    single MuJoCo env's of seed s + i to <= 1e-9, across the autoresets."""
    count = 4
    episodes, pushed, latencies = _run_against_singles(robot, count, {"control": control, **WORLD, **PUSHES},
                                                       scale=0.05 if control == "torque" else 0.3)
    assert episodes >= 3 * count and pushed > 0 and latencies == {0, 1, 2}


@pytest.mark.parametrize("entry", [{"friction_scale": (0.3, 0.6)}, {"motor_strength": (0.3, 0.6)},
                                   {"pd_gain_scale": (0.5, 1.5)}, {"action_latency": 3, "action_latency_min": 3},
                                   {"observation_noise": {"hip_velocity": 0.2}}, {"push_interval": (0.05, 0.1)}])
def test_each_entry_on_its_own(entry):
    """One entry at a time (the others off: a world in which only some of the physics' entries change)."""
    _run_against_singles("spejbl", 3, dict(entry), steps=25)


def test_a_single_push_at_reset_for_every_robot_or_one_each_and_random_pushes_beside_it():
    """``options["push"]``: one dict for every robot, or a list (a push or None each), with random pushes
    on too (the single push and a random one acting at once add up), equal to the single envs given the
    same push; the push's force, for the robot's drawn mass, gives it dv."""
    push = {"time": 0.03, "dv": 0.4, "direction": "left", "duration": 0.05}
    _, pushed, _ = _run_against_singles("spejbl", 3, {"mass_scale": (0.7, 1.3)}, steps=12, limit=50,
                                        options={"push": push})
    assert pushed == 3 * 5  # 50 physics steps: 5 control steps each
    mixed = [None, {"time": 0.0, "dv": 0.3, "direction": 1.0}, {"time": 0.055, "dv": 0.2, "direction": "forward"}]
    _run_against_singles("spejbl", 3, {**PUSHES, "push_interval": (0.02, 0.08)}, steps=15, limit=50,
                         options={"push": mixed})
    # episodes after a single push's (autoresets, no push given): info["push"] goes on as the single env's
    _run_against_singles("spejbl", 2, {}, steps=12, limit=5, options={"push": dict(push, time=0.0)})
    vec = make_vec("spejbl", 2, mass_scale=(0.7, 1.3))
    vec.reset(seed=0, options={"push": push})
    _, _, _, _, info = vec.step(np.zeros((2, 12)))
    assert not info["push"]["active"].any()
    _, _, _, _, info = vec.step(np.zeros((2, 12)))  # ticks 10..19: from tick 30 on
    _, _, _, _, info = vec.step(np.zeros((2, 12)))
    _, _, _, _, info = vec.step(np.zeros((2, 12)))
    assert info["push"]["active"].all() and (info["push"]["dv"] == 0.4).all()
    masses = vec.unwrapped.physics.total_masses()
    np.testing.assert_allclose(info["push"]["force"][:, 1], masses * 0.4 / 0.05, rtol=1e-12)
    assert info["push"]["force"][0, 1] != info["push"]["force"][1, 1]  # each robot's own mass
    vec.close()


def test_set_world_is_taken_at_each_robots_next_reset():
    """The curriculum hook: set_world on the vector env and on each single env (the randomisation widened,
    pushes turned on, then off with the noise) is taken by each robot at its next (auto)reset, robot i still
    the single env of seed s + i; robots not yet reset keep their episode's world."""
    def widen(vec, singles):
        keywords = {"mass_scale": (0.6, 1.4), "pd_gain_scale": (0.8, 1.2), "action_latency": 1,
                    "action_noise": 0.05, **PUSHES}
        vec.unwrapped.set_world(**keywords)
        for env in singles:
            env.unwrapped.set_world(**keywords)

    def calm(vec, singles):
        keywords = {"push_interval": None, "action_noise": 0.0, "com_offset": 0.02}
        vec.unwrapped.set_world(**keywords)
        for env in singles:
            env.unwrapped.set_world(**keywords)

    episodes, _, _ = _run_against_singles("spejbl", 3, {"friction_scale": (0.8, 1.2)}, steps=40, limit=9,
                                          events={5: widen, 22: calm})
    assert episodes >= 12
    vec = make_vec("spejbl", 2)
    _, info = vec.reset(seed=0)
    assert (info["randomization"]["mass_scale"] == 1).all()
    vec.unwrapped.set_world(mass_scale=(0.5, 0.6))
    _, info = vec.reset(options={"reset_mask": np.array([False, True])})
    assert (info["randomization"]["mass_scale"][0] == 1).all() and not info["_randomization"][0]
    assert (info["randomization"]["mass_scale"][1] < 0.6).all()
    vec.close()


def test_a_masked_reset_keeps_the_other_robots_observations_and_generators():
    """A partial reset with observation noise on: the robots not reset return their last (noisy) observation
    and draw nothing (their next steps those of a run without the reset)."""
    runs = []
    for reset_one in (False, True):
        vec = make_vec("spejbl", 2, observation_noise={"joint_velocity": 0.1}, action_noise=0.1)
        vec.reset(seed=4)
        obs, *_ = vec.step(np.zeros((2, 12)))
        if reset_one:
            again, _ = vec.reset(options={"reset_mask": np.array([True, False])})
            assert np.array_equal(again[1], obs[1, :]) and not np.array_equal(again[0], obs[0, :])
        runs.append([vec.step(np.zeros((2, 12)))[0][1] for _ in range(5)])
        vec.close()
    assert all(np.array_equal(a, b) for a, b in zip(*runs))


# ---------------------------------------------------------------------- the timing action and the reference lead
TIMING = {"timing_scale": 0.6}
LAGGED = {"timing_scale": 0.6, "timing_time_constant": 0.03}


@pytest.mark.parametrize("robot, timing", [("spejbl", TIMING), ("spejbl", LAGGED), ("planar7", LAGGED),
                                           ("dany_walker", TIMING)])
def test_with_the_timing_action_robot_i_is_still_the_single_env_of_seed_s_plus_i(robot, timing):
    """The timing action (n + 1 entries, the last the reference's rate 1 + s a_t, with and without the rate's
    lag): each robot's clock in fractional ticks, its window read between the track's ticks, its gain rows at
    the nearest tick, its torso reference, phase and time at the clock's, and ``info["reference_rate"]``
    equal the single MuJoCo env's of seed s + i (the rate bit for bit) across autoresets."""
    record = []
    episodes, _, _ = _run_against_singles(robot, 3, dict(timing), steps=30, timing=1.0, record=record)
    assert episodes >= 6
    rates = np.array([info["reference_rate"] for info in record])
    assert rates.min() < 0.9 and rates.max() > 1.1  # the clock ran slow and fast, off the physics' grid


@pytest.mark.parametrize("frame", ["world", "feet"])
def test_with_the_reference_lead_robot_i_is_still_the_single_env_of_seed_s_plus_i(frame):
    """The reference lead as the observation's last entry, counted in the world (its origin at each
    episode's first reading: 0 at every reset and autoreset) or over the feet, equal to the single env's."""
    kwargs = {"observe_reference_lead": True, "reference_lead_frame": frame}
    record = []
    _run_against_singles("spejbl", 3, kwargs, steps=30, record=record)
    vec = make_vec("spejbl", 3, **kwargs)
    obs, _ = vec.reset(seed=2)
    lead = vec.unwrapped.observation_layout.get(obs, "reference_lead")
    if frame == "world":
        assert (lead == 0).all()
    else:
        assert (lead != 0).all()
    vec.close()


def _reset_beside_singles(kwargs, count, limit, seed):
    """A SPEJBL vector env of ``count`` robots and their single MuJoCo envs (unwrapped), reset with seeds
    ``seed`` and ``seed + i``."""
    vec = make_vec("spejbl", count, max_episode_steps=limit, **kwargs)
    singles = [gym.make(ENV_IDS["spejbl"], engine="mujoco", **kwargs).unwrapped for _ in range(count)]
    vec.reset(seed=seed)
    for i, env in enumerate(singles):
        env.reset(seed=seed + i)
    return vec, singles


def _leads_against_singles(vec, singles, rng, steps, scale, timing=False, world=False):
    """``steps`` steps of random actions (``timing``: the timing entry drawn in [-1, 1] after the others) of a
    vector env and its robots' single envs: every living robot's reference lead equal to its single env's
    ``reference_lead()`` bit for bit (``world``: 0 at each autoreset). Returns (leads compared, alive)."""
    count = len(singles)
    alive, compared = np.ones(count, dtype=bool), 0
    for _ in range(steps):
        actions = _actions(rng, count, vec.single_action_space.shape[0], scale)
        if timing:
            actions[:, -1] = rng.uniform(-1, 1, count)
        _, _, terminated, truncated, _ = vec.step(actions)
        leads = vec.unwrapped.reference_leads()
        for i in np.flatnonzero(alive):
            singles[i].step(actions[i])
            if terminated[i] or truncated[i]:
                alive[i] = False
                continue
            assert leads[i] == singles[i].reference_lead(), i
            compared += 1
        if world:
            assert (leads[terminated | truncated] == 0).all()
    return compared, alive


@pytest.mark.parametrize("frame", ["world", "feet"])
def test_reference_leads_are_the_single_envs_reference_lead_bit_for_bit(frame):
    """``reference_leads()`` (N,) in float64, with the timing action and pushes: robot i's is the single env's
    ``reference_lead()`` bit for bit (the soles' corners summed in its order), until its episode ends; the
    world's is 0 after an autoreset (whether the lead is observed or not)."""
    for observed in (True, False):
        kwargs = {**LAGGED, **PUSHES, "observe_reference_lead": observed, "reference_lead_frame": frame}
        vec, singles = _reset_beside_singles(kwargs, 3, limit=10, seed=3)
        assert np.array_equal(vec.unwrapped.reference_leads(), [env.reference_lead() for env in singles])
        compared, alive = _leads_against_singles(vec, singles, np.random.default_rng(0), 14, 0.3, timing=True,
                                                 world=frame == "world")
        assert compared >= 20 and not alive.any()
        vec.close()
        for env in singles:
            env.close()


@pytest.mark.parametrize("frame", ["world", "feet"])
def test_timing_and_lead_together_with_every_randomisation_and_pushes(frame):
    """The timing action (lagged) and the lead in either frame, with every randomisation keyword and
    frequent random pushes on: robot i is still the single env of seed s + i across autoresets."""
    kwargs = {**LAGGED, "observe_reference_lead": True, "reference_lead_frame": frame, **WORLD, **PUSHES}
    episodes, pushed, latencies = _run_against_singles("spejbl", 4, kwargs, timing=1.0)
    assert episodes >= 3 * 4 and pushed > 0 and latencies == {0, 1, 2}


def test_the_timing_action_through_sb3s_batched_vec_env():
    """train.batched.BatchedVecEnv passes the n + 1 entries through: its action space is the vector env's,
    and its steps are the vector env's own."""
    pytest.importorskip("stable_baselines3")
    from train.batched import BatchedVecEnv

    kwargs = dict(LAGGED, observe_reference_lead=True, max_episode_steps=6)
    direct = make_vec("spejbl", 2, **kwargs)
    sb3 = BatchedVecEnv(make_vec("spejbl", 2, **kwargs), seed=5)
    assert sb3.action_space.shape == (13,) == direct.single_action_space.shape
    assert sb3.observation_space.shape == direct.single_observation_space.shape
    a, _ = direct.reset(seed=5)
    b = sb3.reset()
    assert np.array_equal(a, b)
    rng, ended = np.random.default_rng(3), 0
    for _ in range(8):
        actions = _actions(rng, 2, 13, 0.5)
        a, ra, terminated, truncated, info = direct.step(actions)
        b, rb, dones, infos = sb3.step(actions)
        assert np.array_equal(a, b) and np.array_equal(np.float32(ra), rb)  # SB3 keeps float32 rewards
        assert np.array_equal(dones, terminated | truncated)
        for i in np.flatnonzero(dones):  # the ended episode's last observation, for SB3's bootstrapping
            assert np.array_equal(infos[i]["terminal_observation"], info["final_obs"][i])
            ended += 1
    assert ended >= 2
    assert not np.array_equal(info["reference_rate"], np.ones(2))
    direct.close()
    sb3.close()


def test_the_batch_track_serves_windows_longer_than_its_chunks():
    """A window longer than the chunks (a count beyond them) refills every robot's: each robot's values are
    its single track's."""
    from biped_envs.reference_track import BatchTrack

    env = gym.make(ENV_IDS["spejbl"], engine="mujoco").unwrapped
    batch = BatchTrack(env.track, 3, chunk=8)
    t0s, ticks = np.array([0.01, 0.2, 0.37]), np.array([0, 5, 2])
    batch.start(np.arange(3), t0s)
    batch.window(ticks, 4)
    for count in (4, 20):
        window = batch.window(ticks, count)
        for i in range(3):
            env.track.start(t0s[i])
            q, qd, tau = env.track.window(int(ticks[i]), count)
            assert np.array_equal(window["q"][i], q) and np.array_equal(window["qd"][i], qd)
            assert np.array_equal(window["tau"][i], tau)
            assert np.array_equal(window["gain_row"][i], env.track.extra("gain_row", int(ticks[i]), count))
    env.close()


# ---------------------------------------------------------------------- speed commands
LIBRARY = {"planner": "library"}
MOVING = {"planner": "library", "command_hold": (1, 1)}
"""A random schedule that moves to a new target after every half step held: transitions in most half steps."""


def _commands_seen(record):
    """(half steps reached, whether some half step was a transition (its own speed off the grid speed), the
    distinct commanded speeds) over a run's recorded vector env infos."""
    half_steps = max(int(info["command"]["half_step"].max()) for info in record)
    moved = any((info["command"]["reference_speed"] != info["command"]["grid_speed"]).any() for info in record)
    speeds = {float(v) for info in record for v in info["command"]["speed"]}
    return half_steps, moved, speeds


@pytest.mark.parametrize("control, command", [("residual", LIBRARY), ("residual", MOVING), ("pd", MOVING),
                                              ("residual", dict(LIBRARY, command=0.2)),
                                              ("pd", dict(LIBRARY, command=(0.1, 0.3)))])
def test_with_speed_commands_robot_i_is_still_the_single_env_of_seed_s_plus_i(control, command):
    """planner="library": each robot its own command plan (drawn from its generator at its reset, in the single
    env's order) and its own ladder on the plan's schedule — the random schedule, a constant, a (low, high)
    range —, for residual and pd control: robot i's observation (its command entries too), reward and terms
    (progress against the step's command), flags and info, ``info["command"]`` bit for bit, and each new
    episode's, equal the single MuJoCo env's of seed s + i across autoresets, over several half steps."""
    record = []
    episodes, _, _ = _run_against_singles("spejbl", 3, {"control": control, **command}, steps=140, limit=70,
                                          scale=0.2, record=record, exact=True)
    half_steps, moved, speeds = _commands_seen(record)
    assert episodes >= 6 and half_steps >= 2
    if command is MOVING:
        assert moved and len(speeds) >= 4  # transitions walked, many commands
    if "command" in command and np.isscalar(command["command"]):
        assert speeds == {0.2}


@pytest.mark.parametrize("control", ["residual", "pd"])
def test_speed_commands_with_every_randomisation_and_random_pushes(control):
    """Speed commands (a moving random schedule) with every randomisation keyword and frequent random pushes on:
    robot i is still the single env of seed s + i across autoresets (the plan drawn first at each reset, then the
    phase, state, world and pushes from the same generator)."""
    episodes, pushed, latencies = _run_against_singles("spejbl", 3, {"control": control, **MOVING, **WORLD, **PUSHES},
                                                       steps=100, limit=40, scale=0.2, exact=True)
    assert episodes >= 6 and pushed > 0 and len(latencies) >= 2


@pytest.mark.parametrize("frame", ["world", "feet"])
def test_speed_commands_with_the_timing_action_and_the_lead(frame):
    """Speed commands with the timing action (lagged) and the reference lead in either frame: the command of the
    clock's nearest tick, each robot's lead on its own ladder's footprints; ``reference_leads()`` is each single
    env's ``reference_lead()`` bit for bit."""
    kwargs = {**MOVING, **LAGGED, "observe_reference_lead": True, "reference_lead_frame": frame}
    record = []
    episodes, _, _ = _run_against_singles("spejbl", 3, kwargs, steps=120, limit=60, scale=0.2, timing=1.0,
                                          record=record, exact=True)
    assert episodes >= 6 and _commands_seen(record)[0] >= 2
    vec, singles = _reset_beside_singles(kwargs, 3, limit=80, seed=12)
    compared, _ = _leads_against_singles(vec, singles, np.random.default_rng(2), 80, 0.2)
    assert compared >= 100
    vec.close()
    for env in singles:
        env.close()


def test_the_command_reset_option_for_every_robot_or_one_each():
    """``options["command"]``: a speed or a schedule (speeds per half step) for every robot reset, or a list of N
    (a speed or a schedule each, or None: the robot's source), or a 2-D array's rows; robot i equals the single
    env reset with its own option, and its autoresets draw from its source again."""
    schedule = [0.06, 0.1, 0.14, 0.18, 0.22, 0.18]
    cases = [(0.3, [0.3] * 3), (schedule, [schedule] * 3),
             ([[0.1], None, schedule], [[0.1], None, schedule]),
             (np.array([[0.1, 0.14], [0.3, 0.26], [0.2, 0.2]]), [[0.1, 0.14], [0.3, 0.26], [0.2, 0.2]])]
    for option, each in cases:
        record = []
        _run_against_singles("spejbl", 3, MOVING, steps=90, limit=45, scale=0.2, options={"command": option},
                             single_options=[None if c is None else {"command": c} for c in each], record=record,
                             exact=True)
        assert _commands_seen(record)[0] >= 1
    vec = make_vec("spejbl", 3, **MOVING)
    _, info = vec.reset(seed=0, options={"command": [[0.1], None, schedule]})
    command = info["command"]
    assert command["speed"][0] == 0.1 and command["speed"][2] == schedule[command["half_step"][2]]
    _, info = vec.reset(options={"command": 0.3, "reset_mask": np.array([False, True, False])})
    assert info["command"]["speed"][1] == 0.3 and info["_command"].tolist() == [False, True, False]
    vec.close()


def test_bad_commands_are_refused_by_name_before_any_robot_resets():
    vec = make_vec("spejbl", 2, **LIBRARY)
    obs, _ = vec.reset(seed=0)
    for bad, match in [(5.0, r'options\["command"\] must ask speeds'), (-0.1, r'options\["command"\]'),
                       ("fast", r'options\["command"\]'), ([0.1, None, [0.2]], "list of 2"),
                       ([None, 9.0], r'options\["command"\] must ask speeds')]:
        with pytest.raises(ValueError, match=match):
            vec.reset(options={"command": bad})
    again, *_ = vec.step(np.zeros((2, 12)))
    fresh = make_vec("spejbl", 2, **LIBRARY)
    fresh.reset(seed=0)
    assert np.array_equal(again, fresh.step(np.zeros((2, 12)))[0])  # the refused resets touched nothing
    vec.close()
    fresh.close()
    with pytest.raises(ValueError, match="command"):
        make_vec("spejbl", 2, **LIBRARY, command=2.0)


def test_each_robot_walks_its_own_ladder_on_the_librarys_shared_tables():
    """Every robot has its own LadderGait (its own schedule), and their reference tracks, torso references and
    gain schedules are views of the task's tables (none rebuilt); the batch track's values for robots on
    different schedules are each robot's single track's."""
    from biped_envs.reference_track import BatchTrack

    vec = make_vec("spejbl", 3, **MOVING)
    env = vec.unwrapped
    env.reset(seed=4)
    ladders, task = env.ladders, env.task
    assert len({id(g) for g in ladders.gaits}) == 3 and all(g is not task.gait for g in ladders.gaits)
    assert len({tuple(g.schedule) for g in ladders.gaits}) == 3  # three plans
    for gait, track, torso in zip(ladders.gaits, ladders.tracks, ladders.torsos):
        assert track.gait is gait and torso.gait is gait and track._torque_table is task.track._torque_table
        assert torso.local is task.torso_reference.local
    batch = BatchTrack(task.track, 3, chunk=16, tracks=ladders.tracks)
    t0s, ticks = np.array([0.0, 0.51, 0.97]), np.array([0, 70, 600])  # across half steps (580 ticks each)
    batch.start(np.arange(3), t0s)
    single = gym.make(ENV_IDS["spejbl"], engine="mujoco", **MOVING).unwrapped
    for count in (12, 40):
        window = batch.window(ticks, count)
        for i in range(3):
            single.gait.follow(ladders.gaits[i].schedule)
            single.track.start(t0s[i])
            q, qd, tau = single.track.window(int(ticks[i]), count)
            assert np.array_equal(window["q"][i], q) and np.array_equal(window["tau"][i], tau)
            for name in ("torso", "gain_row"):
                assert np.array_equal(window[name][i], single.track.extra(name, int(ticks[i]), count)), name
    with pytest.raises(ValueError, match="tracks"):
        BatchTrack(task.track, 2, tracks=ladders.tracks)
    single.close()
    vec.close()


def test_each_robots_command_rows_are_its_single_envs_command_info_at_every_half_step():
    """The per-robot rows tabulated at a reset (plans of different lengths: a long schedule after short ones
    widens every robot's rows) give, at any half step — within the plan and beyond it —, what the single env's
    ``_command_info`` gives for the same plan."""
    vec = make_vec("spejbl", 3, **MOVING)
    env = vec.unwrapped
    long = [0.06 + 0.04 * (k % 8) for k in range(80)]
    env.reset(seed=1, options={"command": [[0.3], None, [0.1, 0.14]]})
    env.reset(options={"command": [long, None, None], "reset_mask": np.array([True, False, False])})
    single = gym.make(ENV_IDS["spejbl"], engine="mujoco", **MOVING).unwrapped
    ladders = env.ladders
    for k in (0, 1, 2, 3, 10, 63, 64, 65, 79, 80, 81, 200):
        info = ladders.info(np.full(3, k))
        for i in range(3):
            single.plan = ladders.plans[i]
            single.gait.follow(single.plan.schedule)
            single._commands_by_half_step = {}
            t = (k + 0.5) * single.gait.half_period  # the middle of half step k
            single.track.start(t)
            expected = single._command_info(0)
            assert expected["half_step"] == k
            for name, value in expected.items():
                assert info[name][i] == value, (k, i, name)
    single.close()
    vec.close()


def test_under_the_timing_action_the_command_is_the_clocks_nearest_ticks():
    """A clock that stops 0.3 physics ticks short of a half step's end is in the next half step (the single env's
    nearest whole tick): the observation's command entries, the progress target and ``info["command"]`` of that
    step and the next are the next half step's, as the single env's."""
    kwargs = {**MOVING, **TIMING, "reference_state_init": False}
    vec = make_vec("spejbl", 2, **kwargs)
    singles = [gym.make(ENV_IDS["spejbl"], engine="mujoco", **kwargs) for _ in range(2)]
    vec.reset(seed=6)
    for i, env in enumerate(singles):
        env.reset(seed=6 + i)
    steps = 580 // 10 - 1  # to tick 570 at rate 1, then one step to 579.7
    for k in range(steps + 2):
        actions = np.zeros((2, 13), dtype=np.float32)
        if k == steps:
            actions[:, -1] = -0.05  # rate 0.97
        batch = vec.step(actions)
        for i, env in enumerate(singles):
            _compare_step(env.step(actions[i]), batch, i, 1e-9)
        if k == steps:
            ticks = vec.unwrapped.reference_ticks
            assert (579 < ticks).all() and (ticks < 580).all() and (batch[4]["command"]["half_step"] == 1).all()
    vec.close()
    for env in singles:
        env.close()


def _same_masked_info(ours: dict, theirs: dict, where: str) -> None:
    """Gymnasium's vector info ``theirs`` against ``ours``: every key of theirs in ours with the same mask and,
    where the mask holds, the same values (1e-9); a key of ours alone masked out everywhere."""
    for key, value in theirs.items():
        if key.startswith("_"):
            continue
        assert key in ours, f"{where}: {key!r} missing"
        mask = np.asarray(theirs["_" + key])
        assert np.array_equal(np.asarray(ours["_" + key]), mask), f"{where}: mask of {key!r}"
        if isinstance(value, dict):
            _same_masked_info(ours[key], value, f"{where}/{key}")
            continue
        for i in np.flatnonzero(mask):
            np.testing.assert_allclose(np.asarray(ours[key][i], dtype=float), np.asarray(value[i], dtype=float),
                                       rtol=0, atol=1e-9, err_msg=f"{where}: {key!r} of robot {i}")
    for key in ours:
        if not key.startswith("_") and key not in theirs:
            assert not np.asarray(ours["_" + key]).any(), f"{where}: {key!r} is Gymnasium's nowhere here"


@pytest.mark.parametrize("kwargs", [{}, {"timing_scale": 0.3, "planner": "optimal", "control": "residual"}])
def test_autoreset_info_is_gymnasiums_same_step_vector_envs(kwargs):
    """The vector env's info, step for step, is what Gymnasium's own SyncVectorEnv (autoreset SAME_STEP) of
    the single MuJoCo envs gives: an ended robot's row holds its reset's entries (the new episode's time,
    world, rate) and its step's are masked out, final_info and final_obs hold the ended step's (and share no
    array with info); the robots whose episodes go on, their step's."""
    from gymnasium.vector import SyncVectorEnv

    count, limit = 3, 5
    sync = SyncVectorEnv([lambda: gym.make(ENV_IDS["spejbl"], engine="mujoco", max_episode_steps=limit, **kwargs)
                          for _ in range(count)], autoreset_mode=AutoresetMode.SAME_STEP)
    vec = make_vec("spejbl", count, max_episode_steps=limit, **kwargs)
    theirs, ours = sync.reset(seed=2)[1], vec.reset(seed=2)[1]
    _same_masked_info(ours, theirs, "reset")
    rng = np.random.default_rng(4)
    size = vec.single_action_space.shape[0]
    ended = 0
    for k in range(12):
        actions = _actions(rng, count, size, 0.3)
        s_obs, s_rewards, s_terminated, s_truncated, theirs = sync.step(actions)
        v_obs, v_rewards, v_terminated, v_truncated, ours = vec.step(actions)
        np.testing.assert_allclose(v_obs, s_obs, rtol=0, atol=1e-9)
        assert np.array_equal(v_terminated, s_terminated) and np.array_equal(v_truncated, s_truncated)
        _same_masked_info(ours, theirs, f"step {k}")
        if "final_info" in theirs:
            ended += int(theirs["_final_info"].sum())
            assert ours["fall"] is not ours["final_info"]["fall"]
            for i in np.flatnonzero(theirs["_final_obs"]):
                np.testing.assert_allclose(ours["final_obs"][i], theirs["final_obs"][i], rtol=0, atol=1e-9)
    assert ended >= count  # every robot's episode ended at least once (the time limit)
    sync.close()
    vec.close()


def test_a_first_reset_must_start_every_robot_and_bad_seeds_change_nothing():
    vec = make_vec("spejbl", 3)
    with pytest.raises(ValueError, match="reset_mask"):
        vec.reset(seed=0, options={"reset_mask": np.array([True, False, False])})
    with pytest.raises(gym.error.ResetNeeded):
        vec.step(np.zeros((3, 12), dtype=np.float32))
    obs, _ = vec.reset(seed=0)
    for seed in (-1, 1.5, [0, 1], [0, 1, "x"], np.array([0.5, 1.0, 2.0]), True):
        with pytest.raises(ValueError, match="seed"):
            vec.reset(seed=seed)
    again, _ = vec.reset(options={"reset_mask": np.array([False, True, False])})  # robot 1 goes on with its generator
    fresh = make_vec("spejbl", 3)
    fresh.reset(seed=0)
    expected, _ = fresh.reset(options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(again, expected)  # the refused seeds re-seeded nothing
    vec.close()
    fresh.close()


def test_an_engine_reset_ends_that_robots_episode_as_diverged_and_the_single_envs_alike():
    """A state MuJoCo cannot go on from (joint speeds of 1e8 rad/s: its BADQACC warning, on which it resets
    the simulation to the model's initial pose and carries on) ends the episode as diverged — that robot's
    alone in the vector env, which restarts it in the same step; the single MuJoCo env's alike (before, both
    walked on from the model's initial pose as if nothing had happened)."""
    vec = make_vec("spejbl", 3)
    vec.reset(seed=0)
    vec.unwrapped.physics.batch.qvel[1, 6:] = 1e8
    obs, rewards, terminated, _, info = vec.step(np.zeros((3, 12), dtype=np.float32))
    assert terminated.tolist() == [False, True, False]
    assert info["final_info"]["diverged"][1] and not info["_diverged"][1]
    assert np.isfinite(obs).all()
    _, _, terminated, _, _ = vec.step(np.zeros((3, 12), dtype=np.float32))
    assert not terminated.any()  # the restarted robot walks on
    vec.close()
    env = gym.make(ENV_IDS["spejbl"], engine="mujoco")
    env.reset(seed=0)
    env.unwrapped.sim.data.qvel[6:] = 1e8
    _, _, terminated, _, info = env.step(np.zeros(12, dtype=np.float32))
    assert terminated and info["diverged"]
    env.close()
