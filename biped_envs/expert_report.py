"""How well each planner's reference executes in physics: the expert report.

    python -m biped_envs.expert_report [--robots spejbl planar7 dany_walker] [--steps 22] [--out runs/expert]

For each robot x planner, the expert (:mod:`biped_envs.experts`) drives the env in residual control from
the start of the cycle (no reset noise) for ``--steps`` half steps, and the report gives: distance
walked, falls, mean forward speed against the reference's, joint tracking error, the torque cost per
metre (J_r = (1/d) integral tau^T tau dt, measured and planned), the measured ZMP margin (mean and
minimum) and the share of time the CoP is inside the support polygon, and the mean normal reaction
over single support against the planned one. Writes ``report.md`` and, per run, PNG plots (CoP in the
sole against the planned one, joint tracking, measured against planned ground reaction) and a GIF of
a few steps.
"""
from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np

from reference.plotting import save_figure
from reference.spatial import inverse_transform

from .registry import ROBOT_ENVS

DEFAULT_HALF_STEPS = 22
"""Half steps per run (the README's table)."""


@dataclass
class Rollout:
    """Per control step records of one expert run (world frame unless named)."""

    robot: str
    planner: str
    dt: float
    half_period: float
    reference_speed: float
    times: list = field(default_factory=list)
    hip_x: list = field(default_factory=list)
    q: list = field(default_factory=list)
    q_ref: list = field(default_factory=list)
    torques: list = field(default_factory=list)
    torques_planned: list = field(default_factory=list)
    torque_square: float = 0.0
    margin: list = field(default_factory=list)
    cop_in_sole: list = field(default_factory=list)
    cop_planned_in_sole: list = field(default_factory=list)
    normal_force: list = field(default_factory=list)
    normal_force_planned: list = field(default_factory=list)
    single_support: list = field(default_factory=list)
    fell: bool = False
    end: str = ""
    frames: list = field(default_factory=list)


def run_expert(robot: str, planner: str = "optimal", half_steps: int = DEFAULT_HALF_STEPS, seed: int = 0,
               gif_steps: int = 0, progress: bool = True, **env_kwargs) -> Rollout:
    """Run the expert for ``half_steps`` half steps (or until it falls) from the start of the cycle, without
    reset noise, in residual control, and record it; ``env_kwargs``: more ``gym.make`` keywords
    (``engine="mujoco"``)."""
    import biped_envs

    env = gym.make(ROBOT_ENVS[robot].env_id, **{**clean_start(planner, gif_steps), "control": "residual",
                                               **env_kwargs})
    expert = biped_envs.make_expert(env)
    try:
        return record(env, lambda obs: expert.predict(obs, deterministic=True)[0], half_steps, seed, gif_steps,
                      progress)
    finally:
        env.close()


def clean_start(planner: str, gif_steps: int = 0) -> dict:
    """The ``gym.make`` keywords of the report's runs: from the start of the cycle, no reset noise, no time
    limit (the half steps end a run), frames for a GIF when asked."""
    return dict(planner=planner, reference_state_init=False, reset_noise_scale=0.0, max_episode_steps=10 ** 7,
                render_mode="rgb_array" if gif_steps else None)


def record(env, predict, half_steps: int, seed: int = 0, gif_steps: int = 0, progress: bool = True) -> Rollout:
    """Run ``predict(obs) -> action`` in ``env`` for ``half_steps`` half steps (or until it falls) from a
    reset with ``seed``, recording every control step against the env's reference gait."""
    u = env.unwrapped
    gait = u.gait
    robot, planner = u.robot.name, u.config.planner if isinstance(u.config.planner, str) else "custom"
    steps = int(np.ceil(half_steps * gait.half_period / u.dt))
    obs, _ = env.reset(seed=seed)
    out = Rollout(robot, planner, u.dt, gait.half_period, gait.speed)
    x0 = u.frame.hip[0]
    out.hip_x.append(0.0)
    out.times.append(u.t)
    started = time.perf_counter()
    for k in range(steps):
        obs, _, term, trunc, info = env.step(predict(obs))
        t = u.t
        out.times.append(t)
        out.hip_x.append(info["hip_centre"][0] - x0)
        out.q.append(u.observation_layout.get(obs, "joint_position").astype(float))
        out.q_ref.append(gait.sample(np.array([t]))[0][0])
        out.torques.append(info["torques"])
        out.torques_planned.append(gait.torques(np.array([t - u.sim.timestep]))[0])
        out.torque_square += info["torque_square_integral"]
        out.margin.append(info["zmp_margin"])  # NaN where undefined
        leg = int(gait.stance_leg(np.array(t)))
        cop_sole, planned_sole = cop_in_sole(u, info, t, leg)
        out.cop_in_sole.append(cop_sole)
        out.cop_planned_in_sole.append(planned_sole)
        out.normal_force.append(float(np.sum(info["foot_forces"])))
        out.normal_force_planned.append(float(gait.ground_wrench(np.array([t]))[0][0]))
        out.single_support.append(bool(info["foot_forces"][1 - leg] == 0.0))
        if gif_steps and k < gif_steps:
            out.frames.append(env.render())
        if progress and (k % 100 == 0 or term or k == steps - 1):
            print(f"  {robot}/{planner}: step {k + 1}/{steps}, t = {t:.2f} s, x = {out.hip_x[-1]:.3f} m "
                  f"({time.perf_counter() - started:.0f} s)", flush=True)
        if term or trunc:
            out.fell = bool(term)
            out.end = ", ".join(name for name in ("fall", "ground_contact", "diverged") if info[name]) or "time limit"
            break
    return out


def cop_in_sole(env, info, t, leg):
    """Measured and planned CoP (forward, lateral) [m] in the stance sole (toe at 0, forward along the
    foot, lateral outward), from the simulated stance foot's pose; the measured one is NaN unless the
    stance foot alone carries the robot."""
    planned = env.gait.zmp_in_sole(np.array([t]))[0]  # (0, y, z) in the stance convention frame
    planned_sole = np.array([planned[2], planned[1]])
    if np.isnan(info["zmp"][0]) or info["foot_forces"][1 - leg] > 0.0:
        return np.array([np.nan, np.nan]), planned_sole
    tip = env.sim.foot_pose(leg)  # the right foot's link frame is its tip frame R0
    if leg == 1:
        tip = tip @ env.robot.swing_foot_frame
    # the measured CoP lies on the ground, under the sole: project along the sole's normal (x of R0)
    p = inverse_transform(tip) @ np.array([info["zmp"][0], info["zmp"][1], 0.0, 1.0])
    if env.robot.planar:  # the rig carries the roll moment: the lateral CoP of a planar robot is arbitrary
        return np.array([p[2], np.nan]), np.array([planned_sole[0], np.nan])
    return np.array([p[2], p[1]]), planned_sole  # R0 and R_{n+1} both have y outward, z forward


def summarise(r: Rollout) -> dict:
    distance = r.hip_x[-1]
    duration = (len(r.times) - 1) * r.dt
    q, q_ref = np.array(r.q), np.array(r.q_ref)
    margin = np.array(r.margin)
    tau, tau_planned = np.array(r.torques), np.array(r.torques_planned)
    single = np.array(r.single_support)
    difference = np.array(r.cop_in_sole) - np.array(r.cop_planned_in_sole)  # NaN: not in single support
    cop_error = np.abs(difference[:, 0]) if np.all(np.isnan(difference[:, 1])) else np.linalg.norm(difference, axis=1)
    planned_square = float(np.sum(tau_planned ** 2)) * r.dt
    return {
        "robot": r.robot, "planner": r.planner,
        "half steps": duration / r.half_period, "distance [m]": distance, "falls": int(r.fell), "end": r.end,
        "speed [m/s]": distance / duration, "reference speed [m/s]": r.reference_speed,
        "speed ratio": distance / duration / r.reference_speed,
        "joint rms error [rad]": float(np.sqrt(np.mean((q - q_ref) ** 2))),
        "J_r measured [N^2 m s]": r.torque_square / max(distance, 1e-9),
        "J_r planned [N^2 m s]": planned_square / max(r.reference_speed * duration, 1e-9),
        "ZMP margin mean [mm]": 1e3 * float(np.nanmean(margin)),
        "ZMP margin min [mm]": 1e3 * float(np.nanmin(margin)),
        "CoP inside [%]": 100.0 * float(np.mean(np.nan_to_num(margin, nan=-1.0) > 0)),
        "CoP - planned median [mm]": 1e3 * float(np.nanmedian(cop_error)),
        "CoP - planned p95 [mm]": 1e3 * float(np.nanpercentile(cop_error, 95)),
        "normal force SS measured [N]": float(np.mean(np.array(r.normal_force)[single])),
        "normal force SS planned [N]": float(np.mean(np.array(r.normal_force_planned)[single])),
        "torque rms error [N m]": float(np.sqrt(np.mean((tau - tau_planned) ** 2))),
    }


def write_plots(r: Rollout, out: Path) -> list:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    name = f"{r.robot}_{r.planner}"
    files = []
    times = np.array(r.times[1:])
    cop, planned = np.array(r.cop_in_sole), np.array(r.cop_planned_in_sole)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.5))
    ax[0].plot(times, 1e3 * cop[:, 0], ".", ms=2, label="measured")
    ax[0].plot(times, 1e3 * planned[:, 0], "-", lw=1, label="planned")
    ax[0].set(xlabel="t [s]", ylabel="CoP forward in the sole [mm] (toe 0)")
    ax[1].plot(times, 1e3 * cop[:, 1], ".", ms=2, label="measured")
    ax[1].plot(times, 1e3 * planned[:, 1], "-", lw=1, label="planned")
    ax[1].set(xlabel="t [s]", ylabel="CoP lateral [mm]")
    ax[0].legend()
    fig.suptitle(f"{r.robot} / {r.planner}: centre of pressure in the stance sole")
    files.append(save_figure(fig, out / f"{name}_cop.png", 90))

    q, q_ref = np.array(r.q), np.array(r.q_ref)
    fig, ax = plt.subplots(figsize=(10, 3.5))
    for j in range(min(q.shape[1], 6)):
        line, = ax.plot(times, q[:, j], lw=1)
        ax.plot(times, q_ref[:, j], "--", lw=1, color=line.get_color())
    ax.set(xlabel="t [s]", ylabel="q [rad] (solid: measured, dashed: reference)",
           title=f"{r.robot} / {r.planner}: joint tracking (right leg)")
    files.append(save_figure(fig, out / f"{name}_tracking.png", 90))

    fig, ax = plt.subplots(figsize=(10, 3.5))
    ax.plot(times, r.normal_force, lw=1, label="measured (sum over the feet)")
    ax.plot(times, r.normal_force_planned, lw=1, label="planned (stance foot)")
    ax.set(xlabel="t [s]", ylabel="normal ground reaction [N]", title=f"{r.robot} / {r.planner}")
    ax.legend()
    files.append(save_figure(fig, out / f"{name}_reaction.png", 90))

    if r.frames:
        from PIL import Image

        images = [Image.fromarray(f) for f in r.frames[::2]]
        files.append(out / f"{name}.gif")
        images[0].save(files[-1], save_all=True, append_images=images[1:], duration=40, loop=0)
    return files


def markdown(rows) -> str:
    keys = list(rows[0].keys())
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in rows:
        cells = [f"{v:.3g}" if isinstance(v, float) else str(v) for v in row.values()]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=list(ROBOT_ENVS), choices=list(ROBOT_ENVS))
    parser.add_argument("--steps", type=int, default=DEFAULT_HALF_STEPS, help="half steps per run")
    parser.add_argument("--gif-steps", type=int, default=150, help="control steps in the GIF (0: none)")
    parser.add_argument("--out", default="runs/expert", help="output folder (the README's: docs/expert)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for robot in args.robots:
        for planner in ROBOT_ENVS[robot].planners:
            r = run_expert(robot, planner, args.steps, gif_steps=args.gif_steps)
            rows.append(summarise(r))
            write_plots(r, out)
    table = markdown(rows)
    (out / "report.md").write_text("# Expert report\n\nCommand: `python -m biped_envs.expert_report "
                                   f"--steps {args.steps} --out {args.out}`\n\n" + table + "\n")
    print(table)


if __name__ == "__main__":
    main()
