"""The planners' expert policies walk in PyBullet: steps, speed, CoP, reaction and torques against the
plan; the measured ZMP against the dynamics core's while the reference is replayed; determinism."""
import gymnasium as gym
import numpy as np
import pytest

import biped_envs
from biped_envs.expert_report import main as report_main
from biped_envs.expert_report import run_expert, summarise

ROBOTS = ["spejbl", "planar7", "dany_walker"]
PAIRS = [(robot, "optimal") for robot in ROBOTS] + [(robot, "lipm") for robot in ROBOTS] + [("dany_walker", "cubic")]
"""(robot, planner) pairs whose experts must walk: every robot with the optimal gait and the LIPM, and
Dany Walker with Cuevas' cubic planner (its own robot)."""


@pytest.fixture(scope="module")
def expert_runs():
    """22 half steps of each pair's expert (about 5 s of CPU each)."""
    runs = {pair: summarise(run_expert(*pair, half_steps=22, progress=False)) for pair in PAIRS}
    runs.update({robot: runs[(robot, "optimal")] for robot in ROBOTS})
    return runs


@pytest.mark.parametrize("pair", PAIRS, ids=lambda p: f"{p[0]}-{p[1]}")
def test_expert_walks_twenty_steps_at_the_reference_speed_with_the_cop_inside(expert_runs, pair):
    s = expert_runs[pair]
    assert s["falls"] == 0, s["end"]
    assert s["half steps"] >= 20
    assert abs(s["speed ratio"] - 1.0) <= 0.15
    assert s["CoP inside [%]"] >= 95.0


def test_spejbl_expert_reaction_and_torques_are_the_planned_ones(expert_runs):
    """Mean normal reaction over single support within 10 % of the plan; joint torques within
    0.1 N m rms (5 % of the 2 N m limit) of the planned ones."""
    s = expert_runs["spejbl"]
    planned = s["normal force SS planned [N]"]
    assert abs(s["normal force SS measured [N]"] - planned) <= 0.10 * planned
    assert s["torque rms error [N m]"] <= 0.1


@pytest.mark.parametrize("pair", PAIRS, ids=lambda p: f"{p[0]}-{p[1]}")
def test_measured_zmp_follows_the_dynamics_zmp_while_the_reference_is_replayed(expert_runs, pair):
    """The contact CoP in the stance sole against the ZMP of the dynamics core for the reference motion,
    over single support. Stated tolerances: median <= 2 mm; 95th percentile <= 10 mm for the 3D robots,
    <= 30 mm for planar7 (forward only: the rig carries its roll moment), whose landing transients move
    its CoP for about 20 ms after each impact."""
    s = expert_runs[pair]
    assert s["CoP - planned median [mm]"] <= 2.0
    assert s["CoP - planned p95 [mm]"] <= (30.0 if pair[0] == "planar7" else 10.0)


def test_expert_is_deterministic_and_sb3_like():
    def rollout():
        env = gym.make("biped_envs/SpejblWalk-v2", control="pd")
        expert = biped_envs.make_expert(env)
        obs, _ = env.reset(seed=5)
        actions, observations = [], [obs]
        for _ in range(60):
            action, state = expert.predict(obs, deterministic=True)
            assert state is None and action.dtype == np.float32 and env.action_space.contains(action)
            obs, _, term, _, _ = env.step(action)
            actions.append(action)
            observations.append(obs)
            if term:
                break
        batch, _ = expert.predict(np.stack(observations[:3]))
        assert batch.shape == (3,) + env.action_space.shape
        with pytest.raises(ValueError, match="obs must have shape"):
            expert.predict(np.zeros(5))
        env.close()
        return np.array(actions), np.array(observations)

    a, b = rollout(), rollout()
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_pd_expert_reproduces_the_feedforward_pd_law():
    """In pd control the expert's joint targets make the env's PD torque equal PD on the reference plus
    the planned torque (checked on the first substep, unclipped), up to the float32 action and the
    expert's feed-forward table (one sample per physics step): 0.2 % of the torque limit."""
    env = gym.make("biped_envs/DanyWalkerWalk-v2", control="pd").unwrapped
    expert = biped_envs.make_expert(env)
    obs, _ = env.reset(seed=1)
    n = env.robot.n_joints
    action, _ = expert.predict(obs)
    t = expert.reference_time(obs)  # the time of the step the action is for
    assert t == pytest.approx(env.t % env.gait.period, abs=1e-6)
    G = env.controller.schedule.at(env.t)  # (pd control keeps the stance foot's gains in the air)
    q, qd = env.sim.joint_state()
    q_ref, qd_ref, _ = (x[0] for x in env.gait.sample(np.array([env.t])))
    mid = 0.5 * (env.robot.upper_limits + env.robot.lower_limits)
    half = 0.5 * (env.robot.upper_limits - env.robot.lower_limits)
    tau_pd = G[:, :n] @ (mid + action.astype(float) * half - q) - G[:, n:] @ qd
    tau_law = G @ np.concatenate([q_ref - q, qd_ref - qd]) + env.gait.torques(np.array([env.t]))[0]
    assert np.max(np.abs(tau_pd - tau_law)) <= 2e-3 * np.max(env.robot.torque_limits)
    env.close()


def test_expert_report_writes_its_table_and_pictures(tmp_path):
    report_main(["--robots", "dany_walker", "--steps", "2", "--gif-steps", "4", "--out", str(tmp_path)])
    text = (tmp_path / "report.md").read_text()
    assert "| dany_walker | optimal |" in text
    for suffix in ("_cop.png", "_tracking.png", "_reaction.png", ".gif"):
        assert (tmp_path / f"dany_walker_optimal{suffix}").stat().st_size > 1000


@pytest.mark.parametrize("env_id", ["biped_envs/SpejblWalk-v2", "biped_envs/DanyWalkerWalk-v2"])
def test_pd_expert_law_holds_on_every_substep_of_a_cycle_and_it_walks(env_id):
    """Over a full cycle from a random phase, on every substep the pd torque the expert's held targets
    produce equals the law PD-on-the-reference + feed-forward at the step's start under that substep's
    gains (0.2 % of the torque limit: the float32 action and the feed-forward table; steps on which the
    action space clipped a target are skipped — SPEJBL's ankle-roll and hip-roll targets leave their
    range around the impacts) — a step mixing
    two stance legs' gain regimes would be off by several times the limit — and it walks the cycle."""
    env = gym.make(env_id, control="pd").unwrapped
    expert = biped_envs.make_expert(env)
    obs, _ = env.reset(seed=4)
    captured = []
    step_pd = env.sim.step_pd

    def spy(bias, gains, external=None):
        captured.append((np.array(bias), np.array(np.broadcast_to(gains, (len(bias),) + np.shape(gains)[-2:]))))
        return step_pd(bias, gains, external)

    env.sim.step_pd = spy
    worst, checked = 0.0, 0
    cycle = int(round(env.gait.period / env.dt))
    for _ in range(cycle):
        tick = env.tick
        action, _ = expert.predict(obs)
        obs, _, term, _, _ = env.step(action)
        assert not term
        bias, G = captured[-1]
        q_refs, qd_refs, _ = env.track.window(tick, 1)
        tau_ref = env.gait.torques(np.array([env.track.time(tick)]))[0]
        law = G @ np.concatenate([q_refs[0], qd_refs[0]]) + tau_ref  # (fs, n): each substep's gains
        if np.all(np.abs(action) < 1.0 - 1e-6):  # the action space clipped no target (Kp couples them all)
            checked += 1
            worst = max(worst, float(np.max(np.abs(bias - law) / env.robot.torque_limits)))
    assert checked >= cycle // 2 and worst <= 2e-3, (checked, worst)
    env.close()


@pytest.mark.parametrize("robot, frame_skip", [("spejbl", 1), ("spejbl", 2), ("dany_walker", 1), ("dany_walker", 2),
                                               ("planar7", 1)])
def test_the_torque_control_expert_walks_at_the_control_rate_it_needs(robot, frame_skip):
    """In torque control the expert's PD is held over a control step: at the env's bandwidth it walks
    10 half steps at 1 ms (every robot) and 2 ms (SPEJBL, Dany Walker). (It falls at 5 and 10 ms;
    the former fixed 8 rad/s fell at every rate, after 1.0-5.4 half steps at 1 ms.)"""
    from biped_envs.registry import ENV_IDS

    env = gym.make(ENV_IDS[robot], control="torque", frame_skip=frame_skip, reference_state_init=False,
                   reset_noise_scale=0.0, max_episode_steps=10 ** 7)
    expert = biped_envs.make_expert(env)
    u = env.unwrapped
    assert expert.torque_frequency == u.config.control.pd_frequency
    obs, _ = env.reset(seed=0)
    for _ in range(int(np.ceil(10 * u.gait.half_period / u.dt))):
        obs, _, terminated, _, _ = env.step(expert.predict(obs)[0])
        assert not terminated
    env.close()


def _walks_from_noisy_starts(env_id, planner, **kwargs):
    """Of 20 seeded resets (random phase, reset noise), how many walk 10 half steps under the expert."""
    env = gym.make(env_id, planner=planner, max_episode_steps=10 ** 7, **kwargs)
    expert = biped_envs.make_expert(env)
    u = env.unwrapped
    walked = 0
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        for _ in range(int(np.ceil(10 * u.gait.half_period / u.dt))):
            obs, _, terminated, _, _ = env.step(expert.predict(obs)[0])
            if terminated:
                break
        walked += not terminated
    env.close()
    return walked


@pytest.mark.slow
@pytest.mark.parametrize("robot, planner", [(r, p) for r in ROBOTS for p in ("optimal", "lipm", "cubic")])
def test_the_expert_walks_from_at_least_19_of_20_random_noisy_starts(robot, planner):
    """At the registered defaults (random phase, reset noise 0.01), residual control, 10 half steps
    (measured: 20 of 20 for every pair but planar7's cubic, 19; with ``airborne_gains="stance"`` planar7
    walked 17, 19 and 12 of 20 — see the next test)."""
    from biped_envs.registry import ENV_IDS

    assert _walks_from_noisy_starts(ENV_IDS[robot], planner) >= 19


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["optimal", "cubic"])
def test_planar7s_weak_experts_walk_from_noisy_starts_at_a_finer_physics_step(planner):
    """With the stance foot's gains kept in the air (``airborne_gains="stance"``, v1's law) planar7's
    optimal and cubic experts fall from noisy starts at the 1 ms physics step (17 and 12 of 20) but walk
    from >= 19 of 20 at 0.25 ms, with the same law, control step (10 ms) and starts (measured 20 and 20;
    at 0.5 ms 20 and 15): what they lacked was not a model but a PD stable when the stance foot rocks
    off the ground, which the free-floating gains give at 1 ms (the previous test)."""
    from biped_envs.registry import ENV_IDS

    assert _walks_from_noisy_starts(ENV_IDS["planar7"], planner, sim_timestep=0.00025, frame_skip=40,
                                    airborne_gains="stance") >= 19


@pytest.mark.parametrize("robot, planner", [("spejbl", "optimal"), ("dany_walker", "cubic"), ("planar7", "lipm")])
def test_a_batch_of_observations_gets_each_ones_own_action_in_one_call(robot, planner):
    """The expert's batch path (array code over the observations: a vector env's robots relabelled in one
    call) gives each observation the action it gets alone, bit for bit, in every control mode, the first
    observation of each episode included (no contact force yet: the free-floating gains)."""
    from biped_envs import ENV_IDS, make_expert

    for control, kwargs in (("pd", {}), ("torque", {}), ("residual", {"feedforward": False})):
        env = gym.make(ENV_IDS[robot], planner=planner, control=control, **kwargs)
        expert = make_expert(env)
        observations = []
        for seed in range(3):
            obs, _ = env.reset(seed=seed)
            for _ in range(20):
                observations.append(obs)
                obs, _, terminated, truncated, _ = env.step(expert.predict(obs)[0])
                if terminated or truncated:
                    break
        batch = np.array(observations)
        alone = np.stack([expert.predict(o)[0] for o in batch])
        assert np.array_equal(expert.predict(batch)[0], alone), control
        env.close()
