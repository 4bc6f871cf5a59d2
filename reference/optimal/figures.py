"""The figures of Tlalolini et al. (2008), section 6, for an optimal gait (matplotlib, PNG)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..plotting import pyplot as _plt
from ..plotting import save_figure, stick_diagram  # figs 3-4


def normal_reaction(gait, path):
    """Fig 5: the normal ground reaction on the stance foot over a half step, against the weight."""
    plt = _plt()
    t = np.linspace(0.0, gait.single_support_duration, 300)
    wrench = gait.ground_wrench(t)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t, wrench[:, 0], label="normal reaction $F_x$")
    ax.axhline(gait.robot.total_mass * 9.81, color="k", ls="--", lw=1, label="m g")
    ax.axhline(gait.mean_normal_force, color="C1", ls=":", lw=1, label=f"mean {gait.mean_normal_force:.2f} N")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[N]")
    ax.legend()
    ax.set_title(f"{gait.robot.name}: ground reaction in single support")
    save_figure(fig, path, dpi=120)


def cop_path(gait, path):
    """Fig 6: the CoP path in the stance sole (y lateral outward, z forward from the toe)."""
    plt = _plt()
    robot = gait.robot
    t = np.linspace(0.0, gait.single_support_duration, 300)
    p = gait.zmp_in_sole(t)
    L, W = robot.foot_length, robot.foot_width
    fig, ax = plt.subplots(figsize=(3.5, 5))
    ax.plot([-W / 2, W / 2, W / 2, -W / 2, -W / 2], [0, 0, -L, -L, 0], "k-", lw=1, label="sole")
    sc = ax.scatter(p[:, 1], p[:, 2], c=t, s=6, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="t [s]")
    ax.set_aspect("equal")
    ax.set_xlabel("y [m] (outward)")
    ax.set_ylabel("z [m] (forward, toe at 0)")
    ax.set_title(f"CoP (min margin\n{gait.min_cop_margin * 1000:.1f} mm)")
    save_figure(fig, path, dpi=120)


def joint_angles(gait, path):
    """Fig 7: q_i(t) over the half step, with the knots of the splines."""
    plt = _plt()
    robot = gait.robot
    t = np.linspace(0.0, gait.single_support_duration, 300)
    q, _, _ = gait.half_step(t)
    n = robot.n_joints
    cols = 4 if n > 6 else 3
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3 * cols, 2.1 * rows), sharex=True)
    knots = np.linspace(0.0, gait.single_support_duration, gait.settings.segments + 1)
    qk, _, _ = gait.half_step(knots)
    for j, ax in enumerate(np.ravel(axes)):
        if j >= n:
            ax.axis("off")
            continue
        ax.plot(t, q[:, j])
        ax.plot(knots, qk[:, j], "o", ms=3)
        ax.set_title(f"q{j + 1} {robot.joint_names[j]}", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.supxlabel("t [s]")
    fig.supylabel("[rad]")
    save_figure(fig, path, dpi=120)


def cost_against_speed(points, gait, path, v_max=None):
    """Fig 8: J_r of the optimal gait with imposed speed."""
    plt = _plt()
    feasible = [p for p in points if p.feasible]
    fig, ax = plt.subplots(figsize=(6, 3.8))
    ax.plot([p.speed for p in feasible], [p.cost for p in feasible], "o-", label="imposed speed")
    ax.plot([gait.speed], [gait.cost], "r*", ms=12, label="free speed (optimum)")
    infeasible = [p.speed for p in points if not p.feasible]
    for v in infeasible:
        ax.axvline(v, color="0.8", lw=1)
    if v_max is not None:
        ax.axvline(v_max, color="k", ls="--", lw=1, label=f"largest feasible {v_max:.3f} m/s")
    ax.set_xlabel("v [m/s]")
    ax.set_ylabel("$J_r$ [N$^2$ m s]")
    ax.set_title(f"{gait.robot.name}: cost against speed (Ts = {gait.settings.step_duration} s)")
    ax.legend(fontsize=8)
    save_figure(fig, path, dpi=120)


def write_all(gait, out: Path):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"fig3_half_step.png": lambda p: stick_diagram(gait, p, 1),
             "fig4_three_steps.png": lambda p: stick_diagram(gait, p, 3, 6),
             "fig5_normal_reaction.png": lambda p: normal_reaction(gait, p),
             "fig6_cop.png": lambda p: cop_path(gait, p),
             "fig7_joint_angles.png": lambda p: joint_angles(gait, p)}
    for name, draw in paths.items():
        draw(out / name)
    return [out / n for n in paths]
