"""Domain randomisation: the world an episode runs in, drawn at its reset from the env's seeded generator.

What is drawn (each off unless its :class:`~biped_envs.config.RandomizationConfig` entry is set; nothing
is drawn for an entry that is off, so the episodes of an env without randomisation are those of v2, bit
for bit):

* link masses: each link's mass and its inertia (at the same density) x a uniform draw;
* centre-of-mass offsets: each link's centre of mass moved by a uniform draw per axis of its frame.
  PyBullet cannot move a link's inertial frame once loaded, so the offset acts as the moment of its
  weight, the couple (R delta) x m g on the link, as the generalised forces it makes (joint torques
  and a couple on the root, :meth:`biped_envs.sim.BulletSim.offset_loads`), evaluated once per control
  step: exact for the gravity load the offset shifts, without the (second-order) change of the link's
  inertia about its joint;
* friction: the soles' coefficient with the ground x a uniform draw;
* motor strength: each joint's torque limit (the clipping) x a uniform draw;
* PD gain scale: each joint's row of [Kp | Kd] x a uniform draw (the feed-forward is the plan's);
* action latency: the action applied is the one given d control steps before, d uniform in
  action_latency_min..action_latency;
* action noise: Gaussian noise on every action entry, drawn every step (after the latency's FIFO, before
  the clip to [-1, 1]): actuation noise, and the perturbation a policy's own exploration makes;
* observation noise: Gaussian noise on the named observation entries, drawn every step.

The planner and the expert keep the nominal model: the mismatch is the point.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import RandomizationConfig


@dataclass(frozen=True)
class WorldDraw:
    """One episode's draw (nominal values where the entry is off)."""

    mass_scale: np.ndarray
    """(n_links,) link mass factors, the description's link order."""
    com_offset: np.ndarray
    """(n_links, 3) [m] centre-of-mass offsets in each link's frame."""
    friction_scale: float
    motor_strength: np.ndarray
    """(n,) torque-limit factors."""
    pd_gain_scale: np.ndarray
    """(n,) PD gain factors."""
    action_latency: int
    """[control steps]"""

    def as_info(self) -> dict:
        """Fresh arrays of fixed shapes for ``info["randomization"]``."""
        return {"mass_scale": self.mass_scale.copy(), "com_offset": self.com_offset.copy(),
                "friction_scale": float(self.friction_scale), "motor_strength": self.motor_strength.copy(),
                "pd_gain_scale": self.pd_gain_scale.copy(), "action_latency": int(self.action_latency)}


class Randomizer:
    """Draws the per-episode world of a :class:`~biped_envs.config.RandomizationConfig` and applies it
    to a simulation."""

    def __init__(self, robot, config: RandomizationConfig):
        self.robot, self.config = robot, config
        self.enabled = config.enabled
        self.changes_the_world = any(v not in (None, 0.0) for v in (
            config.mass_scale, config.com_offset, config.friction_scale, config.motor_strength))
        """Some entry reaches the simulation's dynamics (masses, friction, torque limits)."""

    def nominal(self) -> WorldDraw:
        n, links = self.robot.n_joints, self.robot.n_links
        return WorldDraw(np.ones(links), np.zeros((links, 3)), 1.0, np.ones(n), np.ones(n), 0)

    def draw(self, rng) -> WorldDraw:
        """One episode's world; draws from ``rng`` only for the entries that are on, in a fixed order."""
        c, n, links = self.config, self.robot.n_joints, self.robot.n_links
        d = self.nominal()
        return WorldDraw(
            mass_scale=rng.uniform(*c.mass_scale, links) if c.mass_scale else d.mass_scale,
            com_offset=rng.uniform(-c.com_offset, c.com_offset, (links, 3)) if c.com_offset else d.com_offset,
            friction_scale=float(rng.uniform(*c.friction_scale)) if c.friction_scale else 1.0,
            motor_strength=rng.uniform(*c.motor_strength, n) if c.motor_strength else d.motor_strength,
            pd_gain_scale=rng.uniform(*c.pd_gain_scale, n) if c.pd_gain_scale else d.pd_gain_scale,
            action_latency=int(rng.integers(c.action_latency_min, c.action_latency + 1)) if c.action_latency else 0)

    def apply(self, sim, draw: WorldDraw) -> None:
        """Set the draw's dynamics in ``sim`` (every reset: a restored state keeps the last episode's)."""
        if self.changes_the_world:
            sim.set_mass_scales(draw.mass_scale)
            sim.set_com_offsets(draw.com_offset)
            sim.set_friction_scale(draw.friction_scale)
            sim.set_torque_limit_scales(draw.motor_strength)

    def noise_std(self, layout) -> np.ndarray | None:
        """(size,) standard deviation of each observation entry's noise, or None without noise."""
        if not self.config.observation_noise:
            return None
        std = np.zeros(layout.size)
        for name, value in self.config.observation_noise:
            std[layout[name]] = value
        return std
