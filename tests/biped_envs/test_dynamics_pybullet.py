"""The Newton–Euler core of reference against PyBullet's own inverse dynamics and mass matrix."""
import numpy as np
import pytest

from biped_envs.bullet import connect, load_robot, pb, pybullet_inverse_dynamics
from reference.dynamics import inverse_dynamics, mass_matrix
from tests.conftest import random_configurations


@pytest.fixture
def fixed_robot(robot):
    cid = connect()
    body = load_robot(cid, robot, fixed_base=True)
    yield robot, cid, body
    pb.disconnect(physicsClientId=cid)


def test_torques_equal_pybullet_inverse_dynamics(fixed_robot):
    robot, cid, body = fixed_robot
    rng = np.random.default_rng(20)
    q = random_configurations(robot, 200, seed=20)
    qd = rng.uniform(-5, 5, q.shape)
    qdd = rng.uniform(-20, 20, q.shape)
    tau, _ = inverse_dynamics(robot, q, qd, qdd)
    ref = np.stack([pybullet_inverse_dynamics(cid, body, *s, robot.gravity_in_base) for s in zip(q, qd, qdd)])
    assert np.abs(tau - ref).max() <= 1e-6


def test_joint_block_of_D_equals_pybullet_mass_matrix(fixed_robot):
    robot, cid, body = fixed_robot
    q = random_configurations(robot, 50, seed=21)
    D = mass_matrix(robot, q)
    ref = np.stack([np.asarray(pb.calculateMassMatrix(body, list(map(float, qk)), physicsClientId=cid)) for qk in q])
    assert np.abs(D[:, 6:, 6:] - ref).max() <= 1e-8


def test_optimal_gait_torques_equal_pybullet_inverse_dynamics(spejbl_gait):
    """The torques of the optimal gait, recomputed by PyBullet from its q, qd, qdd (issue 4 acceptance)."""
    from reference.robots import get_robot

    robot = get_robot("spejbl")
    cid = connect()
    try:
        body = load_robot(cid, robot, fixed_base=True)
        t = np.linspace(0.0, spejbl_gait.single_support_duration, 100)
        q, qd, qdd = spejbl_gait.half_step(t)
        planned, _ = spejbl_gait.half_step_dynamics(t)
        ref = np.stack([pybullet_inverse_dynamics(cid, body, *s, robot.gravity_in_base) for s in zip(q, qd, qdd)])
        assert np.abs(planned - ref).max() <= 1e-6
    finally:
        pb.disconnect(physicsClientId=cid)
