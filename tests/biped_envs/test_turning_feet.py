"""PD gains rooted at the edge a loaded foot turns about (``turning_foot_gains``; walking patterns 2, 3)."""
import gymnasium as gym
import numpy as np
import pytest

import biped_envs
from biped_envs.control import stance_ankle_joints
from biped_envs.registry import ENV_IDS
from reference import lipm

SPEJBL_PATTERN_3 = dict(step_length=0.12, single_support=0.6, double_support=0.3)
"""SPEJBL's shipped LIPM step (6 cm) is shorter than half its foot: pattern 3 needs a longer one, and a
longer double support to keep its ankles within their rate limits."""


def _schedule(gait, turning_foot_gains):
    env = gym.make(ENV_IDS[gait.robot.name], planner=gait, turning_foot_gains=turning_foot_gains)
    schedule = env.unwrapped.controller.schedule
    env.close()
    return schedule


def test_the_pivot_gains_free_one_coordinate_just_where_a_foot_turns():
    """Pattern 3: on the rows where a foot turns the pivot gains are the held ones minus a rank-one,
    positive semi-definite inertia (the foot's turn made a free coordinate: a Schur complement); on the
    other rows, and for a gait whose feet stay flat, they are the held ones exactly."""
    gait = lipm.plan("planar7", pattern=3)
    pivot, held = _schedule(gait, "pivot"), _schedule(gait, "held")
    count, n = pivot.rows_per_half_step, gait.robot.n_joints
    t_step = gait.half_period * np.arange(count) / count
    _, front_turns, _, rear_turns = gait.pivot_twists(t_step)
    turns = np.concatenate([front_turns | rear_turns] * 2)
    assert 0 < turns.sum() < len(turns)
    np.testing.assert_array_equal(pivot.table[~turns], held.table[~turns])
    w = pivot.frequency
    ankles = list(stance_ankle_joints(gait.robot)[0] + stance_ankle_joints(gait.robot)[1])
    others = [j for j in range(n) if j not in ankles]  # the loaded ankle's row is a compliant PD's
    ranks = []
    for row in np.flatnonzero(turns):
        removed = ((held.table[row, :, :n] - pivot.table[row, :, :n]) / w ** 2)[np.ix_(others, others)]
        np.testing.assert_allclose(removed, removed.T, atol=1e-12)
        eigenvalues = np.linalg.eigvalsh(removed)  # [kg m^2]
        noise = 1e-10 * (1.0 + eigenvalues.max())
        assert eigenvalues.min() >= -noise
        ranks.append(int(np.sum(eigenvalues > noise)))
    # one coordinate freed per row; none where the turning foot carries no share of the rooting
    # (its planned load is 0 at the double support's ends)
    assert set(ranks) <= {0, 1} and ranks.count(1) >= len(ranks) - 4
    flat = lipm.plan("planar7")
    np.testing.assert_array_equal(_schedule(flat, "pivot").table, _schedule(flat, "held").table)


def test_a_bad_turning_foot_gains_is_refused_by_name():
    with pytest.raises(ValueError, match="turning_foot_gains"):
        gym.make(ENV_IDS["planar7"], turning_foot_gains="flat")


def _half_steps_walked(gait, half_steps=20, seed=None, **kwargs):
    """Half steps the expert walks (``half_steps`` if it does not fall): from the cycle's start without
    noise (``seed`` None) or from a seeded reset at the registered defaults (random phase, reset noise)."""
    start = dict(reference_state_init=False, reset_noise_scale=0.0) if seed is None else {}
    env = gym.make(ENV_IDS[gait.robot.name], planner=gait, max_episode_steps=10 ** 7, **start, **kwargs)
    expert = biped_envs.make_expert(env)
    u = env.unwrapped
    obs, _ = env.reset(seed=0 if seed is None else seed)
    t0 = u.t
    for _ in range(int(np.ceil(half_steps * gait.half_period / u.dt))):
        obs, _, terminated, _, _ = env.step(expert.predict(obs)[0])
        if terminated:
            break
    env.close()
    return (u.t - t0) / gait.half_period


def test_planar7_walks_pattern_3_with_the_pivot_gains():
    """Planar7's pattern 3 (the front foot turns flat about its heel, then the rear one about its toe) at
    the 1 ms physics step, the gains rooted at the edge the foot turns about: the expert walks all 20
    half steps from the cycle's start. (The held gains' fall from that start, 4.9 half steps on the
    Intel machine of the first measurement, is the last bits' doing: with OpenBLAS's kernel of an AMD
    EPYC they walk all 20, and from noisy starts they walked 18 of 20 there; README.)"""
    gait = lipm.plan("planar7", pattern=3)
    assert _half_steps_walked(gait) >= 20 - 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("robot, settings", [("planar7", {}), ("spejbl", SPEJBL_PATTERN_3)])
def test_pattern_3_experts_walk_from_at_least_19_of_20_noisy_starts(robot, settings):
    """At the registered defaults (random phase, reset noise 0.01), 10 half steps: measured 20 of 20 for
    both (planar7 with the held gains: see the README)."""
    gait = lipm.plan(robot, pattern=3, **settings)
    walked = sum(_half_steps_walked(gait, 10, seed) >= 10 - 1e-9 for seed in range(20))
    assert walked >= 19
