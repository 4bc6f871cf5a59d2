"""Domain randomisation and pushes: draws in their ranges and seeded, every entry reaching the physics,
the push's momentum, bad ranges refused before any client exists."""
import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs.bullet import pb
from biped_envs.registry import ENV_IDS

SPEJBL, PLANAR7, DANY = ENV_IDS["spejbl"], ENV_IDS["planar7"], ENV_IDS["dany_walker"]
ALL_ON = dict(mass_scale=(0.8, 1.2), com_offset=0.005, friction_scale=(0.5, 1.5), motor_strength=(0.7, 1.0),
              pd_gain_scale=(0.8, 1.2), action_latency=2,
              observation_noise={"joint_velocity": 0.05, "hip_height": 0.01},
              push_interval=(0.3, 0.6), push_dv=(0.05, 0.2))


def connected_clients() -> int:
    return sum(pb.getConnectionInfo(physicsClientId=i)["isConnected"] for i in range(1024))


def _rollout(env, seed, steps=60):
    obs, info = env.reset(seed=seed)
    out, draws = [obs], info["randomization"]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        obs, reward, term, trunc, info = env.step(rng.uniform(-0.2, 0.2, env.action_space.shape))
        out.append(np.append(obs, reward))
        if term or trunc:
            break
    return np.concatenate(out), draws


def test_the_same_seed_gives_the_same_draws_and_rollout_and_draws_lie_in_their_ranges():
    env = gym.make(SPEJBL, **ALL_ON)
    a, da = _rollout(env, 3)
    b, db = _rollout(env, 3)
    c, dc = _rollout(env, 4)
    assert np.array_equal(a, b) and all(np.array_equal(da[k], db[k]) for k in da)
    assert not np.array_equal(da["mass_scale"], dc["mass_scale"])
    for seed in range(20):
        d = env.reset(seed=seed)[1]["randomization"]
        assert np.all((d["mass_scale"] >= 0.8) & (d["mass_scale"] <= 1.2)) and d["mass_scale"].shape == (13,)
        assert np.all(np.abs(d["com_offset"]) <= 0.005) and d["com_offset"].shape == (13, 3)
        assert 0.5 <= d["friction_scale"] <= 1.5 and d["action_latency"] in (0, 1, 2)
        assert np.all((d["motor_strength"] >= 0.7) & (d["motor_strength"] <= 1.0))
        assert np.all((d["pd_gain_scale"] >= 0.8) & (d["pd_gain_scale"] <= 1.2))
    env.close()


@pytest.mark.parametrize("key, value", [("mass_scale", (1.2, 0.8)), ("mass_scale", (0.0, 1.0)),
                                        ("friction_scale", (-1.0, 1.0)), ("motor_strength", (0.5, np.inf)),
                                        ("pd_gain_scale", 1.0), ("action_latency", -1), ("com_offset", -0.01),
                                        ("observation_noise", {"joint_position": -0.1}),
                                        ("observation_noise", {"knees": 0.1}), ("push_interval", (2.0, 1.0)),
                                        ("push_dv", (0.1, np.nan)), ("push_duration", 0.0),
                                        ("push_direction", "up")])
def test_bad_ranges_name_their_keyword_before_any_client_exists(key, value):
    before = connected_clients()
    with pytest.raises(ValueError, match=key):
        gym.make(SPEJBL, **{key: value})
    assert connected_clients() == before


def test_mass_friction_and_motor_strength_reach_pybullet():
    env = gym.make(DANY, mass_scale=(0.5, 1.5), friction_scale=(0.3, 0.6), motor_strength=(0.5, 0.8),
                   control="torque").unwrapped
    nominal = gym.make(DANY).unwrapped
    d = env.reset(seed=1)[1]["randomization"]
    sim = env.sim
    for j in range(env.robot.n_links):
        link = sim.link_id(j)
        mass, _, inertia = pb.getDynamicsInfo(sim.body, link, physicsClientId=sim.client)[:3]
        inertia0 = pb.getDynamicsInfo(nominal.sim.body, link, physicsClientId=nominal.sim.client)[2]
        assert mass == pytest.approx(env.robot.links[j].mass * d["mass_scale"][j], rel=1e-9)
        assert np.allclose(inertia, np.asarray(inertia0) * d["mass_scale"][j], rtol=1e-9)
    nominal.close()
    foot = pb.getDynamicsInfo(sim.body, sim.foot_links[1], physicsClientId=sim.client)[1]
    assert foot == pytest.approx(env.robot.friction_coefficient * d["friction_scale"], rel=1e-9)
    assert sim.total_mass() == pytest.approx(sum(l.mass * s for l, s in zip(env.robot.links, d["mass_scale"])))
    # motor strength clips: a full action saturates at the scaled limits, not the robot's
    info = env.step(np.ones(env.robot.n_joints, dtype=np.float32))[4]
    assert np.allclose(info["torques"], env.robot.torque_limits * d["motor_strength"], rtol=1e-12)
    # a new episode draws again and restores nothing of the last (the nominal is the base)
    d2 = env.reset(seed=2)[1]["randomization"]
    link = sim.link_id(4)
    assert pb.getDynamicsInfo(sim.body, link, physicsClientId=sim.client)[0] == pytest.approx(
        env.robot.links[4].mass * d2["mass_scale"][4], rel=1e-9)
    env.close()


def test_latency_delays_the_applied_action_by_exactly_its_draw():
    env = gym.make(SPEJBL, control="torque", action_latency=3, reference_state_init=False).unwrapped
    rng = np.random.default_rng(0)
    for seed in range(6):
        delay = env.reset(seed=seed)[1]["randomization"]["action_latency"]
        actions = rng.uniform(-0.05, 0.05, (8, 12))
        applied = [env.step(a)[4]["torques"] / env.robot.torque_limits for a in actions]
        for k in range(8):
            expected = actions[k - delay] if k >= delay else np.zeros(12)
            assert np.allclose(applied[k], expected, atol=1e-12), (seed, delay, k)
    env.close()


def test_pd_gain_scale_scales_each_joints_gain_row():
    env = gym.make(SPEJBL, pd_gain_scale=(0.5, 1.5)).unwrapped
    scale = env.reset(seed=5)[1]["randomization"]["pd_gain_scale"]
    seen = []
    step_pd = env.sim.step_pd

    def spy(bias, gains, external=None):
        seen.append(np.array(gains))
        return step_pd(bias, gains, external)

    env.step(np.zeros(12, dtype=np.float32))  # (a reset's first step has the free-floating gains)
    env.sim.step_pd = spy
    env.step(np.zeros(12, dtype=np.float32))
    nominal = env.controller.schedule.at(env.t - env.dt)
    assert np.allclose(seen[0], nominal * scale[:, None], rtol=1e-12)
    env.close()


def test_observation_noise_touches_only_its_entries_with_its_std():
    quiet = gym.make(PLANAR7, reset_noise_scale=0.0).unwrapped
    noisy = gym.make(PLANAR7, reset_noise_scale=0.0, observation_noise={"joint_velocity": 0.1}).unwrapped
    layout = quiet.observation_layout
    diffs = []
    for env in (quiet, noisy):
        env.reset(seed=0)
    a = np.zeros(6, dtype=np.float32)
    for _ in range(200):
        diffs.append(noisy.step(a)[0] - quiet.step(a)[0])
    d = np.array(diffs)
    inside = d[:, layout["joint_velocity"]]
    outside = np.delete(d, np.r_[layout["joint_velocity"]], axis=1)
    assert np.all(outside == 0.0)  # the same physics, the other entries untouched
    assert 0.09 < inside.std() < 0.11 and abs(inside.mean()) < 0.01
    quiet.close()
    noisy.close()


def _linear_momentum(sim):
    c, body = sim.client, sim.body
    total = np.zeros(3)
    for link in [sim.link_id(j) for j in range(sim.robot.n_links)]:
        mass = pb.getDynamicsInfo(body, link, physicsClientId=c)[0]
        v = pb.getBaseVelocity(body, physicsClientId=c)[0] if link == -1 else \
            pb.getLinkState(body, link, computeLinkVelocity=1, physicsClientId=c)[6]
        total += mass * np.asarray(v)
    return total


@pytest.mark.parametrize("kwargs", [{}, {"mass_scale": (1.3, 1.5)}])
def test_a_push_changes_the_robots_momentum_by_its_impulse(kwargs):
    """In the air without gravity (no ground force, no weight), a push of dv changes the total linear
    momentum by M dv (F duration) to within 2 %, M the simulated mass."""
    env = gym.make(SPEJBL, control="torque", reference_state_init=False, reset_noise_scale=0.0, **kwargs).unwrapped
    env.reset(seed=0, options={"push": {"time": 0.02, "dv": 0.25, "direction": "left", "duration": 0.05}})
    sim = env.sim
    pose = env.gait.root_pose(np.array([0.0]))[0]
    pose[2, 3] += 1.0
    q = env.gait.sample(np.array([0.0]))[0][0]
    sim.reset(q, np.zeros(12), pose, np.zeros(6))
    pb.setGravity(0.0, 0.0, 0.0, physicsClientId=sim.client)
    assert np.allclose(_linear_momentum(sim), 0.0, atol=1e-9)
    pushed = []
    for _ in range(10):
        pushed.append(env.step(np.zeros(12, dtype=np.float32))[4]["push"]["active"])
    p = _linear_momentum(sim)
    M = sim.total_mass()
    assert pushed[:2] == [False, False] and all(pushed[2:7]) and not any(pushed[7:])
    assert np.linalg.norm(p - np.array([0.0, M * 0.25, 0.0])) <= 0.02 * M * 0.25
    env.close()


def test_random_pushes_follow_their_schedule():
    env = gym.make(PLANAR7, push_interval=(0.2, 0.3), push_duration=0.04, push_dv=(0.01, 0.02),
                   push_direction="backward", max_episode_steps=10 ** 6).unwrapped
    env.reset(seed=0)
    starts, active, last = [], False, None
    for k in range(150):
        info = env.step(np.zeros(6, dtype=np.float32))[4]["push"]
        if info["active"] and not active:
            starts.append(k * env.dt)
            assert info["force"][0] < 0 and info["force"][1] == 0 and 0.01 <= info["dv"] <= 0.02
            assert info["heading"] == pytest.approx(np.pi)
        active, last = info["active"], info
    gaps = np.diff(starts)
    assert len(starts) >= 4 and np.all((gaps >= 0.2 + 0.04 - 0.011) & (gaps <= 0.3 + 0.04 + 0.011))
    assert last["count"] >= len(starts) - 1
    env.close()


def test_bad_single_pushes_are_refused():
    env = gym.make(SPEJBL)
    for bad in ({"time": 0.1, "dv": 0.1}, {"time": -1, "dv": 0.1, "direction": "left"},
                {"time": 0.1, "dv": 0.1, "direction": "up"}, {"time": 0.1, "dv": 0.1, "direction": 0.0, "duration": 0}):
        with pytest.raises(ValueError, match="push"):
            env.reset(seed=0, options={"push": bad})
    env.close()


def test_centre_of_mass_offsets_move_the_measured_zmp_of_a_robot_standing_still():
    """Held still on one foot (joints locked by stiff position motors, which take up the offsets' joint
    torques), the ZMP measured from the contact forces is the ground projection of the centre of mass the
    offsets give, sum m_i (c_i + R_i delta_i) / M (<= 1 mm), well away from the nominal one: the couple
    offset_loads puts on the root is the offsets' whole moment on the rigid robot."""
    from reference.dynamics import inverse_dynamics, support_margin, zmp

    env = gym.make(SPEJBL, reference_state_init=False, reset_noise_scale=0.0, com_offset=0.02).unwrapped
    robot, gait, sim = env.robot, env.gait, env.sim
    t = np.linspace(0.05, gait.single_support_duration - 0.05, 60)
    q = gait.half_step(t)[0]
    _, wrench = inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q))
    k = int(np.argmax(support_margin(robot, zmp(robot, wrench))))
    offsets = env.reset(seed=3)[1]["randomization"]["com_offset"]
    sim.reset(q[k], np.zeros(12), gait.root_pose(np.array([t[k]]))[0])
    c = sim.client
    pb.setJointMotorControlArray(sim.body, sim.joints, pb.POSITION_CONTROL, targetPositions=list(q[k]),
                                 forces=[50.0] * 12, physicsClientId=c)
    for _ in range(1500):
        sim.apply_loads(None, sim.offset_loads()[1])
        pb.stepSimulation(physicsClientId=c)
    _, qd = sim.joint_state()
    assert np.abs(qd).max() < 1e-3 and sim.foot_forces()[1] == 0.0  # still, on one foot
    total, moment, nominal = 0.0, np.zeros(3), np.zeros(3)
    for j in range(robot.n_links):
        link = sim.link_id(j)
        mass = pb.getDynamicsInfo(sim.body, link, physicsClientId=c)[0]
        pose = sim.link_pose(link)  # the link's own frame, in which the offset was drawn
        centre = np.asarray(pb.getBasePositionAndOrientation(sim.body, physicsClientId=c)[0] if link == -1 else
                            pb.getLinkState(sim.body, link, physicsClientId=c)[0])
        total += mass
        moment += mass * (centre + pose[:3, :3] @ offsets[j])
        nominal += mass * centre
    cop, _, _ = env.contact_zmp()
    expected = (moment / total)[:2]
    assert np.linalg.norm(cop - expected) <= 1e-3
    assert np.linalg.norm(expected - (nominal / total)[:2]) > 3e-3  # the offsets moved it measurably
    env.close()


def test_the_offsets_generalised_forces_equal_the_couples_on_their_links():
    """One physics step in the air from a moving state: the joint torques and root couple of
    offset_loads give the same joint and root accelerations as each link's couple (R delta) x m g applied
    to it by PyBullet (to float noise)."""
    env = gym.make(DANY, control="torque", com_offset=0.02).unwrapped
    offsets = env.reset(seed=7)[1]["randomization"]["com_offset"]
    sim, robot = env.sim, env.robot
    c = sim.client
    rng = np.random.default_rng(1)
    q0, qd0 = env.gait.sample(np.array([0.2]))[0][0], rng.uniform(-0.5, 0.5, robot.n_joints)
    pose = env.gait.root_pose(np.array([0.2]))[0]
    pose[2, 3] += 1.0

    def one_step(generalised):
        sim.reset(q0, qd0, pose, np.array([0.1, 0.0, 0.0, 0.0, 0.2, 0.0]))
        if generalised:
            sim.step(np.zeros(robot.n_joints))  # set_com_offsets is on: offset_loads acts
        else:
            for j in range(robot.n_links):
                link = sim.link_id(j)
                mass = pb.getDynamicsInfo(sim.body, link, physicsClientId=c)[0]
                couple = np.cross(sim.link_pose(link)[:3, :3] @ offsets[j], mass * sim.gravity)
                pb.applyExternalTorque(sim.body, link, couple.tolist(), pb.WORLD_FRAME, physicsClientId=c)
            pb.setJointMotorControlArray(sim.body, sim.joints, pb.TORQUE_CONTROL, forces=[0.0] * robot.n_joints,
                                         physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
        return np.concatenate([sim.joint_state()[1], *sim.link_velocity(-1)])

    with_couples = one_step(False)
    with_generalised = one_step(True)
    env.sim.set_com_offsets(np.zeros_like(offsets))
    without = one_step(True)
    assert np.abs(with_generalised - with_couples).max() <= 1e-9 + 1e-6 * np.abs(with_couples - without).max()
    assert np.abs(with_couples - without).max() > 1e-4  # the offsets do act
    env.close()


def _link_quaternions(sim) -> np.ndarray:
    """PyBullet's quaternions of the robot's links now, the description's order (the root first)."""
    c = sim.client
    root = pb.getBasePositionAndOrientation(sim.body, physicsClientId=c) if sim._root_id == -1 else \
        pb.getLinkState(sim.body, sim._root_id, physicsClientId=c)
    links = pb.getLinkStates(sim.body, sim._robot_links[1:], physicsClientId=c)
    return np.array([v for state in [root, *links] for v in state[1]])


@pytest.mark.parametrize("env_id", [SPEJBL, PLANAR7, DANY])
def test_a_step_takes_the_offsets_quaternions_from_the_observations_read_of_the_same_state(env_id):
    """The PD step's offset loads use the link quaternions the last observation's read took: they equal
    PyBullet's of every link now bit for bit (planar7's root is a link, the others' the base), so the
    loads are a fresh read's; a physics step (step, step_pd) or a reset drops them (the state moved on)."""
    env = gym.make(env_id, com_offset=0.01).unwrapped
    env.reset(seed=2)
    sim = env.sim
    for _ in range(5):
        env.step(np.zeros(env.action_space.shape))
    stashed = sim._offset_quaternions
    assert np.array_equal(stashed, _link_quaternions(sim))
    joints, couple = sim.offset_loads(stashed)
    fresh_joints, fresh_couple = sim.offset_loads()
    assert np.array_equal(joints, fresh_joints) and couple == fresh_couple and np.any(joints != 0.0)
    sim.step(np.zeros(env.robot.n_joints))
    assert sim._offset_quaternions is None
    sim.read()
    assert np.array_equal(sim._offset_quaternions, _link_quaternions(sim))
    gains = env.controller.schedule.table[0]
    sim.step_pd(np.zeros((2, env.robot.n_joints)), gains)
    assert sim._offset_quaternions is None
    sim.read()
    q_ref, qd_ref, _ = env.gait.sample(np.array([0.1]))
    start = env.reset_sampler.state(env.np_random, 0.1, q_ref[0], qd_ref[0])
    sim.reset(start.q, start.qd, start.root_pose, start.root_twist)
    assert sim._offset_quaternions is None
    env.reset(seed=3)
    assert np.array_equal(sim._offset_quaternions, _link_quaternions(sim))
    env.close()


def test_the_rotation_quadratic_form_rotates_like_the_quaternion_matrix():
    """offset_loads rotates each offset and joint axis as a quadratic form in the link's quaternion:
    K (q q^T) equals R(q) v for random unit quaternions and vectors (to float noise), and a wrong
    polarisation (the off-diagonal halves dropped) would miss by O(|v|)."""
    from biped_envs.sim import _rotation_quadratic
    from reference.spatial import matrix_from_quaternion_xyzw

    rng = np.random.default_rng(4)
    vectors = rng.normal(size=(7, 3))
    K = _rotation_quadratic(vectors)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        expected = vectors @ matrix_from_quaternion_xyzw(q).T
        assert np.abs(K @ np.outer(q, q).ravel() - expected).max() <= 1e-14 * 10


def test_action_noise_is_gaussian_with_its_std_on_the_applied_action_and_seeded():
    """In torque control the applied torque is a * tau_max: with the zero action the applied one is the
    noise itself (clipped to [-1, 1]), zero-mean with the keyword's std, the same for the same seed."""
    env = gym.make(SPEJBL, control="torque", action_noise=0.05, reference_state_init=False).unwrapped
    runs = []
    for seed in (0, 0, 1):
        env.reset(seed=seed)
        applied = []
        for _ in range(150):
            _, _, term, _, info = env.step(np.zeros(12, dtype=np.float32))
            applied.append(info["torques"] / env.robot.torque_limits)
            if term:
                env.reset()
        runs.append(np.array(applied))
    assert np.array_equal(runs[0], runs[1]) and not np.array_equal(runs[0], runs[2])
    noise = runs[0]
    assert 0.047 < noise.std() < 0.053 and abs(noise.mean()) < 0.003
    assert abs(np.corrcoef(noise[:-1].ravel(), noise[1:].ravel())[0, 1]) < 0.05  # fresh every control step
    env.close()
    with pytest.raises(ValueError, match="action_noise"):
        gym.make(SPEJBL, action_noise=-0.01)
