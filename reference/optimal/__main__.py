"""Solve the optimal cyclic gait and write the figures of Tlalolini et al. (2008), section 6.

    python -m reference.optimal --robot spejbl --out runs/optimal_spejbl [--sweep]

Writes ``gait.npz`` (reload with ``OptimalGait.load``), figs 3-7 as PNG, ``summary.md`` and, with
``--sweep``, fig 8 (J_r against imposed speed, up to the largest feasible speed).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from ..robots import ROBOT_NAMES
from . import optimize_gait
from .figures import cost_against_speed, write_all
from .sweep import maximum_speed, speed_sweep


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="spejbl", help=f"one of {', '.join(ROBOT_NAMES)}")
    parser.add_argument("--step-duration", type=float, default=None, help="Ts [s] (default: the robot's paper value)")
    parser.add_argument("--speed", type=float, default=None, help="impose a speed [m/s] (default: free)")
    parser.add_argument("--out", type=Path, default=None, help="output directory (default runs/optimal_<robot>)")
    parser.add_argument("--sweep", action="store_true", help="also compute fig 8 (J_r against speed)")
    parser.add_argument("--speeds", type=int, default=10, help="number of speeds in the sweep (>= 8)")
    parser.add_argument("--workers", type=int, default=2, help="processes for the sweep")
    args = parser.parse_args(argv)
    if args.robot not in ROBOT_NAMES:
        parser.error(f"unknown robot {args.robot!r}; choose from {', '.join(ROBOT_NAMES)}")
    if args.speeds < 8:
        parser.error("--speeds must be >= 8")
    out = args.out or Path("runs") / f"optimal_{args.robot}"
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    gait = optimize_gait(args.robot, args.step_duration, args.speed)
    solve_seconds = time.perf_counter() - t0
    gait.save(out / "gait.npz")
    for path in write_all(gait, out):
        print(f"wrote {path}")
    s = gait.summary()
    lines = [f"# Optimal cyclic gait: {args.robot}", "",
             "| quantity | ours | paper (SPEJBL, section 6) |", "|---|---|---|",
             f"| Ts [s] | {gait.settings.step_duration} | 0.58 |",
             f"| half-step length d [m] | {gait.step_length:.4f} | 0.18 |",
             f"| speed v = d / Ts [m/s] | {gait.speed:.4f} | 0.315 |",
             f"| mean normal reaction [N] | {s['mean_normal_force_N']:.3f} (m g = {s['weight_N']:.3f}) "
             "| 20 (2.14 kg) |",
             f"| smallest CoP margin [m] | {s['min_cop_margin_m']:.4f} | 'large' |",
             f"| J_r [N^2 m s] | {gait.cost:.5g} | - |",
             f"| solve time [s] | {solve_seconds:.1f} | - |",
             f"| SQP iterations | {gait.report.iterations} | - |", ""]
    summary = {"gait": s, "solve_seconds": solve_seconds}
    if args.sweep:
        t1 = time.perf_counter()
        print("largest feasible speed:", flush=True)
        at_max, beyond = maximum_speed(gait, workers=args.workers)
        v_max = at_max.speed
        print(f"  {v_max:.4f} m/s", flush=True)
        speeds = np.linspace(0.25 * gait.speed, v_max, args.speeds)[:-1]
        print(f"sweep over {args.speeds} speeds:", flush=True)
        points = speed_sweep(gait, speeds, workers=args.workers, top=at_max) + [at_max]
        cost_against_speed(points, gait, out / "fig8_cost_vs_speed.png", v_max)
        print(f"wrote {out / 'fig8_cost_vs_speed.png'}")
        lines += ["## J_r against speed (fig 8)", "",
                  "| v [m/s] | feasible | J_r | binding constraints (largest multipliers) |", "|---|---|---|---|"]
        for p in points:
            act = ", ".join(f"{n} ({m:.2g})" for n, m in p.binding[:4])
            lines.append(f"| {p.speed:.4f} | {p.feasible} | {p.cost:.5g} | {act} |")
        lines += ["", f"Largest feasible speed: {v_max:.4f} m/s (paper: 0.36 m/s, limited there by the joint "
                  "velocities).",
                  "Binding there: " + ", ".join(f"{n} ({m:.2g})" for n, m in at_max.binding) + "."]
        if beyond is not None:
            lines.append(f"At {beyond.speed:.4f} m/s no feasible gait; violated: "
                         + ", ".join(f"{n} ({m:.2g})" for n, m in beyond.binding[:5]) + ".")
        lines.append(f"\nSweep time (bracketing + sweep): {time.perf_counter() - t1:.0f} s with {args.workers} "
                     "workers.")
        summary["sweep"] = [{k: v for k, v in p.__dict__.items() if k != "parameters"} for p in points]
        summary["v_max"] = v_max
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
