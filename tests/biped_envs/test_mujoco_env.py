"""The envs on MuJoCo (``engine="mujoco"``): the same interface as on PyBullet, deterministic, its
randomisation reaching the model, its measured ZMP the dynamics' ZMP, and the experts walking."""
import warnings

import gymnasium as gym
import mujoco  # rendering through EGL: tests/conftest.py sets MUJOCO_GL before any import of mujoco
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs import ENV_IDS, make_expert
from tests.biped_envs.test_terrain import heights_read_back

IDS = ["biped_envs/SpejblWalk-v2", "biped_envs/DanyWalkerWalk-v2", "biped_envs/Planar7Walk-v2"]
CONTROLS = ["torque", "pd", "residual"]


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("control", CONTROLS)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id, control):
    from gymnasium.utils.env_checker import check_env as gym_check
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make(env_id, control=control, engine="mujoco")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check(env.unwrapped, skip_render_check=True)
        sb3_check(env.unwrapped, warn=True)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_the_same_spaces_and_info_keys_as_on_pybullet(env_id):
    envs = {engine: gym.make(env_id, engine=engine) for engine in ("pybullet", "mujoco")}
    (obs_b, info_b), (obs_m, info_m) = (env.reset(seed=2) for env in envs.values())
    assert envs["pybullet"].observation_space == envs["mujoco"].observation_space
    assert envs["pybullet"].action_space == envs["mujoco"].action_space
    assert info_b.keys() == info_m.keys()
    action = np.zeros(envs["mujoco"].action_space.shape, dtype=np.float32)
    (_, _, _, _, step_b), (_, _, _, _, step_m) = (env.step(action) for env in envs.values())
    assert step_b.keys() == step_m.keys() and step_b["reward_terms"].keys() == step_m["reward_terms"].keys()
    # the same start, read by both engines, gives the same observation — but for the feet's contact
    # forces: PyBullet has none before its first step, MuJoCo solves them at the start's state
    layout = envs["mujoco"].unwrapped.observation_layout
    same = np.ones(obs_m.size, dtype=bool)
    same[layout["foot_forces"]] = False
    assert np.abs(obs_b - obs_m)[same].max() < 1e-5
    for env in envs.values():
        env.close()


def _rollout(seed, steps=150, **kwargs):
    env = gym.make(IDS[0], engine="mujoco", **kwargs)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out, rewards = [obs], []
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(rng.uniform(-0.3, 0.3, env.action_space.shape).astype(np.float32))
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            obs, _ = env.reset()
    env.close()
    return np.array(out), np.array(rewards)


def test_seeded_rollouts_are_bit_identical():
    world = dict(mass_scale=(0.8, 1.2), friction_scale=(0.5, 1.0), com_offset=0.005, push_interval=(0.2, 0.5),
                 push_dv=(0.05, 0.1))
    a, b, c = _rollout(3, **world), _rollout(3, **world), _rollout(4, **world)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    assert not np.array_equal(a[0], c[0])


def test_bad_actions_are_refused_as_on_pybullet():
    envs = [gym.make(IDS[0], engine=engine) for engine in ("pybullet", "mujoco")]
    for bad in (np.full(12, np.nan), np.zeros(11), None, np.array(["a"] * 12)):
        messages = []
        for env in envs:
            env.reset(seed=0)
            with pytest.raises(ValueError, match="action") as error:
                env.step(bad)
            messages.append(str(error.value))
        assert messages[0] == messages[1]
    for env in envs:
        env.close()


def test_randomisation_reaches_the_mujoco_model():
    env = gym.make(IDS[0], engine="mujoco", mass_scale=(0.7, 1.3), friction_scale=(0.3, 0.6),
                   com_offset=0.01, motor_strength=(0.5, 0.8))
    _, info = env.reset(seed=5)
    sim, draw = env.unwrapped.sim, info["randomization"]
    robot = env.unwrapped.robot
    model = sim.model
    masses = np.array([link.mass for link in robot.links])
    assert np.allclose(model.body_mass[sim.bodies], masses * draw["mass_scale"], rtol=1e-12)
    assert np.allclose(model.body_ipos[sim.bodies], np.array([link.com for link in robot.links]) + draw["com_offset"])
    feet = np.isin(model.geom_bodyid, sim.foot_bodies)
    assert np.allclose(model.geom_friction[feet, 0], robot.friction_coefficient * draw["friction_scale"])
    assert np.allclose(sim.torque_limits, robot.torque_limits * draw["motor_strength"])
    assert sim.total_mass() == pytest.approx(float(masses @ draw["mass_scale"]))
    env.close()


def test_a_push_changes_the_momentum_by_its_impulse_in_free_fall():
    """With gravity off and the robot in the air, the total linear momentum changes by F x duration over a
    push (MuJoCo's applied forces last until changed: the backend clears them after the push)."""
    env = gym.make(IDS[0], engine="mujoco", control="torque", reset_noise_scale=0.0)
    env.reset(seed=0)
    sim = env.unwrapped.sim
    sim.model.opt.gravity[:] = 0.0
    q, T = sim.data.qpos.copy(), np.eye(4)
    T[:3, :3], T[2, 3] = env.unwrapped.robot.world_from_base, 1.0
    sim.reset(q[7:], np.zeros(12), T)

    def momentum():
        mujoco.mj_forward(sim.model, sim.data)
        return sim.model.body_mass[1:] @ np.array([_com_velocity(sim, b) for b in range(1, sim.model.nbody)])

    force, steps = np.array([3.0, -1.0, 0.5]), 40
    p0 = momentum()
    for k in range(2 * steps):
        sim.step(np.zeros(12), force if k < steps else None)
    impulse = force * steps * sim.timestep
    assert np.linalg.norm(momentum() - p0 - impulse) <= 0.02 * np.linalg.norm(impulse)
    env.close()


def _com_velocity(sim, body):
    """A body's centre-of-mass velocity [m/s] (MuJoCo's body object is its inertial frame)."""
    v = np.zeros(6)
    mujoco.mj_objectVelocity(sim.model, sim.data, mujoco.mjtObj.mjOBJ_BODY, body, v, 0)
    return v[3:]


def _hold_still_on_one_foot(env, shift=(0.0, 0.0), seconds=3.0, still=1e-3):
    """The robot placed on a single-support pose of its gait whose ZMP lies well inside the sole and whose
    swing foot is well clear of the ground (MuJoCo's stance sole sinks a little), ``shift`` [m] along the
    ground, resting on the highest ground under its sole, and held there by the env's own PD law at that
    instant (Kp = w^2 M about the held stance foot, its ankle compliant) plus the pose's static torques,
    for ``seconds`` of physics. Returns (the pose's ZMP in the world (3,), the sim's frame)."""
    from reference.dynamics import inverse_dynamics, support_margin, zmp
    from reference.kinematics import center_of_mass, swing_foot_pose

    robot, gait, sim = env.robot, env.gait, env.sim
    n = robot.n_joints
    t = np.linspace(0.05, gait.single_support_duration - 0.05, 60)
    q = gait.half_step(t)[0]
    _, wrench = inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q))
    zmps = zmp(robot, wrench)
    margins, clearance = support_margin(robot, zmps), swing_foot_pose(robot, q)[:, 0, 3]  # x0 is up
    k = int(np.argmax(np.where(margins > 0.5 * margins.max(), clearance, -np.inf)))
    assert clearance[k] > 0.005
    root = gait.root_pose(np.array([t[k]]))[0]
    root[:2, 3] += shift
    corners = root[:3, :3] @ np.asarray(robot.sole_corners()).T + root[:3, 3:4]
    xs, ys = np.linspace(corners[0].min(), corners[0].max(), 9), np.linspace(corners[1].min(), corners[1].max(), 9)
    root[2, 3] += max(sim.ground_height(x, y) for x in xs for y in ys)
    sim.reset(q[k], np.zeros(n), root)
    tau, _ = inverse_dynamics(robot, q[k], np.zeros(n), np.zeros(n))
    gains = env.controller.schedule.at(t[k])
    steps = 500
    for _ in range(int(round(seconds / (steps * sim.timestep)))):
        sim.step_pd(np.tile(gains @ np.r_[q[k], np.zeros(n)] + tau, (steps, 1)), gains)
    frame = sim.read()
    assert np.abs(frame.qd).max() < still  # [rad/s] still
    assert frame.foot_forces[1] == 0.0 and frame.foot_forces[0] > 0  # on one foot
    # the compliant stance ankle yields a little under the load: the pose settled in is the oracle's
    stance = sim.foot_pose(0)  # R0 of the stance foot
    com_in_world = stance[:3, :3] @ center_of_mass(robot, frame.q) + stance[:3, 3]
    return np.array([com_in_world[0], com_in_world[1], sim.ground_height(*com_in_world[:2])]), frame


def _contact_points(sim):
    """(normal forces (k,) [N], world points (k, 3)) of every ground contact, read from MuJoCo directly."""
    forces, points, wrench = [], [], np.zeros(6)
    for i in range(sim.data.ncon):
        mujoco.mj_contactForce(sim.model, sim.data, i, wrench)
        forces.append(wrench[0])
        points.append(sim.data.contact[i].pos.copy())
    return np.array(forces), np.array(points)


@pytest.mark.parametrize("robot", ["spejbl", "dany_walker", "planar7"])
def test_contact_zmp_equals_the_analytic_zmp_standing_still_on_one_foot(robot):
    """Held still on one foot, the ZMP measured from MuJoCo's contact forces equals the analytic ZMP of
    the still robot to <= 1 mm (planar7: along the walk; its rig carries the lateral moment)."""
    env = gym.make(ENV_IDS[robot], engine="mujoco", reference_state_init=False, reset_noise_scale=0.0).unwrapped
    env.reset(seed=0)
    zmp_in_world, _ = _hold_still_on_one_foot(env)
    cop, polygon, margin = env.contact_zmp()
    axes = slice(0, 1) if env.robot.planar else slice(0, 2)
    assert np.linalg.norm(cop[axes] - zmp_in_world[axes]) <= 1e-3
    assert margin > 0 and len(polygon) == 4
    env.close()


@pytest.mark.parametrize("pitch, roll", [(0.2, 0.0), (-0.15, 0.1)])
def test_on_a_mujoco_slope_the_weight_is_turned_and_the_contact_zmp_inside(pitch, roll):
    """Gravity in the ground frame is R^T g; standing still, the ground carries M g cos(pitch) cos(roll),
    and the contact ZMP is the force-weighted mean of the contact points, inside the sole."""
    from biped_envs.terrain import slope_rotation

    env = gym.make(ENV_IDS["spejbl"], engine="mujoco", slope_pitch=pitch, slope_roll=roll,
                   reference_state_init=False, reset_noise_scale=0.0).unwrapped
    sim = env.sim
    assert np.allclose(sim.model.opt.gravity, slope_rotation(pitch, roll).T @ np.array([0.0, 0.0, -9.81]))
    env.reset(seed=0)
    _hold_still_on_one_foot(env)
    forces, points = _contact_points(sim)
    cop, polygon, margin = env.contact_zmp()
    assert np.allclose(cop, (forces[:, None] * points[:, :2]).sum(axis=0) / forces.sum(), atol=1e-12)
    assert margin > 0 and len(polygon) == 4
    assert forces.sum() == pytest.approx(sim.total_mass() * 9.81 * np.cos(pitch) * np.cos(roll), rel=2e-3)
    env.close()


def test_a_mujoco_heightfield_is_where_its_heights_say_and_its_contact_zmp_the_weighted_points():
    env = gym.make(ENV_IDS["spejbl"], engine="mujoco", roughness=0.01, roughness_cell=0.05,
                   reference_state_init=False, reset_noise_scale=0.0).unwrapped
    sim = env.sim
    env.reset(seed=4)
    heights, _ = heights_read_back(env)
    assert heights.std() > 0.002
    # standing on the field's flat patch (a heightfield geom, not the plane): its triangulated cells give
    # MuJoCo many contact points, which let the held sole creep (up to 6 mrad/s measured); on a rough
    # patch the env's compliant stance ankle lets the foot settle onto the slope of its cells (up to
    # 0.2 rad at 1 cm / 5 cm) and the pose planned for a flat ground tips over
    env.reset(seed=2)
    _hold_still_on_one_foot(env, seconds=4.0, still=1e-2)
    forces, points = _contact_points(sim)
    cop, polygon, margin = env.contact_zmp()
    assert np.allclose(cop, (forces[:, None] * points[:, :2]).sum(axis=0) / forces.sum(), atol=1e-12)
    assert margin > 0 and len(polygon) == 4
    obs = env.step(np.zeros(12, dtype=np.float32))[0]
    hip = env.frame.hip
    assert env.observation_layout.get(obs, "hip_height")[0] == pytest.approx(
        hip[2] - sim.ground_height(hip[0], hip[1]), abs=1e-6)
    env.close()


@pytest.mark.parametrize("robot", ["spejbl", "dany_walker"])
def test_the_optimal_gait_experts_walk_20_half_steps(robot):
    """Registered defaults (reset noise, a random phase), seed 0: no fall in 20 half steps, the speed
    within 10 % of the reference's, the measured CoP inside the support polygon on >= 95 % of the steps."""
    env = gym.make(ENV_IDS[robot], engine="mujoco")
    u = env.unwrapped
    expert = make_expert(env)
    obs, _ = env.reset(seed=0)
    x0, steps, inside = u.frame.hip[0], int(round(20 * u.gait.half_period / u.dt)), []
    for _ in range(steps):
        obs, _, terminated, _, info = env.step(expert.predict(obs, deterministic=True)[0])
        assert not terminated
        inside.append(not info["zmp_margin"] < 0)  # NaN (no foot down) is no violation
    speed = (u.frame.hip[0] - x0) / (steps * u.dt)
    assert abs(speed / u.gait.speed - 1) <= 0.10
    assert np.mean(inside) >= 0.95
    env.close()


def test_rgb_array_renders_headless():
    env = gym.make(IDS[0], engine="mujoco", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(20):
        env.step(np.zeros(12, dtype=np.float32))
    image = env.render()
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert image.std() > 5 and not np.array_equal(first, image)  # a scene, and it moved
    env.close()


def test_human_rendering_and_unknown_engines_are_refused():
    with pytest.raises(ValueError, match="engine"):
        gym.make(IDS[0], engine="bullet")
    with pytest.raises(ValueError, match="rgb_array"):
        gym.make(IDS[0], engine="mujoco", render_mode="human")
