"""URDF text generated from a :class:`~reference.robots.Robot` — never edited by hand.

Each URDF link frame is the Khalil–Kleinfinger frame R_j of the description, so joint values, zero
configuration and signs are the same in PyBullet and in ``reference``. The root link is the stance
(right) foot, link 0; joint j is written with origin ``Rz(gamma) Tz(b) Rx(alpha) Tx(d) Rz(theta_offset)
Tz(r)`` and axis z. Inertias are written diagonal in their principal frame (the ``rpy`` of the inertial
origin), so no loader has to diagonalise them. Numbers are written with ``repr`` (shortest exact form),
so the text is deterministic and loses no precision.
"""
from __future__ import annotations

import numpy as np

from ..spatial import fixed_kk_prefix, homogeneous, rot_z, rpy_from_matrix


def _num(x: float) -> str:
    x = float(x)
    if x == 0.0:
        return "0"  # also turns -0.0 into 0, so the text does not depend on rounding signs
    return repr(x)


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _origin(T: np.ndarray, indent: str) -> str:
    rpy = rpy_from_matrix(T[:3, :3])
    rpy = np.where(np.abs(rpy) < 1e-15, 0.0, rpy)
    xyz = np.where(np.abs(T[:3, 3]) < 1e-15, 0.0, T[:3, 3])
    return f'{indent}<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>'


def joint_origin(joint) -> np.ndarray:
    """T_{j-1, j}(q = 0) split as the URDF joint origin: Rz(gamma) Tz(b) Rx(alpha) Tx(d) Rz(theta0) Tz(r)."""
    return fixed_kk_prefix(joint.alpha, joint.d, joint.gamma, joint.b) @ homogeneous(
        rot_z(joint.theta_offset), [0.0, 0.0, joint.r])


def _geometry(shape) -> str:
    if shape.kind == "box":
        return f'<box size="{_vec(shape.size)}"/>'
    return f'<cylinder radius="{_num(shape.size[0])}" length="{_num(shape.size[1])}"/>'


def _link(link, index: int) -> list[str]:
    out = [f'  <link name="{link.name}">', "    <inertial>"]
    T_inertial = homogeneous(link.principal_axes, link.com)
    out.append(_origin(T_inertial, "      "))
    out.append(f'      <mass value="{_num(link.mass)}"/>')
    ixx, iyy, izz = link.principal_moments
    out.append(f'      <inertia ixx="{_num(ixx)}" ixy="0" ixz="0" iyy="{_num(iyy)}" iyz="0" izz="{_num(izz)}"/>')
    out.append("    </inertial>")
    for k, shape in enumerate(link.shapes):
        geometry = _geometry(shape)
        out += ["    <visual>", _origin(shape.pose, "      "), f"      <geometry>{geometry}</geometry>",
                f'      <material name="{link.name}_{k}"><color rgba="{_vec(shape.rgba)}"/></material>',
                "    </visual>",
                "    <collision>", _origin(shape.pose, "      "), f"      <geometry>{geometry}</geometry>",
                "    </collision>"]
    out.append("  </link>")
    return out


RIG_MASS = 1e-6
"""[kg] of each of the two massless-in-spirit carriage links of the planar rig (PyBullet needs mass)."""


def _rig(robot) -> list[str]:
    """A world link and two carriages: prismatic world x, prismatic world z, then a revolute joint about
    world y whose child is the stance foot (R0 placed by world_from_base): the sagittal plane."""
    inertia = f'<inertia ixx="{_num(RIG_MASS * 1e-4)}" ixy="0" ixz="0" iyy="{_num(RIG_MASS * 1e-4)}" iyz="0" ' \
              f'izz="{_num(RIG_MASS * 1e-4)}"/>'
    out = ['  <link name="rig_world">', f'    <inertial><mass value="0"/>{inertia}</inertial>', "  </link>"]
    for name in ("rig_x_carriage", "rig_z_carriage"):
        out += [f'  <link name="{name}">', f'    <inertial><mass value="{_num(RIG_MASS)}"/>{inertia}</inertial>',
                "  </link>"]
    W = np.asarray(robot.world_from_base)
    axis_in_R0 = W.T @ np.array([0.0, 1.0, 0.0])  # world y seen from R0
    joints = [("rig_x", "prismatic", "rig_world", "rig_x_carriage", np.eye(4), (1.0, 0.0, 0.0)),
              ("rig_z", "prismatic", "rig_x_carriage", "rig_z_carriage", np.eye(4), (0.0, 0.0, 1.0)),
              ("rig_pitch", "revolute", "rig_z_carriage", robot.links[0].name, homogeneous(W, None),
               tuple(axis_in_R0))]
    for name, kind, parent, child, origin, axis in joints:
        out += [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/>',
                f'    <child link="{child}"/>', _origin(origin, "    "), f'    <axis xyz="{_vec(axis)}"/>',
                '    <limit lower="-1000" upper="1000" effort="0" velocity="1000"/>',
                '    <dynamics damping="0" friction="0"/>', "  </joint>"]
    return out


def robot_to_urdf(robot, planar_rig: bool = False) -> str:
    """The URDF XML of ``robot`` as text (deterministic: the same description gives the same bytes).

    ``planar_rig`` roots the robot on a fixed world link through a prismatic x, a prismatic z and a
    revolute pitch joint (the first three joints), which keeps a planar robot in its sagittal plane.
    """
    suffix = " with its sagittal-plane rig" if planar_rig else ""
    lines = ['<?xml version="1.0"?>',
             f"<!-- Generated from reference.robots ({robot.name}{suffix}) by `python -m biped_envs.assets`;",
             f"     source: {robot.source}. Do not edit: change the description and regenerate. -->",
             f'<robot name="{robot.name}">']
    if planar_rig:
        lines += _rig(robot)
    for j, link in enumerate(robot.links):
        lines += _link(link, j)
    for j, joint in enumerate(robot.joints):
        lines += [f'  <joint name="{joint.name}" type="revolute">',
                  f'    <parent link="{robot.links[j].name}"/>',
                  f'    <child link="{robot.links[j + 1].name}"/>',
                  _origin(joint_origin(joint), "    "),
                  '    <axis xyz="0 0 1"/>',
                  f'    <limit lower="{_num(joint.lower)}" upper="{_num(joint.upper)}" '
                  f'effort="{_num(joint.effort)}" velocity="{_num(joint.velocity)}"/>',
                  '    <dynamics damping="0" friction="0"/>',
                  "  </joint>"]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
