"""The speed ladder walked in physics: a controller follows speed commands, measured per constant stretch.

    python -m biped_envs.command_report --robot spejbl [--half-steps 40] [--seeds 20] [--out docs]

Two measurements of a speed-command env (``planner="library"``, :mod:`biped_envs.commands`) with the
planner's expert (:mod:`biped_envs.experts`), at the registered defaults (reset noise included):

* **random schedules**: the commands change at half-step boundaries; over each stretch where the
  command holds and the reference walks at it, after one half step of settling, the measured forward
  speed of the hip centre against the command (:func:`stretches`); the figure's schedule is seed 0,
  then ``--seeds`` schedules (seeds 0..N-1) are counted: walked without a fall, worst stretch;
* **every grid speed** of the library: a constant command per episode, the same measure over its half
  steps after the first two; a speed the env does not command (not joined both ways by transitions,
  or outside the robot's registered ``command_speeds``) is measured on its one-gait env, and marked.

Writes ``commands_<robot>/`` (under ``runs/`` unless ``--out``): ``table.md``, ``schedule.csv`` (time,
commanded, reference and measured speed), and ``ladder.png`` (commanded vs measured speed over time).
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np

from .commands import CommandSource
from .config import EnvConfig
from .experts import PlannerExpert
from .gaits import reference_library
from .registry import ROBOT_ENVS, robot_env

SETTLING = 1
"""[half steps] dropped at the start of each constant stretch before its speed is measured."""


@dataclass
class CommandWalk:
    """One episode of a speed-command env, sampled at every half-step boundary it crossed."""

    robot: str
    half_period: float
    """Ts [s]."""
    boundaries: list = field(default_factory=list)
    """[(half step k, time [s], hip centre x [m])] at the start of each half step walked."""
    commands: list = field(default_factory=list)
    """[m/s] the commanded speed of each half step in ``boundaries``."""
    grid_speeds: list = field(default_factory=list)
    """[m/s] the grid speed the reference walked at (or moved to) in each."""
    trace: list = field(default_factory=list)
    """[(time [s], commanded, reference's own, measured hip speed over the control step [m/s])]."""
    fell_at: float | None = None
    """[s] when the episode ended early (a fall), or None."""

    @property
    def half_steps(self) -> int:
        """Whole half steps walked (boundaries crossed after the first)."""
        return max(len(self.boundaries) - 1, 0)


def expert_controller(env):
    """The planner's expert of ``env`` as ``act(obs) -> action``."""
    expert = PlannerExpert(env)
    return lambda obs: expert.predict(obs)[0]


def walk(robot: str, half_steps: int, seed: int = 0, command=None, controller=expert_controller,
         **env_kwargs) -> CommandWalk:
    """``controller(env)`` (an ``act(obs) -> action``; default the planner's expert) walking ``robot``'s
    library env (``env_kwargs`` on top) for ``half_steps`` half steps from reset(seed); ``command``:
    ``reset(options={"command": ...})`` (None: the env's source, a random schedule by default)."""
    env = gym.make(robot_env(robot).env_id, planner="library", max_episode_steps=10 ** 9, **env_kwargs)
    u = env.unwrapped
    feasible = u.commands.library.feasible

    def speeds_of(k):
        return (u.plan.command(k), float(feasible[int(u.gait.grid_index(k))].speed),
                float(u.gait.half_step_speed(k)))

    return _record(env, robot, half_steps, seed, None if command is None else {"command": command}, speeds_of,
                   controller)


def one_gait_walk(robot: str, gait, half_steps: int, seed: int = 0) -> CommandWalk:
    """The expert of the one-gait env of ``gait`` (a library speed the env does not command), recorded as
    a :class:`CommandWalk` of constant command ``gait.speed``."""
    env = gym.make(robot_env(robot).env_id, planner=gait, max_episode_steps=10 ** 9)
    return _record(env, robot, half_steps, seed, None, lambda k: (gait.speed,) * 3)


def _record(env, robot: str, half_steps: int, seed: int, options, speeds_of,
            controller=expert_controller) -> CommandWalk:
    """``controller(env)`` walking ``env`` from reset(seed, options) for ``half_steps`` half steps (or to a
    fall), recorded at each half-step boundary and control step; ``speeds_of(k)``: (commanded, grid, the
    reference's own) speed [m/s] of half step k. Closes the env."""
    try:
        u = env.unwrapped
        act = controller(env)
        obs, _ = env.reset(seed=seed, options=options)
        out = CommandWalk(robot, u.gait.half_period)
        k_now = u.gait.half_step_index(u.t)
        x_prev = float(u.frame.hip[0])
        for _ in range(int(math.ceil((half_steps + 1) * u.gait.half_period / u.dt)) + 2):
            obs, _, terminated, truncated, _ = env.step(act(obs))
            x, k = float(u.frame.hip[0]), u.gait.half_step_index(u.t)
            command, grid, own = speeds_of(k)
            out.trace.append((u.t, command, own, (x - x_prev) / u.dt))
            x_prev = x
            if terminated or truncated:
                out.fell_at = u.t if terminated else None
                break
            # a boundary is crossed when the reference's half step changes (control steps land on them)
            if k != k_now:
                k_now = k
                out.boundaries.append((k, u.t, x))
                out.commands.append(command)
                out.grid_speeds.append(grid)
                if out.half_steps >= half_steps:
                    break
        return out
    finally:
        env.close()


def stretches(walk: CommandWalk, settling: int = SETTLING) -> list:
    """[(command [m/s], measured [m/s], half steps measured, start time [s])]: each maximal run of whole
    half steps with one command that the reference walks at (its grid speed is the command's), less its
    first ``settling`` half steps; the measured speed is the hip centre's forward travel over the rest
    of the run divided by its duration."""
    out, b = [], walk.boundaries
    i = 0
    while i < len(b) - 1:
        j = i
        at_command = walk.grid_speeds[i] == walk.commands[i] or math.isclose(walk.grid_speeds[i], walk.commands[i])
        while (j + 1 < len(b) - 1 and walk.commands[j + 1] == walk.commands[i]
               and walk.grid_speeds[j + 1] == walk.grid_speeds[i]):
            j += 1
        start, end = i + settling, j + 1  # boundaries: half steps i..j run from b[i] to b[j + 1]
        if at_command and end - start >= 1:
            (_, t0, x0), (_, t1, x1) = b[start], b[end]
            out.append((walk.commands[i], (x1 - x0) / (t1 - t0), end - start, t0))
        i = j + 1
    return out


def grid_table(robot: str, half_steps: int = 8, seed: int = 0, controller=None, **env_kwargs) -> list:
    """[(grid speed [m/s], measured [m/s] (NaN after a fall), half steps measured, fell, commanded)]: a
    constant command at every feasible grid speed of the library, measured after the first two half
    steps; ``commanded`` False where the env does not command the speed (the expert's one-gait env
    measured; with a ``controller`` — an ``act`` factory of the library env, ``env_kwargs`` on top —
    such a speed is left out, as the controller acts on the command env's observation)."""
    rows = []
    config = EnvConfig.from_kwargs(robot=robot, planner="library", **env_kwargs).command
    commands = CommandSource(reference_library(robot), config)
    for i, point in enumerate(commands.library.feasible):
        commanded = i in commands.grid
        if not commanded and controller is not None:
            continue
        w = (walk(robot, half_steps + 2, seed, command=float(point.speed),
                  controller=controller or expert_controller, **env_kwargs) if commanded
             else one_gait_walk(robot, point.gait, half_steps + 2, seed))
        if w.fell_at is None and len(w.boundaries) > 3:
            (_, t0, x0), (_, t1, x1) = w.boundaries[2], w.boundaries[-1]
            measured = (x1 - x0) / (t1 - t0)
        else:
            measured = float("nan")
        rows.append((float(point.speed), measured, max(w.half_steps - 2, 0), w.fell_at is not None, commanded))
    return rows


def figure(walk: CommandWalk, measured, path) -> None:
    """Commanded, reference and measured speed over time: the hip's per control step and per half step,
    and the measured stretches as bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, commanded, reference, hip = (np.array(a) for a in zip(*walk.trace))
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(t, hip, color="0.8", lw=0.8, label="hip speed, each control step")
    ax.step(t, commanded, where="post", color="k", lw=1.5, label="commanded")
    ax.step(t, reference, where="post", color="tab:blue", lw=1.0, ls="--", label="reference half step's own")
    b = walk.boundaries  # the hip's mean speed over each half step walked
    ax.plot([0.5 * (p[1] + q[1]) for p, q in zip(b[:-1], b[1:])],
            [(q[2] - p[2]) / (q[1] - p[1]) for p, q in zip(b[:-1], b[1:])], "o", color="tab:orange", ms=3, zorder=3,
            label="hip, mean over each half step")
    for command, v, count, t0 in measured:
        ax.plot([t0, t0 + count * walk.half_period], [v, v], color="tab:red", lw=3, solid_capstyle="butt")
    ax.plot([], [], color="tab:red", lw=3, label="measured over each stretch")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("forward speed [m/s]")
    top = max(max(commanded), max(v for _, v, _, _ in measured) if measured else 0)
    ax.set_ylim(-0.1 * top, 1.6 * top)
    ax.set_title(f"{ROBOT_ENVS[walk.robot].label}: a random speed schedule walked by the expert")
    ax.legend(loc="upper right", fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", required=True, choices=tuple(ROBOT_ENVS))
    parser.add_argument("--half-steps", type=int, default=40)
    parser.add_argument("--seeds", type=int, default=20, help="random schedules counted (seeds 0..N-1)")
    parser.add_argument("--out", default="runs", help="parent directory (default runs; docs for the README's)")
    args = parser.parse_args(argv)
    out = Path(args.out) / f"commands_{args.robot}"
    out.mkdir(parents=True, exist_ok=True)
    print(f"{args.robot}: {args.seeds} random schedules of {args.half_steps} half steps (seeds 0..{args.seeds - 1})",
          flush=True)
    walks = []
    for seed in range(max(args.seeds, 1)):
        one = walk(args.robot, args.half_steps, seed)
        measured = stretches(one)
        worst = max((abs(v / c - 1) for c, v, _, _ in measured), default=float("nan"))
        walks.append((seed, one, measured, worst))
        print(f"  seed {seed}: walked {one.half_steps} half steps, "
              + ("no fall" if one.fell_at is None else f"FELL at {one.fell_at:.2f} s")
              + f"; {len(measured)} constant stretches at {len({round(c, 6) for c, _, _, _ in measured})} speeds, "
              f"worst |measured / commanded - 1| = {worst:.3f}", flush=True)
    _, w, measured, _ = walks[0]
    kept = [x for x in walks if x[1].fell_at is None]
    worst_all = max((x[3] for x in kept), default=float("nan"))
    falls = [f"seed {seed} at {one.fell_at:.2f} s" for seed, one, _, _ in walks if one.fell_at is not None]
    print("  every grid speed, constant command:", flush=True)
    rows = grid_table(args.robot)
    for v, m, n, fell, commanded in rows:
        print(f"    {v:.4f} m/s: measured {m:.4f} ({m / v - 1:+.1%}) over {n} half steps" + (" FELL" if fell else "")
              + ("" if commanded else " (not commanded: its one-gait env)"), flush=True)
    with open(out / "schedule.csv", "w") as fh:
        fh.write("time_s,commanded_m_per_s,reference_m_per_s,hip_m_per_s\n")
        fh.writelines(",".join(f"{x:.6g}" for x in row) + "\n" for row in w.trace)
    figure(w, measured, out / "ladder.png")
    lines = [f"# {ROBOT_ENVS[args.robot].label}: speed commands walked by the expert", "",
             f"`python -m biped_envs.command_report --robot {args.robot} --half-steps {args.half_steps} "
             f"--seeds {args.seeds} --out {args.out}` regenerates it (registered defaults: reset noise "
             "0.01, random phase).", "",
             f"Random schedules of {args.half_steps} half steps: {len(kept)} of {len(walks)} walked without a fall"
             + (f" (fell: {', '.join(falls)})" if falls else "")
             + f"; the worst constant stretch of those walked: {worst_all:+.1%} off its command.", "",
             f"Seed 0 (the figure): {w.half_steps} half steps walked, "
             + ("no fall" if w.fell_at is None else f"fell at {w.fell_at:.2f} s")
             + f"; each constant stretch measured after {SETTLING} half step of settling:", "",
             "| start [s] | commanded [m/s] | measured [m/s] | error | half steps |", "|---|---|---|---|---|"]
    lines += [f"| {t0:.2f} | {c:.4f} | {v:.4f} | {v / c - 1:+.1%} | {n} |" for c, v, n, t0 in measured]
    lines += ["", "Every grid speed of the library, a constant command (measured after the first 2 half steps; "
              "a speed the env does not command on its one-gait env):", "",
              "| grid speed [m/s] | commanded by the env | measured [m/s] | error | half steps | fell |",
              "|---|---|---|---|---|---|"]
    yes = {True: "yes", False: "no"}
    lines += [f"| {v:.4f} | {yes[commanded]} | {m:.4f} | {m / v - 1:+.1%} | {n} | {yes[fell]} |"
              for v, m, n, fell, commanded in rows]
    (out / "table.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'table.md'}, {out / 'schedule.csv'}, {out / 'ladder.png'}")


if __name__ == "__main__":
    main()
