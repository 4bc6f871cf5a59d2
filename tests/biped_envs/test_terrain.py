"""Slopes and rough ground: gravity turned exactly, the heightfield where it says, and the contact ZMP,
support polygon and heights still right on them."""
import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs.bullet import pb
from biped_envs.registry import ENV_IDS
from biped_envs.terrain import slope_rotation
from reference.dynamics import inverse_dynamics, support_margin, zmp

SPEJBL = ENV_IDS["spejbl"]


def _stand_still_on_one_foot(env, shift=(0.0, 0.0), seconds=1.5, still=1e-3):
    """The robot placed on a single-support pose of its gait (CoM well inside the sole), ``shift`` [m]
    along the ground, its joints locked by stiff position motors, ``seconds`` of physics; then its joints
    and base move slower than ``still`` [rad/s, m/s]."""
    robot, gait, sim = env.robot, env.gait, env.sim
    t = np.linspace(0.05, gait.single_support_duration - 0.05, 60)
    q = gait.half_step(t)[0]
    _, wrench = inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q))
    k = int(np.argmax(support_margin(robot, zmp(robot, wrench))))
    root = gait.root_pose(np.array([t[k]]))[0]
    root[:2, 3] += shift
    # on a rough ground the sole rests on the highest point under it
    corners = root[:3, :3] @ np.asarray(robot.sole_corners()).T + root[:3, 3:4]
    xs, ys = np.linspace(corners[0].min(), corners[0].max(), 9), np.linspace(corners[1].min(), corners[1].max(), 9)
    root[2, 3] += max(sim.ground_height(x, y) for x in xs for y in ys)
    sim.reset(q[k], np.zeros(robot.n_joints), root)
    c = sim.client
    pb.setJointMotorControlArray(sim.body, sim.joints, pb.POSITION_CONTROL, targetPositions=list(q[k]),
                                 forces=[50.0] * robot.n_joints, physicsClientId=c)
    for _ in range(int(seconds / sim.timestep)):
        pb.stepSimulation(physicsClientId=c)
    _, qd = sim.joint_state()
    v, _ = sim.link_velocity(-1)
    assert np.abs(qd).max() < still and np.linalg.norm(v) < still  # still


def _check_contact_zmp(env):
    sim = env.sim
    points = pb.getContactPoints(bodyA=sim.body, bodyB=sim.plane, physicsClientId=sim.client)
    forces = np.array([p[9] for p in points])
    where = np.array([p[6] for p in points])
    assert sim.foot_forces()[1] == 0.0 and forces.sum() > 0
    cop, polygon, margin = env.contact_zmp()
    assert np.allclose(cop, (forces[:, None] * where[:, :2]).sum(axis=0) / forces.sum(), atol=1e-12)
    assert margin > 0 and len(polygon) == 4
    return forces.sum()


@pytest.mark.parametrize("pitch, roll", [(0.2, 0.0), (-0.15, 0.1)])
def test_on_a_slope_the_robot_stands_with_the_weight_turned_and_the_contact_zmp_inside(pitch, roll):
    """Gravity in the ground frame is R^T g; standing still, the ground carries the weight's normal
    part M g cos(pitch) cos(roll), the contact ZMP is the force-weighted mean of the contact points and
    inside the sole, and the torso's observed orientation is turned by the slope."""
    env = gym.make(SPEJBL, slope_pitch=pitch, slope_roll=roll, reference_state_init=False,
                   reset_noise_scale=0.0).unwrapped
    sim = env.sim
    g = pb.getPhysicsEngineParameters(physicsClientId=sim.client)
    R = slope_rotation(pitch, roll)
    expected = R.T @ np.array([0.0, 0.0, -9.81])
    assert np.allclose([g["gravityAccelerationX"], g["gravityAccelerationY"], g["gravityAccelerationZ"]], expected)
    assert expected[0] == pytest.approx(-9.81 * np.sin(pitch))  # uphill: gravity pulls backwards
    env.reset(seed=0)
    _stand_still_on_one_foot(env)
    normal = _check_contact_zmp(env)
    assert normal == pytest.approx(sim.total_mass() * 9.81 * np.cos(pitch) * np.cos(roll), rel=2e-3)
    # the observation's torso orientation is relative to gravity: the ground-frame one turned by R
    frame = sim.read()
    x, y, z, w = frame.torso_quaternion
    ground = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                       [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                       [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    x, y, z, w = env.terrain.quaternion_to_gravity_frame(frame.torso_quaternion)
    seen = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    assert np.allclose(seen, R @ ground, atol=1e-12)
    obs = env.step(np.zeros(12, dtype=np.float32))[0]
    expected = np.array(env.terrain.quaternion_to_gravity_frame(env.frame.torso_quaternion))
    expected = expected if expected[3] >= 0 else -expected
    assert np.allclose(env.observation_layout.get(obs, "torso_quaternion"), expected, atol=1e-6)
    env.close()


def heights_read_back(env, seed: int = 99):
    """Set a rough env's ground to the terrain's heights of ``seed`` and check the simulation's ground
    height at 30 random grid points equals them to 1e-6 m; returns (heights, their grid)."""
    terrain, sim = env.terrain, env.sim
    heights = terrain.heights(np.random.default_rng(seed))  # any heights: set them, read them back
    sim.set_ground_heights(heights)
    grid = heights.reshape(terrain.columns, terrain.rows)
    cell = terrain.config.roughness_cell
    rng = np.random.default_rng(0)
    for i, j in zip(rng.integers(0, terrain.rows, 30), rng.integers(0, terrain.columns, 30)):
        x, y = terrain.origin + cell * np.array([i, j])
        assert sim.ground_height(x, y) == pytest.approx(grid[j, i], abs=1e-6)
    return heights, grid


def test_a_rough_ground_is_where_its_heights_say_and_seeded():
    env = gym.make(SPEJBL, roughness=0.02, roughness_cell=0.05).unwrapped
    terrain, sim = env.terrain, env.sim
    env.reset(seed=4)
    heights, grid = heights_read_back(env)
    cell = terrain.config.roughness_cell
    assert np.abs(heights).max() <= 0.01 and heights.std() > 0.004
    assert np.all(grid[:, terrain.origin[0] + cell * np.arange(terrain.rows) <= terrain.flat_length] == 0.0)
    # seeded per episode: the same seed draws the same ground
    a = env.reset(seed=7)[0]
    first = [sim.ground_height(3.0 + 0.013 * k, 0.01 * k) for k in range(20)]
    b = env.reset(seed=7)[0]
    assert np.array_equal(a, b) and first == [sim.ground_height(3.0 + 0.013 * k, 0.01 * k) for k in range(20)]
    env.reset(seed=8)
    assert first != [sim.ground_height(3.0 + 0.013 * k, 0.01 * k) for k in range(20)]
    env.close()


def test_on_rough_ground_the_contact_zmp_is_the_weighted_contact_points_inside_the_sole():
    env = gym.make(SPEJBL, roughness=0.01, reference_state_init=False, reset_noise_scale=0.0).unwrapped
    env.reset(seed=2)
    # on the heightfield's cells the sole still rocks slowly after 4 s: under 1 mm/s on the Intel machine
    # of the first measurement, 3-7 mm/s on an AMD EPYC (the last bits of its arithmetic; measured)
    _stand_still_on_one_foot(env, shift=(2.5, 0.0), seconds=4.0, still=1e-2)
    _check_contact_zmp(env)
    # the observed hip height is the hip's above the ground under it
    obs = env.step(np.zeros(12, dtype=np.float32))[0]
    hip = env.frame.hip
    assert env.observation_layout.get(obs, "hip_height")[0] == pytest.approx(
        hip[2] - env.sim.ground_height(hip[0], hip[1]), abs=1e-6)
    env.close()


def test_a_roll_is_refused_for_the_planar_robot():
    with pytest.raises(ValueError, match="slope_roll"):
        gym.make(ENV_IDS["planar7"], slope_roll=0.1)
