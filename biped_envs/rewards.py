"""The reward terms of the walking task: one small function per term.

``reward_*`` functions return a quantity where higher is better; ``cost_*`` a non-negative magnitude.
:func:`weighted_terms` applies the weights of :class:`~biped_envs.config.RewardWeights` — costs enter
with a minus sign — and the reward is exactly the sum of the weighted terms, never clipped.
"""
from __future__ import annotations

import math


def reward_tracking_joint_position(error_square: float, scale: float) -> float:
    """exp(-scale e), e = ||q - q_ref||^2 / n [rad^2] (DeepMimic-style kernel)."""
    return math.exp(-scale * error_square)


def reward_tracking_joint_velocity(error_square: float, scale: float) -> float:
    """exp(-scale e), e = ||qd - qd_ref||^2 / n [rad^2/s^2]."""
    return math.exp(-scale * error_square)


def reward_tracking_torso(height_error: float, leg_length: float, tilt: float, scale: float) -> float:
    """exp(-scale ((height error / leg length)^2 + tilt^2)), the hip height error [m] and the torso's
    tilt from the reference torso's upright axis [rad]."""
    return math.exp(-scale * ((height_error / leg_length) ** 2 + tilt ** 2))


def reward_progress(speed: float, reference_speed: float) -> float:
    """exp(-((v - v_ref) / v_ref)^2): forward speed against the reference's [m/s] (rushing forward earns
    no more than standing still)."""
    return math.exp(-((speed - reference_speed) / reference_speed) ** 2)


def reward_alive() -> float:
    """1 per control step while the episode goes on."""
    return 1.0


def reward_zmp_margin(margin: float | None, foot_length: float) -> float:
    """The measured ZMP's signed distance to the support polygon's edge [m] / sole length [m]; -1 when
    it is undefined (airborne)."""
    return -1.0 if margin is None else margin / foot_length


def cost_torque(scaled_torques) -> float:
    """mean_i (tau_i / tau_max,i)^2 over a step's substeps and joints (the per-step form of J_r):
    ``scaled_torques`` flat, tau / tau_max."""
    return float(scaled_torques @ scaled_torques) / scaled_torques.size


TERMS = ("tracking_joint_position", "tracking_joint_velocity", "tracking_torso", "progress", "alive", "zmp_margin",
         "torque")
"""The terms, in the order of ``info["reward_terms"]``: the weight of term x is the keyword x."""
COSTS = ("torque",)


_KEYS = tuple((name, f"cost_{name}" if name in COSTS else f"reward_{name}", name in COSTS) for name in TERMS)


def weighted_terms(weights, values: dict) -> dict:
    """{"reward_x": w_x * value_x, ..., "cost_y": -w_y * value_y} in :data:`TERMS` order."""
    out = {}
    for name, key, cost in _KEYS:
        w = getattr(weights, name)
        out[key] = (-w if cost else w) * values[name]
    return out
