"""The figures of Tlalolini et al. (2008), section 6, for an optimal gait (matplotlib, PNG)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..kinematics import forward_kinematics


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _skeleton(robot, q, root):
    """World polylines of a stick figure: the legs through the joint centres, both soles, the torso."""
    frames = root @ forward_kinematics(robot, q)
    origins = frames[:, :3, 3]
    # the legs: stance ankle -> ... -> swing ankle, dropping coincident joint centres
    legs = [origins[1]]
    for p in origins[2:]:
        if np.linalg.norm(p - legs[-1]) > 1e-9:
            legs.append(p)
    tip = frames[-1] @ robot.swing_foot_frame
    L = robot.foot_length

    def sole(T, ankle):
        toe, heel = T[:3, 3], (T @ np.array([0.0, 0.0, -L, 1.0]))[:3]
        return np.array([heel, toe, ankle, heel])

    k = robot.torso_link
    hip = 0.5 * (origins[k] + origins[k + 1])
    com = (frames[k] @ np.append(robot.links[k].com, 1.0))[:3]
    torso = np.array([hip, hip + 2.0 * (com - hip)])
    return [np.array(legs), sole(root, origins[1]), sole(tip, origins[-1]), torso]


def stick_diagram(gait, path, half_steps: int = 1, frames_per_half_step: int = 5):
    """Figs 3-4: the robot's chain in the sagittal plane (world x forward, z up) over half steps."""
    plt = _plt()
    robot = gait.robot
    fig, ax = plt.subplots(figsize=(4 + 2.5 * half_steps, 4))
    t = np.linspace(0.0, half_steps * gait.half_period, half_steps * frames_per_half_step + 1)
    q, _, _ = gait.sample(t)
    roots = gait.root_pose(t)
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(t)))
    for k in range(len(t)):
        for line in _skeleton(robot, q[k], roots[k]):
            ax.plot(line[:, 0], line[:, 2], "-", lw=1.4, color=colors[k], marker="o", ms=2)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x, forward [m]")
    ax.set_ylabel("z, up [m]")
    title = "a half step" if half_steps == 1 else f"{half_steps} steps"
    ax.set_title(f"{robot.name}: optimal gait, {title} (d = {gait.step_length:.3f} m, v = {gait.speed:.3f} m/s)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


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
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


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
    ax.set_title(f"CoP, min margin {gait.min_cop_margin * 1000:.1f} mm")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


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
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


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
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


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
