"""Figures of the linear-pendulum generators (Al-Shuka et al. 2019), as PNG.

    python -m reference.lipm.figures [--out runs/lipm]     # the README's figures: --out docs/lipm

* fig 1-7: CoG position, velocity and acceleration of methods 2 and 3 over two steps (mu = 0.5, T_s =
  0.5 s, T_d from eq 1-16 for T_d = 0.125 s, H = 0.88 m, S = 0.5 m); the swing-ankle paths of cases 1, 2;
* figs 1-8 to 1-11: stick diagrams of planar7 over a step for cases 1 to 4 (cases 3 and 4 with contact
  angles of 12 and 30 degrees), H = 0.86 m, S = 0.4 m, T_s = 0.5 s, T_d = 0.125 s;
* figs 1-12 to 1-14: the multibody ZMP and the CoG with the support polygon over three steps, before and
  after the compensation of Fig. 1-6 (pattern 3, from Table 1-2's set, S = 0.5 m), and pattern 2 with the
  compensated set. "Before" is the first set the legs can reach (Table 1-2's own H = 0.88 m makes the knee
  singular, so it has no joint motion to draw).

Cuevas' figures 13-18: ``python -m reference.cubic.figures``.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..kinematics import center_of_mass
from ..plotting import pyplot, save_figure, stick_diagram
from ..task_space.frames import task_frames
from .cog import cog_trajectory, rho_for_double_support
from .compensation import compensate
from .foot import swing_ankle_case_1, swing_ankle_case_2
from .planner import plan

H, S, TS, TD = 0.88, 0.5, 0.5, 0.125


def figure_1_7(out: Path) -> Path:
    plt = pyplot()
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
    return save_figure(fig, out / "fig_1_7_cog_methods_2_3.png")


def figure_feet(out: Path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3))
    t = np.linspace(0.0, TD + TS, 300)
    for case, style in ((swing_ankle_case_1, "-"), (swing_ankle_case_2, "--")):
        x, y = case(S / 2, 0.02, 0.06, TD, 0.22, TS)
        ax.plot(x(t), y(t), style, label=case.__name__.replace("swing_ankle_", ""))
    ax.plot([0.02], [0.06], "k+", label="via point")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="swing ankle, cases 1 and 2", aspect="equal")
    ax.legend()
    return save_figure(fig, out / "swing_ankle_cases_1_2.png")


STICK = dict(H=0.86, step_length=0.4, single_support=0.5, double_support=0.125, check_limits=False)
"""The stick diagrams' walk: section 1.3.1's phases; its kinematics only (its torques exceed planar7's
limits in some cases, which the figures do not need)."""


def figure_sticks(out: Path) -> list:
    cases = [("fig_1_8_stick_case_1.png", dict(pattern=1, foot_case=1), "case 1 (flat, no impact)"),
             ("fig_1_9_stick_case_2.png", dict(pattern=1, foot_case=2), "case 2 (flat, landing impact)")]
    for angle in (12, 30):
        for case, fig in ((3, "1_10"), (4, "1_11")):
            cases.append((f"fig_{fig}_stick_case_{case}_{angle}deg.png",
                          dict(pattern=2, foot_case=case, toe_off=np.radians(angle), heel_strike=np.radians(angle)),
                          f"case {case} (pattern 2), contact angle {angle} deg"))
    paths = []
    for name, kw, title in cases:
        gait = plan("planar7", **STICK, **kw)
        paths.append(stick_diagram(gait, out / name, 1, 11, dpi=90, title=f"planar7, {title}: one step, "
                                   f"every {gait.half_period / 11:.3f} s"))
    return paths


def _zmp_cog_world(gait, t):
    """World x [m] of the multibody ZMP, the CoM and the support polygon's ends at times t."""
    k, t_step = gait.split(t)
    zmp_G = gait.total_zmp(t_step)[:, 0]
    origin = np.r_[task_frames(gait.robot).G_origin_in_R0, 1.0]
    base = np.array([(gait.footprint(int(kk)) @ origin)[0] for kk in k])
    contacts = gait.contact_points(t_step)
    lo = base + np.array([c[:, 0].min() for c in contacts])
    hi = base + np.array([c[:, 0].max() for c in contacts])
    q = gait.sample(t)[0]
    roots = gait.root_pose(t, q)
    com = np.einsum("kab,kb->ka", roots[:, :3, :3], center_of_mass(gait.robot, q)) + roots[:, :3, 3]
    return base + zmp_G, com[:, 0], lo, hi


def figure_compensation(out: Path) -> list:
    plt = pyplot()
    result = compensate("planar7", H=0.88, double_support=0.125, single_support=0.5, step_length=0.5,
                        pattern=3, verbose=False)
    first = next(row for row in result.history if row[1] is not None)
    before = plan("planar7", H=first[0], double_support=first[2], single_support=first[3], step_length=0.5,
                  pattern=3, check_limits=False)  # an uncompensated walk: its torques exceed the limits
    s = result.gait.settings
    pattern_2 = plan("planar7", H=s.H, double_support=s.double_support, single_support=s.single_support,
                     step_length=0.5, pattern=2, check_limits=False)
    paths = []
    for name, gait, title in (("fig_1_12_zmp_before_compensation.png", before, "before compensation (pattern 3)"),
                              ("fig_1_13_zmp_after_compensation.png", result.gait, "after compensation (pattern 3)"),
                              ("fig_1_14_zmp_pattern_2.png", pattern_2, "compensated set, pattern 2")):
        t = np.linspace(0.0, 3 * gait.half_period, 900, endpoint=False)
        zmp, com, lo, hi = _zmp_cog_world(gait, t)
        fig, ax = plt.subplots(figsize=(8, 3.5))
        ax.fill_between(t, lo, hi, color="0.85", label="support polygon")
        ax.plot(t, zmp, "C3", label="multibody ZMP")
        ax.plot(t, com, "C0--", label="CoG")
        g = gait.settings
        ax.set(xlabel="t [s]", ylabel="x [m]", title=f"{title}: H = {g.H:.2f} m, rho = {g.rho:.4f}, "
               f"T_d = {g.double_support:.3f} s, T_s = {g.single_support:.2f} s")
        ax.legend(fontsize=8)
        paths.append(save_figure(fig, out / name))
    return paths


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/lipm", help="output folder (the README's figures: docs/lipm)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for path in [figure_1_7(out), figure_feet(out), *figure_sticks(out), *figure_compensation(out)]:
        print(path)


if __name__ == "__main__":
    main()
