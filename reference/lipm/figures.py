"""Figures of the linear-pendulum generators (Al-Shuka et al. 2019), as PNG.

    python -m reference.lipm.figures [--out docs/lipm]

fig 1-7: CoG position, velocity and acceleration of methods 2 and 3 over two steps (mu = 0.5, T_s =
0.5 s, T_d from eq 1-16 for T_d = 0.125 s, H = 0.88 m, S = 0.5 m); the swing-ankle paths of cases 1
and 2. The remaining figures (stick diagrams of cases 1-4, ZMP compensation, Cuevas) come with the
rest of the planner issue.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .cog import cog_trajectory, rho_for_double_support
from .foot import swing_ankle_case_1, swing_ankle_case_2

H, S, TS, TD = 0.88, 0.5, 0.5, 0.125


def figure_1_7(out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rho = rho_for_double_support(H, TS, TD)
    two, three = cog_trajectory(H, S, rho, TS, 2), cog_trajectory(H, S, rho, TS, 3)
    fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for c, style, label in ((two, "--", "method 2"), (three, "-", "method 3")):
        t = np.linspace(0.0, 2 * c.step_duration, 1000)
        for axis, values in zip(ax, c.sample(t)):
            axis.plot(t, values, style, label=label)
    ax[0].set(ylabel="x [m]", title=f"CoG (hip), rho = {rho:.4f}, T_d = {two.Td:.3f} / {three.Td:.3f} s")
    ax[1].set(ylabel="x' [m/s]")
    ax[2].set(ylabel="x'' [m/s^2]", xlabel="t [s]")
    ax[0].legend()
    fig.tight_layout()
    path = out / "fig_1_7_cog_methods_2_3.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def figure_feet(out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3))
    t = np.linspace(0.0, TD + TS, 300)
    for case, style in ((swing_ankle_case_1, "-"), (swing_ankle_case_2, "--")):
        x, y = case(S / 2, 0.02, 0.06, TD, 0.22, TS)
        ax.plot(x(t), y(t), style, label=case.__name__.replace("swing_ankle_", ""))
    ax.plot([0.02], [0.06], "k+", label="via point")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="swing ankle, cases 1 and 2", aspect="equal")
    ax.legend()
    fig.tight_layout()
    path = out / "swing_ankle_cases_1_2.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/lipm")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for path in (figure_1_7(out), figure_feet(out)):
        print(path)


if __name__ == "__main__":
    main()
