"""The batched MuJoCo physics (biped_envs.mujoco_batch): robot i of a batch steps and reads as the single
env's MujocoSim does from the same state and the same PD law, with its own masses, centres of mass,
friction and torque limits, and the others unchanged by them."""
import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs import ENV_IDS
from biped_envs.mujoco_batch import MujocoBatch

FRAME_FIELDS = ("q", "qd", "torso_quaternion", "torso_angular_velocity", "hip", "hip_velocity", "torso_up",
                "base_velocity", "foot_forces", "cop", "ground_contact")


class _Recorder:
    """Wraps a MujocoSim: records every reset's placement and every step_pd's arguments."""

    def __init__(self, sim):
        self.sim, self.resets, self.steps = sim, [], []
        reset, step_pd = sim.reset, sim.step_pd

        def recording_reset(q, qd, root_pose, root_velocity=None):
            self.resets.append((np.array(q), np.array(qd), np.array(root_pose),
                                np.zeros(6) if root_velocity is None else np.array(root_velocity)))
            return reset(q, qd, root_pose, root_velocity)

        def recording_step_pd(bias, gains, external=None):
            self.steps.append((np.array(bias), np.array(gains), None if external is None else np.array(external)))
            return step_pd(bias, gains, external)

        sim.reset, sim.step_pd = recording_reset, recording_step_pd


def _single_frame(sim) -> dict:
    f = sim.read()
    return {"q": f.q, "qd": f.qd, "torso_quaternion": np.array(f.torso_quaternion),
            "torso_angular_velocity": np.array(f.torso_angular_velocity), "hip": np.array(f.hip),
            "hip_velocity": np.array(f.hip_velocity), "torso_up": np.array(f.torso_up),
            "base_velocity": np.array(f.base_velocity), "foot_forces": np.array(f.foot_forces),
            "cop": np.full(2, np.nan) if f.cop is None else f.cop, "ground_contact": f.ground_contact,
            "sole_corners_xy": np.array([f.sole_corners_xy(0), f.sole_corners_xy(1)])}


def _episodes(robot, seeds, steps, world=None, kwargs=None):
    """Single MuJoCo env episodes (zero action) of ``seeds``: per seed its reset placement, the per-step
    step_pd arguments and the frame read after each step. ``world(sim, seed)`` changes the sim's dynamics
    after each reset."""
    env = gym.make(ENV_IDS[robot], engine="mujoco", **(kwargs or {})).unwrapped
    recorder = _Recorder(env.sim)
    out = []
    for seed in seeds:
        recorder.resets.clear()
        recorder.steps.clear()
        env.reset(seed=seed)
        if world is not None:
            world(env.sim, seed)
        frames = []
        for _ in range(steps):
            env.step(np.zeros(env.action_space.shape))
            frames.append(_single_frame(env.sim))
        out.append((recorder.resets[-1], list(recorder.steps), frames))
    timestep = env.sim.timestep
    env.close()
    return out, timestep


EXACT = ("q", "qd", "torso_quaternion", "foot_forces", "cop", "ground_contact")
"""Read as the single simulation reads them, bit for bit (the others are computed in another order)."""


def _compare(frame, single, i, atol):
    for name in FRAME_FIELDS + ("sole_corners_xy",):
        got, want = getattr(frame, name)[i], single[name]
        if name in EXACT:
            assert np.array_equal(got, want, equal_nan=True), f"robot {i}: {name} {got} != {want}"
        else:
            np.testing.assert_allclose(got, want, rtol=0, atol=atol, err_msg=f"robot {i}: {name}")


@pytest.mark.parametrize("robot", ["spejbl", "planar7", "dany_walker"])
def test_robot_i_of_a_batch_steps_as_the_single_mujoco_sim(robot):
    """From each seed's reset placement and with that seed's PD law (bias, gains, per substep), robot i of
    a batch of 5 steps and reads as the single env's simulation over 20 control steps: its state, torso
    orientation, the feet's forces and the contact ZMP bit for bit (MuJoCo's batch runs each simulation
    as a lone MjData), the velocities and corners computed in another order to <= 1e-12."""
    seeds = list(range(5))
    episodes, timestep = _episodes(robot, seeds, 20)
    env_robot = gym.make(ENV_IDS[robot], engine="mujoco").unwrapped.robot
    batch = MujocoBatch(env_robot, len(seeds), timestep, threads=2)
    placements = [e[0] for e in episodes]
    batch.reset(np.arange(len(seeds)), *(np.stack([p[k] for p in placements]) for k in range(4)))
    for step in range(20):
        bias = np.stack([e[1][step][0] for e in episodes])
        gains = [e[1][step][1] for e in episodes]
        if all(g.ndim == 2 for g in gains):
            gains = np.stack(gains)
        else:  # a step across a stance change: one matrix per substep
            gains = np.stack([g if g.ndim == 3 else np.broadcast_to(g, (bias.shape[1],) + g.shape) for g in gains])
        batch.step_pd(bias, gains)
        frame = batch.read()
        for i in range(len(seeds)):
            _compare(frame, episodes[i][2][step], i, 1e-12)
    batch.close()


def test_a_robots_own_dynamics_are_its_own_and_the_others_unchanged():
    """Robot 1 heavier, robot 2 with moved centres of mass, robot 3 on slippery soles, robot 4 weaker: each
    steps as a single simulation with the same change (its state bit for bit), and robot 0 as the nominal
    one, bit for bit as in a batch with no change at all."""
    links, n = 13, 12
    rng = np.random.default_rng(0)
    mass, offsets = rng.uniform(0.8, 1.2, links), rng.uniform(-0.005, 0.005, (links, 3))
    friction, strength = 0.6, rng.uniform(0.05, 0.1, n)  # weak enough that the walk's torques clip

    def world(sim, seed):  # each episode's one change (the single sim keeps the last episode's otherwise)
        sim.set_mass_scales(np.ones(links))
        sim.set_com_offsets(np.zeros((links, 3)))
        sim.set_friction_scale(1.0)
        sim.set_torque_limit_scales(np.ones(n))
        if seed == 1:
            sim.set_mass_scales(mass)
        elif seed == 2:
            sim.set_com_offsets(offsets)
        elif seed == 3:
            sim.set_friction_scale(friction)
        elif seed == 4:
            sim.set_torque_limit_scales(strength)

    episodes, timestep = _episodes("spejbl", range(5), 3, world)
    robot = gym.make(ENV_IDS["spejbl"], engine="mujoco").unwrapped.robot
    batches = [MujocoBatch(robot, 5, timestep, threads=2) for _ in range(2)]
    changed, nominal = batches
    changed.set_mass_scales([1], mass[None])
    changed.set_com_offsets([2], offsets[None])
    changed.set_friction_scales([3], [friction])
    changed.set_torque_limit_scales([4], strength[None])
    assert changed.total_masses()[1] == pytest.approx(float(np.dot(mass, nominal.template.model.body_mass[1:14])))
    assert np.array_equal(changed.total_masses()[[0, 2, 3, 4]], nominal.total_masses()[[0, 2, 3, 4]])
    for batch in batches:
        batch.reset(np.arange(5), *(np.stack([e[0][k] for e in episodes]) for k in range(4)))
    for step in range(3):
        bias = np.stack([e[1][step][0] for e in episodes])
        gains = np.stack([e[1][step][1] for e in episodes])
        for batch in batches:
            batch.step_pd(bias, gains)
        frame, reference = changed.read(), nominal.read()
        for i in range(5):
            _compare(frame, episodes[i][2][step], i, 1e-12)
        for name in FRAME_FIELDS:  # robot 0 untouched by the others' changes
            assert np.array_equal(getattr(frame, name)[0], getattr(reference, name)[0], equal_nan=True), name
        if step == 2:  # each change changes its robot's motion
            for i in range(1, 5):
                assert not np.allclose(frame.q[i], reference.q[i], atol=1e-9), i


def test_bad_arguments_name_themselves():
    robot = gym.make(ENV_IDS["spejbl"], engine="mujoco").unwrapped.robot
    for count in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="count"):
            MujocoBatch(robot, count)
    batch = MujocoBatch(robot, 2)
    with pytest.raises(ValueError, match="robot ids"):
        batch.set_friction_scales([2], [1.0])
    with pytest.raises(ValueError, match="robot ids"):  # a mask is no list of ids
        batch.set_friction_scales(np.array([False, True]), [0.5])
    for bias, gains, external, name in ((np.zeros((3, 1, 12)), None, None, "bias"),
                                        (np.zeros((2, 1, 11)), None, None, "bias"),
                                        (np.zeros((2, 1, 12)), np.zeros((2, 12, 12)), None, "gains"),
                                        (np.zeros((2, 2, 12)), None, np.zeros((2, 1, 3)), "external")):
        with pytest.raises(ValueError, match=name):
            batch.step_pd(bias, gains, external)
    with pytest.raises(ValueError, match="root_pose"):
        batch.reset([0], np.zeros((1, 12)), np.zeros((1, 12)), np.eye(3)[None])
    batch.close()
    batch.close()
    assert batch.closed
    for call in (batch.read, lambda: batch.step_pd(np.zeros((2, 1, 12)), None),
                 lambda: batch.set_friction_scales([0], [1.0])):
        with pytest.raises(RuntimeError, match="closed"):
            call()


def test_closing_a_batch_frees_its_threads_and_memory():
    """20 batches of 8 robots on 2 threads, each stepped and closed — and kept, so that close() itself must
    release them — leave the process's threads as they were after the first and its resident set within
    20 MB of it (a batch that kept its thread pool or its simulations would add threads and megabytes
    each)."""
    import gc
    import os

    def threads():
        return len(os.listdir("/proc/self/task"))

    def resident_mb():
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20

    robot = gym.make(ENV_IDS["spejbl"], engine="mujoco").unwrapped.robot

    closed = []

    def make_step_close():
        batch = MujocoBatch(robot, 8, threads=2)
        batch.step_pd(np.zeros((8, 10, 12)), None)
        batch.close()
        closed.append(batch)
        gc.collect()

    make_step_close()
    before_threads, before_memory = threads(), resident_mb()
    for _ in range(20):
        make_step_close()
    assert threads() == before_threads
    assert resident_mb() - before_memory < 20.0
