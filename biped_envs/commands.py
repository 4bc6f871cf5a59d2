"""Speed commands for the envs that walk a gait library: what the robot is asked to walk at, per half step.

The reference cannot jump between speeds: it moves along the library's grid one grid step per half step,
through the optimal transitions (:mod:`reference.optimal.ladder`), so it is dynamically consistent at
every instant. A command is a speed [m/s]; the reference walks towards the grid speed nearest it. The
commandable grid is the library's widest run of speeds joined by feasible transitions both ways
(:meth:`~reference.optimal.library.GaitLibrary.joined`: SPEJBL's and Dany Walker's fastest speed can be
reached but not left, so it is not commandable), within ``command_speeds`` (registered per robot,
:data:`biped_envs.registry.ROBOT_ENVS`: planar7's gaits above 0.75 m/s and Dany Walker's above 0.25 m/s
have experts that fall from noisy starts, measured).

Sources (keyword ``command``, :class:`~biped_envs.config.CommandConfig`):

* ``"random"`` (the default): a random schedule (:func:`reference.optimal.ladder.random_commands`): a
  target grid speed is drawn, commanded until the reference has walked to it and held it for
  ``command_hold`` half steps, then the next;
* a speed v [m/s]: v every half step; the reference starts at the grid speed nearest v;
* (low, high) [m/s]: one speed drawn uniformly per episode, then as a constant.

A command further than half a grid step beyond the commandable speeds is refused by name
(:attr:`CommandSource.limits`): the reference could not come near it.

``reset(options={"command": c})`` overrides the source for one episode: a speed, or a sequence of speeds
per half step (an evaluation's schedule); the last one holds beyond it.
"""
from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from reference.optimal.ladder import approach, random_commands

from .config import CommandConfig


@dataclass(frozen=True)
class CommandPlan:
    """One episode's commands and the reference's schedule, per half step from half step 0."""

    speeds: np.ndarray
    """(K,) [m/s] the commanded speed of each half step."""
    schedule: np.ndarray
    """(K,) indices into ``library.feasible``: the grid speed the reference walks at (or moves to) in
    each half step."""

    def command(self, k: int) -> float:
        """The commanded speed of half step k [m/s] (the last one's beyond the plan)."""
        return float(self.speeds[min(max(int(k), 0), len(self.speeds) - 1)])


class CommandSource:
    """Draws each episode's :class:`CommandPlan` for ``library`` as ``config`` says."""

    def __init__(self, library, config: CommandConfig):
        self.library, self.config = library, config
        joined = library.joined()
        if config.command_speeds is not None:  # the run's speeds within the allowed range
            low, high = config.command_speeds
            inside = [i for i in joined if low <= library.feasible[i].speed <= high]
            joined = range(inside[0], inside[-1] + 1) if inside else range(0)
        self.grid = joined
        """The commandable indices into ``library.feasible`` (a range)."""
        self.speeds = np.array([library.feasible[i].speed for i in self.grid])
        """[m/s] their speeds, ascending."""
        if len(self.speeds) < 2:
            raise ValueError(f"the {library.robot.name} library has fewer than two speeds joined by transitions both "
                             f"ways within command_speeds={config.command_speeds!r}: nothing to command (its speeds "
                             f"{[round(p.speed, 4) for p in library.feasible]} m/s)")
        if config.command is not None and config.command != "random":
            self.check(np.atleast_1d(config.command), "command")

    @property
    def limits(self) -> tuple:
        """(low, high) [m/s]: the speeds a command may ask, the commandable grid widened by half its first
        and last spacing (beyond, the reference could not come near it), low no less than 0 (a command is a
        speed > 0)."""
        v = self.speeds
        return max(float(v[0] - 0.5 * (v[1] - v[0])), 0.0), float(v[-1] + 0.5 * (v[-1] - v[-2]))

    def check(self, speeds, name: str) -> None:
        """ValueError naming ``name`` if a commanded speed [m/s] lies outside :attr:`limits`."""
        low, high = self.limits
        bad = [float(v) for v in np.ravel(speeds) if not (low <= v <= high and v > 0)]
        if bad:
            opening = "(" if low == 0 else "["
            raise ValueError(f"{name} must ask speeds in {opening}{low:.4f}, {high:.4f}] m/s (the "
                             f"{self.library.robot.name} library's commandable speeds "
                             f"{self.speeds.round(4).tolist()}, half a grid step either side), got {bad}")

    def nearest(self, speeds) -> np.ndarray:
        """The commandable grid index (into ``library.feasible``) nearest each speed [m/s]."""
        speeds = np.asarray(speeds, dtype=float)
        return self.grid.start + np.abs(speeds[..., None] - self.speeds).argmin(axis=-1)

    def draw(self, rng, override=None) -> CommandPlan:
        """This episode's plan: from ``override`` (a speed or a sequence of speeds per half step [m/s],
        ``reset(options={"command": ...})``) if given, else from the configured source, drawn from
        ``rng``."""
        config, count = self.config, self.config.command_half_steps
        if override is not None:
            bad = ValueError(f'options["command"] must be a speed [m/s] > 0 or a non-empty sequence of them, got '
                             f"{override!r}")
            values = np.atleast_1d(np.asarray(override, dtype=object))
            if values.ndim != 1 or len(values) == 0 or any(
                    isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real) for v in values):
                raise bad
            speeds = values.astype(float)
            if not np.all(np.isfinite(speeds)) or np.any(speeds <= 0):
                raise bad
            self.check(speeds, 'options["command"]')
            targets = self.nearest(speeds)
            return CommandPlan(speeds, approach(targets, targets[0]))
        command = "random" if config.command is None else config.command
        if command == "random":
            targets, schedule = random_commands(count, len(self.speeds), rng, config.command_hold)
            return CommandPlan(self.speeds[targets], schedule + self.grid.start)
        speed = command if np.isscalar(command) else rng.uniform(*command)
        index = int(self.nearest(speed))
        return CommandPlan(np.full(count, float(speed)), np.full(count, index))
