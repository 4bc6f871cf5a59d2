"""The walking task's behaviour pinned by its meaning, not by hashes: each observation entry read by name
against the engine's own value, the reward's terms named exactly, the ZMP-margin term's sign and value,
and start phases that vary over seeds.

Before these, only the golden rollouts' hashes caught a layout swap (``hip_velocity`` and
``torso_angular_velocity`` exchanged), a sign flip of the ZMP-margin term, a term dropped from the
reward's list or a reset always starting at phase 0 (measured by mutating the code). They are written
against the public interface (``gym.make``, the observation layout, ``info``) and the engines' own
state, so they hold for any implementation of the task, batched or not.
"""
import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs import ENV_IDS
from biped_envs.bullet import pb

ENGINES = ["pybullet", "mujoco"]
REWARD_TERMS = ("reward_tracking_joint_position", "reward_tracking_joint_velocity", "reward_tracking_torso",
                "reward_progress", "reward_alive", "reward_zmp_margin", "cost_torque")
"""The walking reward's terms, in the order ``info["reward_terms"]`` gives them (the task's definition)."""


def _quaternion_xyzw(R) -> np.ndarray:
    """(x, y, z, w) of a rotation matrix (Shepperd's method, w >= 0)."""
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    return np.array([x, y, z, w])


def _bullet_truth(env) -> dict:
    """The observed quantities read from PyBullet directly (per-joint and per-link calls), at its state now."""
    sim, robot = env.sim, env.robot
    c, body = sim.client, sim.body
    states = [pb.getJointState(body, j, physicsClientId=c) for j in sim.joints]
    k = robot.torso_link
    torso, hip_link = sim.link_id(k), sim.link_id(k + 1)
    torso_state = pb.getLinkState(body, torso, computeLinkVelocity=True, computeForwardKinematics=True,
                                  physicsClientId=c)
    T_torso = sim.link_pose(torso)  # the URDF frame (the description's R_k)
    hip = 0.5 * (T_torso[:3, 3] + sim.link_pose(hip_link)[:3, 3])  # the midpoint of the two hip joints
    v_com, w = np.asarray(torso_state[6]), np.asarray(torso_state[7])
    contacts = pb.getContactPoints(bodyA=body, bodyB=sim.plane, physicsClientId=c)
    forces = [sum(p[9] for p in contacts if p[3] == link) for link in sim.foot_links]
    return {"q": np.array([s[0] for s in states]), "qd": np.array([s[1] for s in states]),
            "R_torso": T_torso[:3, :3], "w": w, "hip": hip,
            "hip_velocity": v_com + np.cross(w, hip - np.asarray(torso_state[0])), "foot_forces": np.array(forces)}


def _mujoco_truth(env) -> dict:
    """The observed quantities read from MuJoCo's data directly, at its state now."""
    sim, robot = env.sim, env.robot
    m, d = sim.model, sim.data
    # the kinematics of the state now; the contacts and their forces stay the last physics step's, as the
    # env reports them (mj_forward would solve them again at this state)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_comVel(m, d)
    k = robot.torso_link
    torso, hip_body = int(sim.bodies[k]), int(sim.bodies[k + 1])
    hip = 0.5 * (d.xpos[torso] + d.xpos[hip_body])  # the two hip joints' frames
    velocity = np.zeros(6)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, torso, velocity, 0)  # (w, v) at the torso's CoM
    w, v_com = velocity[:3], velocity[3:]
    forces, wrench = np.zeros(2), np.zeros(6)
    for i in range(d.ncon):
        bodies = {int(m.geom_bodyid[d.contact[i].geom1]), int(m.geom_bodyid[d.contact[i].geom2])}
        for foot, body in enumerate(sim.foot_bodies):
            if body in bodies and d.contact[i].efc_address >= 0:
                mujoco.mj_contactForce(m, d, i, wrench)
                forces[foot] += wrench[0]
    return {"q": d.qpos[sim._joint_qpos].copy(), "qd": d.qvel[sim._joint_dofs].copy(),
            "R_torso": d.xmat[torso].reshape(3, 3).copy(), "w": w, "hip": hip,
            "hip_velocity": v_com + np.cross(w, hip - d.xipos[torso]), "foot_forces": forces}


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("robot", ["spejbl", "planar7"])
def test_each_observation_entry_is_the_engines_own_value_by_name(robot, engine):
    """Every entry of the observation, read by its name in ``env.observation_layout``, equals the quantity
    its name says as the engine itself reports it (per-joint and per-link calls, not the env's one-pass
    read) after each of 30 steps of a walk: joints, torso orientation and angular velocity (world), the
    hip centre's height and velocity, the feet's normal forces / (m g), the gait phase and the reference at
    the next control step."""
    env = gym.make(ENV_IDS[robot], engine=engine, control="residual").unwrapped
    truth_of = _bullet_truth if engine == "pybullet" else _mujoco_truth
    layout, gait, dt = env.observation_layout, env.gait, env.dt
    weight = env.robot.total_mass * 9.81
    obs, info = env.reset(seed=3)
    rng = np.random.default_rng(0)
    checked_forces = 0
    for _ in range(30):
        obs, _, terminated, _, info = env.step(0.2 * rng.uniform(-1, 1, env.action_space.shape))
        assert not terminated
        truth = truth_of(env)
        entry = lambda name: layout.get(obs, name).astype(float)  # noqa: E731
        np.testing.assert_allclose(entry("joint_position"), truth["q"], atol=1e-6)
        np.testing.assert_allclose(entry("joint_velocity"), truth["qd"], rtol=1e-6, atol=1e-5)
        np.testing.assert_allclose(entry("torso_quaternion"), _quaternion_xyzw(truth["R_torso"]), atol=1e-6)
        np.testing.assert_allclose(entry("torso_angular_velocity"), truth["w"], rtol=1e-6, atol=1e-5)
        np.testing.assert_allclose(entry("hip_height"), truth["hip"][2:], atol=1e-6)
        np.testing.assert_allclose(entry("hip_velocity"), truth["hip_velocity"], rtol=1e-6, atol=1e-5)
        np.testing.assert_allclose(entry("foot_forces"), truth["foot_forces"] / weight, rtol=1e-5, atol=1e-6)
        checked_forces += int(truth["foot_forces"].sum() > 0.5 * weight)
        # the phase and the reference of the next control step (the reference's time is info["time"])
        t_next = info["time"] + dt
        phase = 2 * math.pi * ((t_next / gait.period) % 1.0)
        np.testing.assert_allclose(entry("phase"), [math.sin(phase), math.cos(phase)], atol=1e-6)
        q_ref, qd_ref, _ = gait.sample(np.array([t_next]))
        np.testing.assert_allclose(entry("reference_joint_position"), q_ref[0], atol=1e-6)
        np.testing.assert_allclose(entry("reference_joint_velocity"), qd_ref[0], rtol=1e-6, atol=1e-5)
    assert checked_forces >= 15  # the feet carried the robot: the force entries were compared loaded
    env.close()


@pytest.mark.parametrize("engine", ENGINES)
def test_the_reward_has_exactly_its_named_terms_each_weighted_by_its_keyword(engine):
    """``info["reward_terms"]`` holds exactly the task's seven terms, in order, and each term is its
    keyword's weight times its value: doubling one weight doubles that term alone (so no term can be
    dropped, renamed or merged while the total still sums)."""
    base = gym.make(ENV_IDS["spejbl"], engine=engine).unwrapped
    base.reset(seed=5)
    _, reward, _, _, info = base.step(np.zeros(base.action_space.shape))
    terms = info["reward_terms"]
    assert tuple(terms) == REWARD_TERMS
    assert reward == sum(terms.values())
    assert all(value != 0.0 for value in terms.values())  # every term counts in a walking step
    weights = base.config.reward.weights
    base.close()
    for key in REWARD_TERMS:
        name = key.split("_", 1)[1]
        env = gym.make(ENV_IDS["spejbl"], engine=engine, **{name: 2 * getattr(weights, name)}).unwrapped
        env.reset(seed=5)
        _, _, _, _, doubled = env.step(np.zeros(env.action_space.shape))
        env.close()
        for other, value in doubled["reward_terms"].items():
            assert value == pytest.approx(terms[other] * (2 if other == key else 1), rel=1e-12), (key, other)


def _margin_to_edges(point, polygon) -> float:
    """Signed distance [m] of ``point`` (x, y) to the edges of the convex ``polygon`` (k, 2),
    counter-clockwise: positive inside (the smallest distance to an edge's line)."""
    distances = []
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        edge = b - a
        inward = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)  # left of a counter-clockwise edge
        distances.append(float(inward @ (point - a)))
    return min(distances)


@pytest.mark.parametrize("engine", ENGINES)
def test_the_zmp_margin_term_is_the_signed_margin_over_the_sole_length(engine):
    """The ZMP-margin term is weight x (signed distance of the measured ZMP to the support polygon's
    edge) / sole length: positive with the ZMP inside, recomputed here from the polygon's vertices and
    the engine's sole corners; and -weight with no foot on the ground (the margin undefined)."""
    env = gym.make(ENV_IDS["spejbl"], engine=engine).unwrapped
    weight, foot_length = env.config.reward.weights.zmp_margin, env.robot.foot_length
    env.reset(seed=2)
    margins = []
    for _ in range(40):
        _, _, terminated, _, info = env.step(np.zeros(env.action_space.shape))
        assert not terminated
        k = info["support_polygon_size"]
        if k == 0:  # a bounce after the reset's landing (MuJoCo): no foot presses, checked below
            continue
        polygon = info["support_polygon"][:k]
        expected = _margin_to_edges(info["zmp"], polygon)
        assert info["zmp_margin"] == pytest.approx(expected, abs=1e-9)
        assert info["reward_terms"]["reward_zmp_margin"] == pytest.approx(weight * expected / foot_length, rel=1e-12)
        margins.append(expected)
        # the polygon is the hull of the loaded soles' corners as the engine places them
        down = [i for i in (0, 1) if info["foot_forces"][i] > 0]
        corners = np.concatenate([_sole_corners_xy(env, i) for i in down])
        assert all(min(np.linalg.norm(corners - v, axis=1)) < 1e-9 for v in polygon)  # each vertex a corner
        assert all(_margin_to_edges(c, polygon) > -1e-9 for c in corners)  # every corner inside or on it
    # the expert's ZMP stays inside (MuJoCo's contact points, midway in the penetration, can sit a few
    # hundredths of a millimetre beyond a tilted sole's edge as it lands): the term is positive
    assert len(margins) >= 35 and min(margins) > -1e-4 and np.mean(np.array(margins) > 0.005) > 0.8
    # in the air: no foot presses, the margin is undefined and the term is -weight
    q, qd = env.frame.q.copy(), np.zeros(env.robot.n_joints)
    root = env.sim.foot_pose(0)
    root[2, 3] += 0.3
    env.sim.reset(q, qd, root)
    env.frame = env.sim.read()
    _, _, _, _, info = env.step(np.zeros(env.action_space.shape))
    assert info["support_polygon_size"] == 0 and math.isnan(info["zmp_margin"])
    assert info["reward_terms"]["reward_zmp_margin"] == -weight
    env.close()


def _sole_corners_xy(env, foot: int) -> np.ndarray:
    """(4, 2) world (x, y) of a sole's corners, from the engine's pose of the foot's link."""
    T = env.sim.foot_pose(foot)
    if foot == 1:  # the left sole's corners are given in the swing-foot frame R_n
        T = T @ env.robot.swing_foot_frame
    return ((T[:3, :3] @ np.asarray(env.robot.sole_corners(), dtype=float).T).T + T[:3, 3])[:, :2]


@pytest.mark.parametrize("engine", ENGINES)
def test_the_zmp_margin_of_a_robot_held_still_on_one_foot_is_the_com_projections_distance_to_the_sole(engine):
    """A known margin: held still on one flat foot, the ZMP is the centre of mass's ground projection (the
    dynamics' oracle), and the margin the env reports is that point's distance to the sole rectangle's
    nearest edge (<= 1 mm), positive inside."""
    from tests.biped_envs.test_mujoco_env import _hold_still_on_one_foot

    env = gym.make(ENV_IDS["spejbl"], engine=engine, reference_state_init=False, reset_noise_scale=0.0).unwrapped
    env.reset(seed=0)
    if engine == "mujoco":
        com_in_world, _ = _hold_still_on_one_foot(env)
    else:
        com_in_world = _hold_still_in_bullet(env)
    _, polygon, margin = env.contact_zmp()
    sole = _sole_corners_xy(env, 0)
    centre = sole.mean(axis=0)
    order = np.argsort(np.arctan2(sole[:, 1] - centre[1], sole[:, 0] - centre[0]))  # counter-clockwise
    expected = _margin_to_edges(com_in_world[:2], sole[order])
    assert expected > 0.005  # well inside: the test would see a sign flip
    assert margin == pytest.approx(expected, abs=1e-3)
    env.close()


def _hold_still_in_bullet(env) -> np.ndarray:
    """Hold SPEJBL still on its right foot in PyBullet (stiff position motors on a single-support pose
    whose centre of mass lies well inside the sole); the world centre of mass [m]."""
    from reference.dynamics import inverse_dynamics, support_margin, zmp

    robot, gait, sim = env.robot, env.gait, env.sim
    t = np.linspace(0.05, gait.single_support_duration - 0.05, 60)
    q = gait.half_step(t)[0]
    _, wrench = inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q))
    k = int(np.argmax(support_margin(robot, zmp(robot, wrench))))
    sim.reset(q[k], np.zeros(robot.n_joints), gait.root_pose(np.array([t[k]]))[0])
    pb.setJointMotorControlArray(sim.body, sim.joints, pb.POSITION_CONTROL, targetPositions=list(q[k]),
                                 forces=[50.0] * robot.n_joints, physicsClientId=sim.client)
    for _ in range(1500):
        pb.stepSimulation(physicsClientId=sim.client)
    assert np.abs(sim.joint_state()[1]).max() < 1e-3 and sim.foot_forces()[1] == 0.0  # still, on one foot
    return sim.center_of_mass()


@pytest.mark.parametrize("engine", ENGINES)
def test_start_phases_vary_over_seeds_on_the_control_grid(engine):
    """With ``reference_state_init`` (the default) an episode starts at a phase drawn per seed on the
    control-step grid of the cycle: 20 seeds give many distinct phases spread over the cycle, a seed
    always the same one, and the first observation's phase entry is that start's next control step."""
    env = gym.make(ENV_IDS["spejbl"], engine=engine).unwrapped
    period, dt = env.gait.period, env.dt
    starts = []
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        t0 = info["time"]
        assert 0.0 <= t0 < period
        assert abs(t0 / dt - round(t0 / dt)) < 1e-9  # on the control grid
        phase = 2 * math.pi * (((t0 + dt) / period) % 1.0)
        np.testing.assert_allclose(env.observation_layout.get(obs, "phase"), [math.sin(phase), math.cos(phase)],
                                   atol=1e-6)
        starts.append(t0)
    assert len(set(starts)) >= 15  # ~116 grid points: 20 draws repeat few
    assert max(starts) - min(starts) > 0.5 * period
    assert env.reset(seed=7)[1]["time"] == starts[7]
    env.close()
