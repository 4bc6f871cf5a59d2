"""The reference's lead (``observe_reference_lead``): how far the reference hip has gone on beyond the robot's.

Checked: the tabulated reference hip centre equals the placed forward kinematics of the gait over several
cycles (and along a speed ladder) to the table's interpolation error; the observation's entry is the env's
``reference_lead()``, 0 at a reset, and it measures a push — a backward push leaves the robot behind (a
positive lead of about dv x the time since), a forward one ahead; without the keyword the observation is
unchanged; the checkers pass.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import biped_envs  # noqa: F401
from biped_envs import make_expert
from reference.kinematics import forward_kinematics
from reference.pose_tasks import hip_centre_pose

PLANAR7 = "biped_envs/Planar7Walk-v2"
SPEJBL = "biped_envs/SpejblWalk-v2"


def _hip_by_kinematics(gait, times):
    q = gait.sample(times)[0]
    frames = gait.root_pose(times, q)[:, None] @ forward_kinematics(gait.robot, q)
    return hip_centre_pose(gait.robot, frames)[0]


@pytest.mark.parametrize("env_id, kwargs", [(PLANAR7, {}), (SPEJBL, {}), (SPEJBL, {"planner": "library"})])
def test_the_tabulated_reference_hip_is_the_placed_kinematics(env_id, kwargs):
    env = gym.make(env_id, **kwargs).unwrapped
    env.reset(seed=0)  # a ladder's schedule is drawn at the reset
    gait = env.gait
    times = np.sort(np.random.default_rng(1).uniform(0.0, 5 * gait.period if gait.periodic else 3.0, 300))
    hip = env.torso_reference.hip_position(times)
    # linear between rows dt = 1 ms apart: |error| <= dt^2 / 8 |x_ddot| (a few m/s^2: ~1e-6 m)
    np.testing.assert_allclose(hip, _hip_by_kinematics(gait, times), rtol=0, atol=5e-6)
    assert hip[-1, 0] - hip[0, 0] > 0.5 * gait.speed * (times[-1] - times[0])  # it walks on, cycle after cycle
    env.close()


def _leads(env, seed, dv, direction, seconds=0.6):
    """The observed leads [m] at each control step of the expert's walk, pushed 1.2 s after the reset
    for 0.1 s, until ``seconds`` after the push's start; and the index of the push's first step."""
    u = env.unwrapped
    obs, _ = env.reset(seed=seed, options={"push": {"time": 1.2, "dv": dv, "direction": direction,
                                                    "duration": 0.1}})
    assert u.observation_layout.get(obs, "reference_lead")[0] == 0.0
    expert, leads, hip_start = make_expert(env), [], u.frame.hip[0]
    for _ in range(int(round((1.2 + seconds) / u.dt))):
        obs, _, terminated, _, info = env.step(expert.predict(obs)[0])
        assert not terminated
        leads.append(float(u.observation_layout.get(obs, "reference_lead")[0]))
        assert leads[-1] == pytest.approx(u.reference_lead(), abs=1e-6)  # float32 of the env's
    # against the placed kinematics and the measured hip: the reference's x run minus the hip's
    t0 = u.t - len(leads) * u.dt
    reference_run = np.diff(_hip_by_kinematics(u.gait, np.array([t0, u.t]))[:, 0])[0]
    assert leads[-1] == pytest.approx(reference_run - (info["hip_centre"][0] - hip_start), abs=2e-5)
    return np.array(leads), int(round(1.2 / u.dt))


def test_the_lead_is_zero_at_a_reset_and_measures_a_push():
    env = gym.make(SPEJBL, observe_reference_lead=True, max_episode_steps=10 ** 6)
    layout = env.unwrapped.observation_layout
    assert list(layout.slices)[-1] == "reference_lead" and layout.size == env.observation_space.shape[0]
    nominal, k = _leads(env, seed=0, dv=0.0, direction="forward")
    assert np.abs(nominal).max() < 0.005  # the expert keeps up with its reference
    behind, _ = _leads(env, seed=0, dv=0.3, direction="backward")
    ahead, _ = _leads(env, seed=0, dv=0.3, direction="forward")
    np.testing.assert_array_equal(behind[:k], nominal[:k])  # the same walk before the push
    # 0.3 m/s for 0.1 s moves the hip by centimetres before the stance leg's PD brings it back
    assert behind[k:].max() > nominal[k:].max() + 0.02
    assert ahead[k:].min() < nominal[k:].min() - 0.01
    env.close()


def test_the_observation_without_the_keyword_is_unchanged_and_the_checkers_pass():
    plain, lead = gym.make(PLANAR7), gym.make(PLANAR7, observe_reference_lead=True, timing_scale=0.5)
    a, _ = plain.reset(seed=4)
    b, _ = lead.reset(seed=4)
    assert lead.observation_space.shape == (plain.observation_space.shape[0] + 1,)
    np.testing.assert_array_equal(a, b[:-1])
    check_env(lead.unwrapped, skip_render_check=True)
    from stable_baselines3.common.env_checker import check_env as sb3_check

    sb3_check(lead.unwrapped)
    with pytest.raises(ValueError, match="observe_reference_lead"):
        gym.make(PLANAR7, observe_reference_lead="yes")
    plain.close()
    lead.close()


def _hip_over_feet_by_kinematics(gait, times):
    """Hip centre minus the soles' centres' midpoint from the placed kinematics, world [m]."""
    robot = gait.robot
    q = gait.sample(times)[0]
    frames = gait.root_pose(times, q)[:, None] @ forward_kinematics(robot, q)
    centre = np.append(np.asarray(robot.sole_corners(), dtype=float).mean(axis=0), 1.0)  # in the tip frame
    right = (frames[:, 0] @ centre)[:, :3]
    left = (frames[:, -1] @ np.asarray(robot.swing_foot_frame, dtype=float) @ centre)[:, :3]
    return hip_centre_pose(robot, frames)[0] - 0.5 * (right + left)


@pytest.mark.parametrize("env_id, kwargs", [(PLANAR7, {}), (SPEJBL, {}), (SPEJBL, {"planner": "library"})])
def test_the_tabulated_hip_over_feet_is_the_placed_kinematics(env_id, kwargs):
    env = gym.make(env_id, **kwargs).unwrapped
    env.reset(seed=0)
    gait = env.gait
    times = np.sort(np.random.default_rng(2).uniform(0.0, 5 * gait.period if gait.periodic else 3.0, 300))
    table = env.torso_reference.hip_over_feet(times)
    np.testing.assert_allclose(table, _hip_over_feet_by_kinematics(gait, times), rtol=0, atol=5e-6)
    # over the feet the hip swings within a step, it does not run away with the walk
    assert np.ptp(table[:, 0]) < 1.5 * gait.step_length
    env.close()


def _walk_leads(frame, dv, seconds):
    """The env's lead [m] at each control step of planar7's expert, pushed backward 1.2 s after the reset
    for 0.1 s by dv [m/s]; checks the observation's entry and the robot's side against the link poses."""
    from biped_envs.simulation import body_points

    env = gym.make(PLANAR7, observe_reference_lead=True, reference_lead_frame=frame, max_episode_steps=10 ** 6)
    u = env.unwrapped
    obs, _ = env.reset(seed=0, options={"push": {"time": 1.2, "dv": dv, "direction": "backward", "duration": 0.1}})
    expert, leads = make_expert(env), []
    corners = body_points(u.robot).sole_corners  # in the feet links' frames
    for k in range(int(round(seconds / u.dt))):
        obs, _, terminated, _, _ = env.step(expert.predict(obs)[0])
        assert not terminated
        leads.append(u.reference_lead())
        assert u.observation_layout.get(obs, "reference_lead")[0] == pytest.approx(leads[-1], abs=1e-6)
        if frame == "feet" and k == 150:  # the robot's side, from the simulation's link poses
            feet_x = np.mean([(u.sim.link_pose(link)[:3, :3] @ c.T)[0] + u.sim.link_pose(link)[0, 3]
                              for link, c in zip(u.sim.foot_links, corners)])
            reference = u.torso_reference.hip_over_feet(np.array([u.t]))[0, 0]
            assert leads[-1] == pytest.approx(reference - (u.frame.hip[0] - feet_x), abs=1e-9)
    env.close()
    return np.array(leads), int(round(1.2 / u.dt))


def test_the_lead_over_the_feet_measures_a_push_and_forgets_the_footprints():
    nominal, k = _walk_leads("feet", 0.0, 3.6)
    pushed, _ = _walk_leads("feet", 0.1, 3.6)
    world, _ = _walk_leads("world", 0.1, 3.6)
    window, later = slice(k, k + 60), slice(k + 180, None)  # the push's 0.6 s; 1.8 s on
    assert np.abs(nominal[k:]).max() < 0.004  # the expert keeps its pose over its feet
    assert pushed[window].max() > nominal[window].max() + 0.008  # the push puts the hip behind
    # once the robot has its pose back the lead over the feet is gone; counted in the world it stays,
    # the offset of the footprints the robot stepped after the push (waiting cannot remove it)
    assert np.abs(pushed[later]).max() < 0.004
    assert world[later].min() > 0.008
    with pytest.raises(ValueError, match="reference_lead_frame"):
        gym.make(PLANAR7, reference_lead_frame="hips")
