"""The walking environments: Gymnasium and SB3 checkers, determinism, reward bookkeeping, bad actions."""
import warnings

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs.gaits import reference_gait

IDS = ["biped_envs/SpejblWalk-v2", "biped_envs/DanyWalkerWalk-v2", "biped_envs/Planar7Walk-v2"]
CONTROLS = ["torque", "pd", "residual"]


@pytest.mark.parametrize("env_id", IDS)
def test_shipped_reference_gaits_are_feasible(env_id):
    gait = reference_gait(gym.spec(env_id).kwargs["robot"])
    assert min(gait.constraint_margins.values()) >= -gait.solver.check_tolerance
    assert gait.step_length > 0


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("control", CONTROLS)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id, control):
    from gymnasium.utils.env_checker import check_env as gym_check
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make(env_id, control=control)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check(env.unwrapped, skip_render_check=True)
        sb3_check(env.unwrapped, warn=True)
    env.close()


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_gymnasium_checker_passes_with_its_render_check_on_a_headless_machine(engine, monkeypatch):
    """Gymnasium's check_env makes an env for every render mode the metadata advertises and renders it:
    without a display (or on MuJoCo, which has no window) the env advertises only rgb_array."""
    from gymnasium.utils.env_checker import check_env as gym_check

    monkeypatch.delenv("DISPLAY", raising=False)
    env = gym.make(IDS[0], engine=engine, render_mode="rgb_array")
    assert env.unwrapped.metadata["render_modes"] == ["rgb_array"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check(env.unwrapped)
    env.close()


@pytest.mark.parametrize("answers", [True, False])
def test_metadata_is_the_instance_s_render_modes_and_control_rate(answers, monkeypatch):
    from biped_envs import bullet

    monkeypatch.setattr(bullet, "x_display_reachable", lambda display: answers)  # an X server, or a stale DISPLAY
    monkeypatch.setattr(bullet.sys, "platform", "linux")
    bullet._reachable_once.cache_clear()
    monkeypatch.setenv("DISPLAY", ":7")
    env = gym.make(IDS[0], frame_skip=5)
    modes = ["rgb_array", "human"] if answers else ["rgb_array"]
    assert env.unwrapped.metadata == {"render_modes": modes, "render_fps": 200}  # 1 / (5 ms), an integer
    assert type(env.unwrapped.metadata["render_fps"]) is int
    on_mujoco = gym.make(IDS[0], engine="mujoco", frame_skip=3)
    assert on_mujoco.unwrapped.metadata == {"render_modes": ["rgb_array"], "render_fps": pytest.approx(1000 / 3)}
    assert type(env.unwrapped).metadata["render_modes"] == ["rgb_array", "human"]  # the class: every mode
    bullet._reachable_once.cache_clear()
    env.close()
    on_mujoco.close()


def test_reset_refuses_options_it_does_not_take():
    env = gym.make(IDS[0])
    push = {"time": 0.1, "dv": 0.1, "direction": "forward"}
    for options, message in [({"psh": push}, r"among \['command', 'push'\], got \['psh'\]"),
                             ("push", "must be a dict"),
                             ({"push": dict(push, durration=0.1)}, "no other keys")]:
        with pytest.raises(ValueError, match=message):
            env.reset(seed=0, options=options)
    first, _ = env.reset(seed=0, options={})
    again, _ = env.reset(seed=0, options={"push": push})  # the keys it takes: a single push
    assert np.array_equal(first, again)
    env.close()


def _rollout(env_id, seed, steps=200):
    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    rewards, flags = [], []
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        out.append(obs)
        rewards.append(r)
        flags.append(term)
        if term or trunc:
            obs, _ = env.reset()
    env.close()
    return np.array(out), np.array(rewards), np.array(flags)


def test_same_seed_same_rollout():
    a = _rollout(IDS[0], seed=3)
    b = _rollout(IDS[0], seed=3)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    c = _rollout(IDS[0], seed=4)
    assert not np.array_equal(a[0], c[0])


def test_seeded_reset_is_independent_of_the_past():
    env = gym.make(IDS[0])
    first, _ = env.reset(seed=7)
    for _ in range(20):
        env.step(env.action_space.sample())
    again, _ = env.reset(seed=7)
    assert np.array_equal(first, again)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_reward_is_the_sum_of_its_terms_and_types_are_plain(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)  # reproducible random actions
    for _ in range(30):
        obs, reward, term, trunc, info = env.step(env.action_space.sample())
        assert type(reward) is float and type(term) is bool and type(trunc) is bool
        assert obs.dtype == np.float32 and np.all(np.isfinite(obs))
        assert reward == sum(info["reward_terms"].values())
        assert all(k.startswith(("reward_", "cost_")) for k in info["reward_terms"])
        if term:
            env.reset()
    env.close()


def test_bad_actions_raise_before_touching_the_simulation():
    env = gym.make(IDS[0])
    env.reset(seed=0)
    state = env.unwrapped.sim.joint_state()
    with pytest.raises(ValueError, match=r"shape \(12,\)"):
        env.step(np.zeros(11))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full(12, np.nan))
    after = env.unwrapped.sim.joint_state()
    assert all(np.array_equal(a, b) for a, b in zip(state, after))
    # an out-of-range action acts exactly like the clipped one
    env.reset(seed=1)
    o1 = env.step(np.full(12, 5.0))[0]
    env.reset(seed=1)
    o2 = env.step(np.ones(12))[0]
    assert np.array_equal(o1, o2)
    env.close()


def test_bad_arguments_name_themselves():
    with pytest.raises(ValueError, match="control"):
        gym.make(IDS[0], control="position")
    with pytest.raises(ValueError, match="unknown keyword"):
        gym.make(IDS[0], tracking_everything=1.0)
    with pytest.raises(ValueError, match="planner"):
        gym.make(IDS[0], planner="spline_magic")
    with pytest.raises(ValueError, match="step_duration and speed"):
        gym.make(IDS[0], planner="lipm", speed=0.2)


def test_rgb_array_render():
    env = gym.make(IDS[0], render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 0
    env.close()
    env.close()  # twice is harmless


def test_same_seed_same_rollout_in_a_fresh_process():
    import subprocess
    import sys

    code = ("import numpy as np, tests.biped_envs.test_walk_env as t;"
            "o, r, f = t._rollout(t.IDS[0], seed=3, steps=100);"
            "print(repr(float(o.sum())), repr(float(r.sum())), int(f.sum()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    o, r, f = _rollout(IDS[0], seed=3, steps=100)
    assert out.stdout.split() == [repr(float(o.sum())), repr(float(r.sum())), str(int(f.sum()))]


def test_resets_do_not_leak_memory():
    import resource

    env = gym.make(IDS[0])
    for _ in range(200):
        env.reset()
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB
    for i in range(10_000):
        env.reset(seed=i)
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    env.close()
    assert grown < 10 * 1024
    for _ in range(100):
        gym.make(IDS[1]).close()
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 20 * 1024


def test_copied_env_is_independent():
    import copy
    import pickle

    env = gym.make(IDS[0]).unwrapped
    env.reset(seed=0)
    twin = copy.deepcopy(env)
    clone = pickle.loads(pickle.dumps(env))
    assert twin.sim.client != env.sim.client != clone.sim.client
    a, _ = env.reset(seed=5)
    b, _ = twin.reset(seed=5)
    env.step(np.ones(12, dtype=np.float32))
    c = twin.step(np.zeros(12, dtype=np.float32))[0]
    d = clone.reset(seed=5)[0]
    assert np.array_equal(a, b) and np.array_equal(a, d)
    assert np.all(np.isfinite(c))
    for e in (env, twin, clone):
        e.close()


def _make_spejbl():

    return gym.make(IDS[0])


def test_vector_envs_step():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv([_make_spejbl, _make_spejbl], start_method="spawn")
    obs = vec.reset()
    assert obs.shape == (2, 63)
    obs, rewards, dones, infos = vec.step(np.zeros((2, 12), dtype=np.float32))
    assert obs.shape == (2, 63) and rewards.shape == (2,) and "reward_terms" in infos[0]
    vec.close()
    avec = gym.vector.AsyncVectorEnv([_make_spejbl, _make_spejbl])
    obs, _ = avec.reset(seed=0)
    obs, rewards, term, trunc, _ = avec.step(np.zeros((2, 12), dtype=np.float32))
    assert obs.shape == (2, 63) and np.all(np.isfinite(obs))
    avec.close()


def test_contact_zmp_equals_the_dynamics_zmp_standing_still_on_one_foot():
    """Held still on one foot (the joints locked by stiff position motors, on a single-support pose whose
    CoM lies well inside the sole), the ZMP measured from PyBullet's contact forces equals the analytic
    ZMP of the dynamics core, the CoM's ground projection (<= 1 mm)."""
    from biped_envs.bullet import pb
    from reference.dynamics import inverse_dynamics, support_margin, zmp

    env = gym.make(IDS[0], reference_state_init=False, reset_noise_scale=0.0).unwrapped
    robot, gait, sim = env.robot, env.gait, env.sim
    t = np.linspace(0.05, gait.single_support_duration - 0.05, 60)
    q = gait.half_step(t)[0]
    _, wrench = inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q))
    k = int(np.argmax(support_margin(robot, zmp(robot, wrench))))
    env.reset(seed=0)
    sim.reset(q[k], np.zeros(12), gait.root_pose(np.array([t[k]]))[0])
    pb.setJointMotorControlArray(sim.body, sim.joints, pb.POSITION_CONTROL, targetPositions=list(q[k]),
                                 forces=[50.0] * 12, physicsClientId=sim.client)
    for _ in range(1500):
        pb.stepSimulation(physicsClientId=sim.client)
    _, qd_now = sim.joint_state()
    v, w = sim.link_velocity(-1)
    assert np.abs(qd_now).max() < 1e-3 and np.linalg.norm(v) < 1e-3  # still
    assert sim.foot_forces()[1] == 0.0  # on one foot
    cop, polygon, margin = env.contact_zmp()
    assert np.linalg.norm(cop - sim.center_of_mass()[:2]) <= 1e-3
    assert margin > 0 and len(polygon) == 4
    env.close()


def test_human_render_without_a_display_raises_a_clear_error(monkeypatch):
    from biped_envs.bullet import DisplayError

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(DisplayError, match="display"):
        gym.make(IDS[0], render_mode="human")


def test_ten_thousand_random_steps_stay_finite_inside_the_space_and_sum_exactly():
    env = gym.make(IDS[0])
    space = env.observation_space
    env.reset(seed=11)
    env.action_space.seed(11)  # reproducible random actions
    episodes = 0
    for _ in range(10_000):
        obs, reward, term, trunc, info = env.step(env.action_space.sample())
        assert np.all(np.isfinite(obs)) and space.contains(obs)
        assert reward == sum(info["reward_terms"].values())
        if term or trunc:
            episodes += 1
            env.reset()
    env.close()
    assert episodes > 0


def test_planar_robot_stays_in_its_sagittal_plane():
    """planar7 on its rig: the placement matches the reference exactly, and after random actions the
    robot has not left the plane (no lateral motion, roll or yaw of any link)."""
    from reference.kinematics import forward_kinematics

    env = gym.make("biped_envs/Planar7Walk-v2").unwrapped
    env.reset(seed=0)
    sim, robot = env.sim, env.robot
    q, _ = sim.joint_state()
    root = env.gait.root_pose(np.array([env.t]), q[None])[0]  # the stance foot on its footprint
    frames = root @ forward_kinematics(robot, q)
    from biped_envs.sim import CONTACT_SINK
    frames[:, 2, 3] -= CONTACT_SINK  # placed just into the ground
    assert max(np.abs(sim.link_pose(sim.link_id(j)) - frames[j]).max() for j in range(robot.n_links)) < 1e-9
    start = [sim.link_pose(sim.link_id(j)) for j in range(robot.n_links)]
    for _ in range(100):
        _, _, term, _, _ = env.step(env.action_space.sample())
        if term:
            break
    for j in range(robot.n_links):
        T = sim.link_pose(sim.link_id(j))
        assert abs(T[1, 3] - start[j][1, 3]) < 1e-6  # no lateral motion
        turn = T[:3, :3] @ start[j][:3, :3].T
        assert abs(turn[1, 1] - 1.0) < 1e-9  # turned about the lateral axis only: no roll, no yaw
    env.close()


def _episode_return(env_id, policy, steps=400, seed=0):
    env = gym.make(env_id).unwrapped
    obs, _ = env.reset(seed=seed)
    layout = env.observation_layout
    q_start, total = layout.get(obs, "joint_position").copy(), 0.0
    for k in range(steps):
        q_ref = layout.get(obs, "reference_joint_position")
        obs, reward, term, _, _ = env.step(np.clip(policy(env, q_start, q_ref, k), -1, 1).astype(np.float32))
        total += reward
        if term:
            break
    env.close()
    return total


def _replay(env, q0, q_ref, k):
    return np.zeros(env.robot.n_joints)  # residual 0: PD on the reference


def _stand(env, q0, q_ref, k):
    return (q0 - q_ref) / env.residual_scale  # hold the first pose


def _dive(env, q0, q_ref, k):
    a = np.zeros(env.robot.n_joints)
    for i, name in enumerate(env.robot.joint_names):
        if name in ("r_hip", "l_hip") or name.endswith(("hip_pitch", "ankle_pitch")) or name in ("r_ankle", "l_ankle"):
            a[i] = 1.0 if name.startswith("r") else -1.0  # lean everything forward
    return a


def _hop(env, q0, q_ref, k):
    a = (q0 - q_ref) / env.residual_scale
    for i, name in enumerate(env.robot.joint_names):
        if "knee" in name:
            a[i] = 1.0 if name.startswith("l") else np.sin(0.6 * k)  # left leg tucked, right knee pumping
    return a


@pytest.mark.parametrize("env_id", IDS)
def test_exploits_earn_less_than_replaying_the_reference(env_id):
    reference = _episode_return(env_id, _replay)
    for policy in (_stand, _dive, _hop):
        assert _episode_return(env_id, policy) < reference, policy.__name__


@pytest.mark.slow
def test_planner_parameters_are_solved_at_construction():
    env = gym.make("biped_envs/DanyWalkerWalk-v2", speed=0.12).unwrapped
    assert env.gait.speed == pytest.approx(0.12, rel=1e-6)
    env.reset(seed=0)
    env.step(np.zeros(10, dtype=np.float32))
    env.close()
    with pytest.raises(ValueError, match="planner parameters"):
        gym.make("biped_envs/DanyWalkerWalk-v2", planner=env.gait, speed=0.1)


@pytest.mark.parametrize("combination, expected", [("exact", lambda mu: mu), ("product", lambda mu: mu ** 2)])
def test_the_soles_slide_at_the_robots_friction_coefficient(combination, expected):
    """PyBullet multiplies the two bodies' friction coefficients: a block with the soles' coefficient on
    the env's ground starts sliding at F / (m g) = mu (v2, ``exact``) — v1's ``product`` gave mu^2."""
    from biped_envs.bullet import pb

    env = gym.make(IDS[0], friction_combination=combination).unwrapped
    sim, mu = env.sim, env.robot.friction_coefficient
    c = sim.client
    foot = pb.getDynamicsInfo(sim.body, sim.foot_links[0], physicsClientId=c)[1]
    assert foot == pytest.approx(mu)
    shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.1, 0.1, 0.1], physicsClientId=c)
    block = pb.createMultiBody(1.0, shape, basePosition=[5.0, 5.0, 0.1], physicsClientId=c)
    pb.changeDynamics(block, -1, lateralFriction=foot, physicsClientId=c)

    def slides(ratio):
        pb.resetBasePositionAndOrientation(block, [5.0, 5.0, 0.1], [0, 0, 0, 1], physicsClientId=c)
        pb.resetBaseVelocity(block, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        for _ in range(200):
            pb.stepSimulation(physicsClientId=c)
        for _ in range(300):
            pb.applyExternalForce(block, -1, [ratio * 9.81, 0, 0], [5.0, 5.0, 0.1], pb.WORLD_FRAME, physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
        return pb.getBaseVelocity(block, physicsClientId=c)[0][0] > 0.05

    target = expected(mu)
    assert not slides(target - 0.05) and slides(target + 0.05)
    env.close()


@pytest.mark.parametrize("planner", ["lipm", "cubic", "optimal"])
def test_a_noisy_start_on_both_feet_keeps_the_swing_foot_on_its_footprint(planner):
    """At the start of the cycle both feet are on the ground: the reset's noise is taken up by the swing
    leg, whose sole stays flat on the ground (its corners at height 0 to 1e-6 m) and moves as the
    reference's; v1's reset (keep_feet_on_ground=False) put it up to a centimetre into the ground."""
    from reference.dynamics import swing_foot_jacobian
    from reference.kinematics import swing_foot_pose

    env = gym.make("biped_envs/Planar7Walk-v2", planner=planner, reference_state_init=False,
                   reset_noise_scale=0.02).unwrapped
    robot = env.robot
    q_ref, qd_ref, _ = env.gait.sample(np.array([0.0]))
    rows, deepest = [0, 2, 4], 0.0
    for seed in range(6):
        env.reset(seed=seed)
        q, qd = env.sim.joint_state()
        assert np.abs(q - q_ref[0]).max() > 1e-3  # perturbed
        T = swing_foot_pose(robot, q)
        heights = (np.asarray(robot.sole_corners()) @ T[:3, :3].T + T[:3, 3])[:, 0]
        assert np.abs(heights).max() <= 1e-6
        twist = swing_foot_jacobian(robot, q)[rows, 6:] @ qd
        assert np.allclose(twist, swing_foot_jacobian(robot, q_ref[0])[rows, 6:] @ qd_ref[0], atol=1e-9)
    legacy = gym.make("biped_envs/Planar7Walk-v2", planner=planner, reference_state_init=False,
                      reset_noise_scale=0.02, keep_feet_on_ground=False).unwrapped
    for seed in range(6):
        legacy.reset(seed=seed)
        q, _ = legacy.sim.joint_state()
        T = swing_foot_pose(robot, q)
        deepest = min(deepest, ((np.asarray(robot.sole_corners()) @ T[:3, :3].T + T[:3, 3])[:, 0]).min())
    assert deepest < -1e-3  # the noise alone sinks it
    env.close()
    legacy.close()
