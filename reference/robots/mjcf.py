"""MJCF text (MuJoCo's model format) generated from a :class:`~reference.robots.Robot` — never edited by
hand; the twin of :mod:`reference.robots.urdf`, from the same description.

The body tree is the description's chain: the root body is the stance (right) foot, link 0, and each
body j+1 is nested in body j at the joint origin T_{j-1, j}(q = 0) (the URDF's), with a hinge about its
own z. So every body frame is the Khalil–Kleinfinger frame R_j, and joint values, zero configuration
and signs are those of ``reference`` and of the URDF. The root is a free joint (3D robots) or, with
``planar_rig``, three joints in the root body — a slide along world x, a slide along world z, a hinge
about world y through R0 — the sagittal plane of the URDF's rig, without its carriage links (MuJoCo
needs no mass on a joint's body). Inertias are written diagonal in their principal frame (``quat`` of
``<inertial>``), as in the URDF. Numbers are written with ``repr`` (shortest exact form), so the text
is deterministic and loses no precision.

Collisions: the robot's geoms touch the ground only (contype 1, conaffinity 0: no self-collision, as in
PyBullet, whose URDF loader leaves it off). The ground is not part of the robot's file: the simulation
adds it (:mod:`biped_envs.mujoco_sim`), with the contact parameters and the terrain of its env.

Actuators: one motor per joint, gear 1, its control unlimited: the simulation clips the torques to the
(possibly randomised) limits itself, as the PyBullet backend does; the limits stay in the description.
Joint ranges are the description's (MuJoCo enforces them, as PyBullet's URDF loader does).
"""
from __future__ import annotations

import numpy as np

from .urdf import joint_origin


def _num(x: float) -> str:
    x = float(x)
    if x == 0.0:
        return "0"
    return repr(x)


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def quaternion_wxyz(R) -> np.ndarray:
    """The unit quaternion (w, x, y, z) of a rotation matrix (3, 3), w >= 0 (MuJoCo's order)."""
    R = np.asarray(R, dtype=float)
    # Shepperd's method: the largest of the four squared components first, for accuracy
    t = np.trace(R)
    candidates = (t, R[0, 0], R[1, 1], R[2, 2])
    k = int(np.argmax(candidates))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = (0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s)
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = ((R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s)
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = ((R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s)
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = ((R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s)
    q = np.asarray(q)
    return q if q[0] >= 0 else -q


def _frame(T) -> str:
    """pos and quat attributes of a pose (4, 4), tiny components written as 0 (as the URDF's)."""
    xyz = np.where(np.abs(T[:3, 3]) < 1e-15, 0.0, T[:3, 3])
    quat = quaternion_wxyz(T[:3, :3])
    quat = np.where(np.abs(quat) < 1e-15, 0.0, quat)
    return f'pos="{_vec(xyz)}" quat="{_vec(quat)}"'


def _geoms(link, indent: str) -> list[str]:
    out = []
    for k, shape in enumerate(link.shapes):
        if shape.kind == "box":
            kind, size = "box", [0.5 * s for s in shape.size]  # MJCF: half-lengths
        else:
            kind, size = "cylinder", [shape.size[0], 0.5 * shape.size[1]]  # radius, half-length along z
        out.append(f'{indent}<geom name="{link.name}_{k}" type="{kind}" size="{_vec(size)}" {_frame(shape.pose)} '
                   f'rgba="{_vec(shape.rgba)}"/>')
    return out


def _inertial(link, indent: str) -> str:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = link.principal_axes, link.com
    return (f'{indent}<inertial {_frame(T)} mass="{_num(link.mass)}" '
            f'diaginertia="{_vec(link.principal_moments)}"/>')


RIG_JOINTS = ("rig_x", "rig_z", "rig_pitch")
"""The planar rig's joints, in qpos order: slide along world x, slide along world z, hinge about world y."""


def _root_joints(robot, planar_rig: bool, indent: str) -> list[str]:
    if not planar_rig:
        return [f'{indent}<freejoint name="root"/>']
    W = np.asarray(robot.world_from_base, dtype=float)
    axes = (W.T @ np.array([1.0, 0.0, 0.0]), W.T @ np.array([0.0, 0.0, 1.0]), W.T @ np.array([0.0, 1.0, 0.0]))
    kinds = ("slide", "slide", "hinge")
    return [f'{indent}<joint name="{name}" type="{kind}" axis="{_vec(axis)}" limited="false" damping="0"/>'
            for name, kind, axis in zip(RIG_JOINTS, kinds, axes)]


def robot_to_mjcf(robot, planar_rig: bool = False) -> str:
    """The MJCF XML of ``robot`` as text (deterministic: the same description gives the same bytes).

    The root body (link 0) sits at the world origin turned by ``robot.world_from_base`` (R0's axes in
    the z-up world, as the URDF is loaded); ``planar_rig`` gives it the sagittal-plane joints instead of
    a free joint. No ground, no options: the simulation adds them.
    """
    suffix = " with its sagittal-plane rig" if planar_rig else ""
    lines = ['<?xml version="1.0"?>',
             f"<!-- Generated from reference.robots ({robot.name}{suffix}) by `python -m biped_envs.assets`;",
             f"     source: {robot.source}. Do not edit: change the description and regenerate. -->",
             f'<mujoco model="{robot.name}{"_planar" if planar_rig else ""}">',
             '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
             "  <default>",
             '    <geom contype="1" conaffinity="0" condim="3"/>',
             '    <joint damping="0" armature="0" frictionloss="0"/>',
             "  </default>",
             "  <worldbody>"]
    T_root = np.eye(4)
    T_root[:3, :3] = robot.world_from_base
    closing = []
    for j, link in enumerate(robot.links):
        indent = "    " + "  " * j
        frame = _frame(T_root) if j == 0 else _frame(joint_origin(robot.joints[j - 1]))
        lines.append(f'{indent}<body name="{link.name}" {frame}>')
        if j == 0:
            lines += _root_joints(robot, planar_rig, indent + "  ")
        else:
            joint = robot.joints[j - 1]
            lines.append(f'{indent}  <joint name="{joint.name}" type="hinge" axis="0 0 1" '
                         f'range="{_num(joint.lower)} {_num(joint.upper)}"/>')
        lines.append(_inertial(link, indent + "  "))
        lines += _geoms(link, indent + "  ")
        closing.append(f"{indent}</body>")
    lines += closing[::-1]
    lines.append("  </worldbody>")
    lines.append("  <actuator>")
    for joint in robot.joints:
        lines.append(f'    <motor name="{joint.name}" joint="{joint.name}" gear="1" ctrllimited="false"/>')
    lines.append("  </actuator>")
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"
