"""What the planners' figure commands share: a headless pyplot, saving a figure, stick diagrams of any
reference gait in the sagittal plane (matplotlib is imported only when a figure is drawn)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .kinematics import forward_kinematics


def pyplot():
    """matplotlib.pyplot on the Agg backend (PNG files, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _captions(fig) -> list:
    """The texts a figure is read by: its suptitle and free texts, each axes' title, axis labels and
    legend (tick labels are laid out by tight_layout; matplotlib keeps undrawn ones off the axes)."""
    texts = [getattr(fig, "_suptitle", None), *fig.texts]
    for ax in fig.axes:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        legend = ax.get_legend()
        if legend is not None:
            texts += [*legend.get_texts(), legend.get_title()]
    return [t for t in texts if t is not None and t.get_visible() and t.get_text().strip()]


def clipped_texts(fig) -> list:
    """The captions of ``fig`` (suptitle, titles, axis labels, legends, free texts) that reach beyond its
    edges (by more than half a pixel)."""
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    out = []
    for t in _captions(fig):
        e = t.get_window_extent(renderer)
        if e.x0 < box.x0 - 0.5 or e.x1 > box.x1 + 0.5 or e.y0 < box.y0 - 0.5 or e.y1 > box.y1 + 0.5:
            out.append(t)
    return out


def save_figure(fig, path, dpi: int = 90, shrink_steps: int = 8) -> Path:
    """Lay out, write and close ``fig``; returns ``path``. A text that does not fit in the figure (a long
    title) is set smaller, 10 % a step, up to ``shrink_steps`` times; ValueError naming the text if it
    still does not fit (a figure is never written with a clipped text)."""
    import matplotlib.pyplot as plt

    path = Path(path)
    fig.set_dpi(dpi)
    for _ in range(shrink_steps + 1):
        fig.tight_layout()
        fig.canvas.draw()
        clipped = clipped_texts(fig)
        if not clipped:
            break
        for t in clipped:
            t.set_fontsize(0.9 * t.get_fontsize())
    else:
        plt.close(fig)
        raise ValueError(f"{path.name}: text(s) {[t.get_text() for t in clipped]} do not fit in the figure")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def skeleton(robot, q, root):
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


def stick_diagram(gait, path, half_steps: int = 1, frames_per_half_step: int = 5, title: str | None = None,
                  dpi: int = 120) -> Path:
    """The robot's chain in the sagittal plane (world x forward, z up) over ``half_steps`` half steps of
    any reference gait, placed in the world by its root pose (Tlalolini figs 3-4, Al-Shuka figs 1-8 to
    1-11)."""
    plt = pyplot()
    robot = gait.robot
    fig, ax = plt.subplots(figsize=(4 + 2.5 * half_steps, 4))
    t = np.linspace(0.0, half_steps * gait.half_period, half_steps * frames_per_half_step + 1)
    q, _, _ = gait.sample(t)
    roots = gait.root_pose(t, q)
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(t)))
    for k in range(len(t)):
        for line in skeleton(robot, q[k], roots[k]):
            ax.plot(line[:, 0], line[:, 2], "-", lw=1.4, color=colors[k], marker="o", ms=2)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x, forward [m]")
    ax.set_ylabel("z, up [m]")
    if title is None:
        steps = "a half step" if half_steps == 1 else f"{half_steps} steps"
        title = (f"{robot.name}: {gait.planner} gait, {steps} (d = {gait.step_length:.3f} m, v = {gait.speed:.3f} "
                 "m/s)")
    ax.set_title(title, fontsize=10)
    return save_figure(fig, path, dpi)
