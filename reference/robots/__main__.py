"""Print a robot description: ``python -m reference.robots [spejbl|planar7|dany_walker]``.

Shows the parameter table (value, unit, source or reason), the joints with their limits, the link
masses and the leg-exchange signs.
"""
from __future__ import annotations

import argparse

import numpy as np

from . import ROBOT_NAMES, get_robot
from .parameters import parameter_markdown


def describe(name: str) -> str:
    robot = get_robot(name)
    lines = [f"# {robot.name}: {robot.n_links} links, {robot.n_joints} joints, {robot.total_mass:.4f} kg",
             f"source: {robot.source}", "", parameter_markdown(robot.parameters), "",
             "| # | joint | lower [rad] | upper [rad] | speed [rad/s] | torque [N m] | E sign |",
             "|---|---|---|---|---|---|---|"]
    E = robot.leg_exchange
    for j, joint in enumerate(robot.joints):
        sign = int(E[j, robot.n_joints - 1 - j])
        lines.append(f"| {j + 1} | {joint.name} | {joint.lower:+.3f} | {joint.upper:+.3f} | {joint.velocity:g} | "
                     f"{joint.effort:g} | {sign:+d} |")
    lines += ["", "| link | mass [kg] | CoM in link frame [m] |", "|---|---|---|"]
    for link in robot.links:
        lines.append(f"| {link.name} | {link.mass:.4f} | "
                     f"{np.array2string(link.com, precision=4, suppress_small=True)} |")
    lines.append(f"\nsole: {robot.foot_length} m x {robot.foot_width} m")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("robot", nargs="*", help=f"any of {', '.join(ROBOT_NAMES)} (default: all)")
    args = parser.parse_args(argv)
    unknown = [name for name in args.robot if name not in ROBOT_NAMES]
    if unknown:
        parser.error(f"unknown robot {unknown[0]!r}; choose from {', '.join(ROBOT_NAMES)}")
    print("\n\n".join(describe(n) for n in (args.robot or ROBOT_NAMES)))


if __name__ == "__main__":
    main()
