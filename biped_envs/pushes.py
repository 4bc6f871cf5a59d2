"""Pushes on the torso: a random schedule (:class:`~biped_envs.config.PushConfig`) and single pushes given
at a reset (``options={"push": {...}}``), for evaluations.

A push gives the whole robot the horizontal velocity change dv: the force F = M dv / duration (M the
simulated robot's mass) acts at the torso's centre of mass on every physics step of its duration
(PyBullet clears external forces after each step: a force set once per control step would be a tenth
of the push). Its direction is a heading in the ground plane: forward (+x), backward, lateral (either
side) or any.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import PushConfig

DIRECTIONS = {"forward": 0.0, "backward": math.pi, "left": 0.5 * math.pi, "right": -0.5 * math.pi}
"""Named headings [rad] of a single push (the world's x forward, y left)."""


@dataclass(frozen=True)
class Push:
    """One push: it starts ``start`` [s] after the reset and lasts ``duration`` [s]."""

    start: float
    duration: float
    dv: float
    """[m/s] the velocity change of the whole robot."""
    heading: float
    """[rad] its direction in the ground plane, from +x (forward) towards +y (left)."""

    @classmethod
    def from_options(cls, options: dict) -> "Push":
        """A push from a reset's ``options["push"]``: ``time`` [s] after the reset, ``dv`` [m/s],
        ``direction`` ("forward", "backward", "left", "right" or a heading in rad), ``duration`` [s]
        (default 0.1)."""
        extra = sorted(set(options) - {"time", "dv", "direction", "duration"}) if isinstance(options, dict) else []
        if not isinstance(options, dict) or not {"time", "dv", "direction"} <= set(options) or extra:
            raise ValueError(f"options['push'] must be a dict with time [s], dv [m/s], direction and optionally "
                             f"duration [s] (no other keys{': got ' + str(extra) if extra else ''}), got {options!r}")
        direction = options["direction"]
        heading = DIRECTIONS.get(direction) if isinstance(direction, str) else direction
        if heading is None:
            raise ValueError(f"push direction must be one of {sorted(DIRECTIONS)} or a heading [rad], "
                             f"got {direction!r}")
        values = {"time": options["time"], "dv": options["dv"], "duration": options.get("duration", 0.1),
                  "heading": heading}
        for key, value in values.items():
            ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
            if not ok or not math.isfinite(value) or (key != "heading" and value < 0) \
                    or (key == "duration" and value <= 0):
                raise ValueError(f"push {key} must be a finite number{' > 0' if key == 'duration' else ''}"
                                 f"{' >= 0' if key in ('time', 'dv') else ''}, got {value!r}")
        return cls(float(values["time"]), float(values["duration"]), float(values["dv"]), float(values["heading"]))


class PushSchedule:
    """The pushes of an episode, served as the force of each physics step.

    Args:
        config: the env's :class:`~biped_envs.config.PushConfig` (random pushes when ``push_interval``).
        timestep: physics step [s].
    """

    def __init__(self, config: PushConfig, timestep: float):
        self.config, self.timestep = config, float(timestep)
        self.random = config.push_interval is not None
        self._pushes, self.count, self.last = [], 0, None

    def reset(self, rng, mass: float, single: Push | None = None) -> None:
        """A new episode of a robot of ``mass`` [kg]: the first random push drawn, ``single`` added."""
        self.mass, self._rng = float(mass), rng
        self._pushes = [] if single is None else [self._ticks(single, random=False)]
        self.count, self.last = 0, None
        if self.random:
            self._pushes.append(self._ticks(self._draw(after=0.0), random=True))

    @property
    def active(self) -> bool:
        return bool(self._pushes)

    def _draw(self, after: float) -> Push:
        c, rng = self.config, self._rng
        start = after + float(rng.uniform(*c.push_interval))
        dv = float(rng.uniform(*c.push_dv))
        heading = {"forward": 0.0, "backward": math.pi,
                   "lateral": 0.5 * math.pi if rng.integers(2) else -0.5 * math.pi,
                   "any": None}[c.push_direction]
        heading = float(rng.uniform(-math.pi, math.pi)) if heading is None else heading
        return Push(start, c.push_duration, dv, heading)

    def _ticks(self, push: Push, random: bool):
        """(push, first tick, ticks, force (3,) [N], random): whole physics steps, the force for exactly
        dv."""
        first = int(round(push.start / self.timestep))
        count = max(int(round(push.duration / self.timestep)), 1)
        magnitude = self.mass * push.dv / (count * self.timestep)
        direction = np.array([math.cos(push.heading), math.sin(push.heading), 0.0])
        direction[np.abs(direction) < 1e-12] = 0.0  # the named headings exactly along their axes
        return push, first, count, magnitude * direction, random

    def forces(self, tick: int, count: int) -> np.ndarray | None:
        """(count, 3) [N] world forces on the torso at physics ticks tick .. tick + count - 1 since the
        reset (None when no push acts in them)."""
        if not self._pushes:
            return None
        out = None
        for entry in list(self._pushes):
            push, first, n, force, random = entry
            lo, hi = max(first, tick), min(first + n, tick + count)
            if lo < hi:
                out = np.zeros((count, 3)) if out is None else out
                out[lo - tick:hi - tick] += force
                self.last = push
            if first + n <= tick + count:  # over by the end of this step (a random one draws the next)
                self._pushes.remove(entry)
                self.count += 1
                if random:
                    self._pushes.append(self._ticks(self._draw(after=(first + n) * self.timestep), random=True))
        return out

    def info(self, forces) -> dict:
        """``info["push"]``: whether a push acted in the step, its force [N] (3,), the last push's dv [m/s]
        and heading [rad], and the pushes completed so far (fixed shapes)."""
        acting = forces is not None and bool(np.any(forces))
        last = self.last
        strongest = None if forces is None else forces[int(np.argmax(np.einsum("ki,ki->k", forces, forces)))]
        return {"active": acting, "force": np.zeros(3) if strongest is None else strongest.copy(),
                "dv": 0.0 if last is None else last.dv, "heading": 0.0 if last is None else last.heading,
                "count": self.count}
