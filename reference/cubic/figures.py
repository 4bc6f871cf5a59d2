"""Figures of the cubic planner (Cuevas, Zaldívar & Rojas 2004), as PNG.

    python -m reference.cubic.figures [--out runs/cubic] [--robot dany_walker]   # README: --out docs/cubic

* ``cubic_stance_leg.png`` — figs 13-15: the stance leg's ankle and knee pitch, position and velocity,
  over the half step (stance convention; the double support shaded);
* ``cubic_swing_leg.png`` — figs 16-18: the swing leg's hip and knee pitch, position and velocity;
* ``cubic_joints_cycle.png`` — every pitch joint of the right leg over a cycle (stance, then swing);
* ``cubic_trajectories.png`` — fig 6: hip and swing-ankle x, z over the half step and their paths;
* ``cubic_zmp.png`` — eq 11: the multibody ZMP with (-x_a, x_b), and the stance-ankle torque against
  the pendulum bounds of eqs 13-14;
* ``cubic_paper_table.png`` — the section-4 table's eqs 18, 20, 23, 24 in its own units, eq 20 with
  T_p = T_s (the reading used) and with T_p = 4 s as printed (the hip overshoots and walks back).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..plotting import pyplot, save_figure
from ..task_space import pitch_joint
from .planner import PAPER_TABLE, plan
from .stability import ankle_torque_series, support_interval, zmp_in_ground
from .trajectories import Piecewise, hip_forward, hip_height, swing_forward, swing_height


def _shade(ax, Td):
    ax.axvspan(0.0, Td, color="0.9", lw=0)


def _leg_figure(gait, out: Path, stance: bool) -> Path:
    plt = pyplot()
    t_step = np.linspace(0.0, gait.half_period, 600)
    q, qd, _ = gait.half_step(t_step)
    words = ("ankle", "knee") if stance else ("hip", "knee")
    fig, ax = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for word in words:
        j = pitch_joint(gait.robot, word, stance)
        ax[0].plot(t_step, q[:, j], label=gait.robot.joint_names[j])
        ax[1].plot(t_step, qd[:, j], label=gait.robot.joint_names[j])
    for a in ax:
        _shade(a, gait.double_support_duration)
    role = ("leg in contact with the floor (figs 13-15)" if stance
            else "leg rising from backward to forward (figs 16-18)")
    ax[0].set(ylabel="position [rad]", title=f"{gait.robot.name}, {role}; shaded: double support")
    ax[1].set(ylabel="velocity [rad/s]", xlabel="half-step time t_step [s]")
    ax[0].legend()
    return save_figure(fig, out / ("cubic_stance_leg.png" if stance else "cubic_swing_leg.png"))


def _cycle_figure(gait, out: Path) -> Path:
    plt = pyplot()
    t = np.linspace(0.0, gait.period, 1200, endpoint=False)
    q, qd, _ = gait.sample(t)
    fig, ax = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    robot = gait.robot
    for j in robot.leg_joints(0):
        name = robot.joint_names[j]
        if robot.joints[j].role.endswith(("_roll", "_yaw")):
            continue
        ax[0].plot(t, q[:, j], label=name)
        ax[1].plot(t, qd[:, j], label=name)
    for a in ax:
        for k in range(2):
            a.axvspan(k * gait.half_period, k * gait.half_period + gait.double_support_duration, color="0.9", lw=0)
        a.axvline(gait.half_period, color="k", lw=0.5)
    ax[0].set(ylabel="q [rad]", title=f"{gait.robot.name}: right leg over a cycle (stance, then swing)")
    ax[1].set(ylabel="q' [rad/s]", xlabel="t [s]")
    ax[0].legend(fontsize=8)
    return save_figure(fig, out / "cubic_joints_cycle.png")


def _trajectory_figure(gait, out: Path) -> Path:
    plt = pyplot()
    t_step = np.linspace(0.0, gait.half_period, 600)
    tg = gait.targets(t_step)
    fig, ax = plt.subplots(2, 2, figsize=(10, 6))
    ax[0, 0].plot(t_step, tg.hip[0, :, 0], label="hip x")
    ax[0, 0].plot(t_step, tg.ankle[0, :, 0], label="swing ankle x")
    ax[0, 0].set(ylabel="x [m] (stance ground frame)")
    ax[1, 0].plot(t_step, tg.hip[1, :, 0], label="hip x'")
    ax[1, 0].plot(t_step, tg.ankle[1, :, 0], label="swing ankle x'")
    ax[1, 0].plot(t_step, tg.hip[1, :, 2], label="hip z'")
    ax[1, 0].set(ylabel="velocity [m/s]", xlabel="t_step [s]")
    ax[0, 1].plot(t_step, tg.hip[0, :, 2], label="hip z")
    ax[0, 1].set(ylabel="hip z [m]")
    ax[1, 1].plot(tg.hip[0, :, 0], tg.hip[0, :, 2] - tg.hip[0, :, 2].mean() + 0.5 * gait.settings.z_fm,
                  label="hip path (z shifted)")
    ax[1, 1].plot(tg.ankle[0, :, 0], tg.ankle[0, :, 2] - tg.ankle[0, 0, 2], label="swing ankle path")
    ax[1, 1].set(xlabel="x [m]", ylabel="z [m]", title="fig 6: hip and foot trajectories")
    for a in ax.flat:
        a.legend(fontsize=8)
    for a in (ax[0, 0], ax[1, 0], ax[0, 1]):
        _shade(a, gait.double_support_duration)
    fig.suptitle(f"{gait.robot.name}: eqs 18, 20, 23, 24 over the half step (shaded: double support)")
    return save_figure(fig, out / "cubic_trajectories.png")


def _zmp_figure(gait, out: Path) -> Path:
    plt = pyplot()
    robot = gait.robot
    x_a, x_b = support_interval(robot)
    t_step = np.linspace(0.0, gait.half_period, 400, endpoint=False)
    zmp = zmp_in_ground(gait, t_step)
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for a in ax:
        _shade(a, gait.double_support_duration)
    ax[0].plot(t_step, zmp[:, 0], label="multibody ZMP x (eq 8)")
    Td, S = gait.double_support_duration, gait.step_length
    ax[0].fill_between([Td, gait.half_period], -x_a, x_b, color="g", alpha=0.15, label="(-x_a, x_b), eq 11")
    ax[0].fill_between([0, Td], -S - x_a, x_b, color="b", alpha=0.08, label="both feet")
    ax[0].set(ylabel="x_ZMP [m] from the stance ankle", title=f"{robot.name}: ZMP criterion")
    ax[0].legend(fontsize=8)
    ss = t_step >= Td
    torque, ta, tb = ankle_torque_series(gait, t_step[ss])
    ax[1].plot(t_step[ss], np.abs(torque), label="|planned stance-ankle torque|")
    ax[1].plot(t_step[ss], ta, "--", label="tau_xa (heel, eq 13 with eq 12's sign)")
    ax[1].plot(t_step[ss], tb, ":", label="tau_xb (eq 14)")
    ax[1].set(ylabel="[N m]", xlabel="t_step [s]")
    ax[1].legend(fontsize=8)
    return save_figure(fig, out / "cubic_zmp.png")


def _paper_figure(out: Path) -> Path:
    plt = pyplot()
    t = {k: v for k, (v, _) in PAPER_TABLE.items()}
    Ts = t["T_s"]
    fig, ax = plt.subplots(2, 2, figsize=(10, 6))
    for Tp, style in ((Ts, "-"), (t["T_p"], "--")):
        first, second, v1 = hip_forward(t["x_hs"], t["x_h1"], t["x_he"], t["v_xhs"], t["v_xhe"], t["a_0"],
                                        t["T_1"], Tp)
        x = Piecewise((0.0, t["T_1"], Tp), (first, second))
        s = np.linspace(0.0, Tp, 400)
        ax[0, 0].plot(s, x(s), style, label=f"T_p = {Tp:g} s (v_xh1 = {v1:.2f} cm/s)")
        ax[1, 0].plot(s, x(s, 1), style, label=f"T_p = {Tp:g} s")
    ax[0, 0].set(ylabel="x_h [cm] (eq 20)", title="section 4 table: the T_p reading")
    ax[1, 0].set(ylabel="x_h' [cm/s]", xlabel="s [s]")
    s = np.linspace(0.0, Ts, 400)
    z = Piecewise((0.0, Ts), (hip_height(t["z_hs"], t["z_he"], t["v_zhs"], t["v_zhe"], Ts),))
    ax[0, 1].plot(s, z(s), label="z_h (eq 18)")
    ax[0, 1].set(ylabel="z_h [cm]")
    xf = Piecewise((0.0, Ts), (swing_forward(-5.0, 5.0, Ts),))
    zf = Piecewise((0.0, t["T_m"], Ts), swing_height(0.0, t["z_fm"], 0.0, t["T_m"], Ts))
    ax[1, 1].plot(xf(s), zf(s), label="swing ankle (eqs 23, 24), S = 5 cm")
    ax[1, 1].set(xlabel="x_f [cm]", ylabel="z_f [cm]")
    for a in ax.flat:
        a.legend(fontsize=8)
    return save_figure(fig, out / "cubic_paper_table.png")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/cubic", help="output folder (the README's figures: docs/cubic)")
    parser.add_argument("--robot", default="dany_walker")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    gait = plan(args.robot)
    for path in (_leg_figure(gait, out, True), _leg_figure(gait, out, False), _cycle_figure(gait, out),
                 _trajectory_figure(gait, out), _zmp_figure(gait, out), _paper_figure(out)):
        print(path)


if __name__ == "__main__":
    main()
