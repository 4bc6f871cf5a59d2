"""Free-floating PD gains when the robot is in the air (``airborne_gains``)."""
import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs.bullet import pb
from biped_envs.control import AIRBORNE
from biped_envs.registry import ENV_IDS, LEGACY_ENV_IDS


def _law(robot="planar7", planner="optimal", **kwargs):
    env = gym.make(ENV_IDS[robot], planner=planner, **kwargs)
    law = env.unwrapped.controller
    env.close()
    return law


def test_the_gains_are_the_planned_ones_on_the_ground_and_the_free_floating_ones_in_the_air():
    law = _law()
    s = law.schedule
    for row in (3, s.rows_per_half_step + 3):
        np.testing.assert_array_equal(law.gains([row], (0.0, 0.9)), s.table[row])
        np.testing.assert_array_equal(law.gains([row], (0.6 * AIRBORNE, 0.6 * AIRBORNE)), s.table[row])
        np.testing.assert_array_equal(law.gains([row], (0.4 * AIRBORNE, 0.4 * AIRBORNE)), s.free[row])
        np.testing.assert_array_equal(law.gains([row], (np.nan, 0.0)), s.free[row])
    with pytest.raises(ValueError, match="foot_loads"):
        law.gains([3])
    stance = _law(airborne_gains="stance")
    np.testing.assert_array_equal(stance.gains([3], (0.0, 0.0)), stance.schedule.table[3])


@pytest.mark.parametrize("robot", ["planar7", "spejbl"])
def test_the_free_floating_joint_inertia_is_the_held_one_less_what_the_base_carries(robot):
    """Kp_free / w^2 is the Schur complement of the floating base: the held inertia minus a positive
    semi-definite part (checked away from the compliant stance ankle), by a large margin."""
    s = _law(robot).schedule
    ankle = s.robot.ankle_joints(0)
    keep = [j for j in range(s.robot.n_joints) if j not in ankle]
    for row in (0, s.rows_per_half_step // 2):
        held, free = s.table[row][np.ix_(keep, keep)], s.free[row][np.ix_(keep, keep)]
        gap = np.linalg.eigvalsh(0.5 * (held - free + (held - free).T))
        assert gap.min() > -1e-9 * np.abs(held).max()
        assert gap.max() > 0.5 * np.linalg.eigvalsh(0.5 * (held + held.T)).max()


def _rms_error_in_the_air(robot, airborne_gains, steps=30):
    """The robot lifted 0.5 m with gravity off, its joints 0.02 rad off the reference, run by the env's PD
    (no feed-forward, zero action): the rms joint error [rad] after each control step."""
    env = gym.make(ENV_IDS[robot], airborne_gains=airborne_gains, feedforward=False, reference_state_init=False,
                   reset_noise_scale=0.0)
    u = env.unwrapped
    sim = u.sim
    env.reset(seed=0)
    q, _ = sim.joint_state()
    root = sim.link_pose(sim.foot_links[0]).copy()
    root[2, 3] += 0.5
    sim.reset(np.asarray(q) + np.random.default_rng(0).uniform(-0.02, 0.02, len(q)), np.zeros(len(q)), root,
              np.zeros(6))
    pb.setGravity(0, 0, 0, physicsClientId=sim.client)
    u.frame = sim.read()
    errors = []
    for _ in range(steps):
        _, _, _, _, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        errors.append(info["q_error"])
    env.close()
    return np.array(errors)


def test_in_the_air_the_stance_foots_gains_diverge_and_the_free_floating_ones_hold():
    """The mechanism of planar7's falls at the 1 ms physics step: gains sized for moving the robot about
    a held foot, on a robot that holds nothing, drive the light links unstable (measured: 0.03 -> 0.9 rad
    rms in 0.3 s); the free-floating gains keep the error at its start (~0.03)."""
    stance = _rms_error_in_the_air("planar7", "stance")
    free = _rms_error_in_the_air("planar7", "free")
    assert stance[-1] > 10 * stance[0]
    assert free.max() < 2 * free[0] + 0.01


def test_v1_and_the_pd_and_torque_modes_keep_the_stance_foots_gains_in_the_air():
    env = gym.make(LEGACY_ENV_IDS["v1"]["planar7"])
    assert env.unwrapped.controller.free_when_airborne is False
    env.close()
    assert _law().free_when_airborne is True  # residual control
    assert _law(control="pd").free_when_airborne is False
    assert _law(control="torque").free_when_airborne is False
    assert _law(control="pd", airborne_gains="free").free_when_airborne is True
    with pytest.raises(ValueError, match="airborne_gains"):
        _law(airborne_gains="floating")
