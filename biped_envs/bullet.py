"""PyBullet plumbing shared by the envs, the render command and the tests.

Every call goes through an explicit client id; nothing touches PyBullet's default client.
"""
from __future__ import annotations

import os

import numpy as np
import pybullet as pb

from reference.robots import Robot
from reference.spatial import matrix_from_quaternion_xyzw, quaternion_xyzw_from_matrix

from .robot_files import urdf_path


class DisplayError(RuntimeError):
    """``render_mode="human"`` was asked for on a machine without a display."""


def connect(gui: bool = False) -> int:
    """A new PyBullet client (DIRECT, or GUI) with deterministic contact ordering; returns its id.

    PyBullet's GUI connection ends the whole process when there is no display, so that case is
    checked first and raises :class:`DisplayError` instead.
    """
    if gui:
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise DisplayError("render_mode='human' needs a display (DISPLAY is not set); use 'rgb_array'")
        client = pb.connect(pb.GUI)
    else:
        client = pb.connect(pb.DIRECT)
    if client < 0:
        raise RuntimeError("could not connect to PyBullet")
    pb.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=client)
    return client


def load_robot(client: int, robot: Robot, *, fixed_base: bool, base_position=(0.0, 0.0, 0.0),
               base_rotation=None) -> int:
    """Load ``robot``'s generated URDF with its own inertias; returns the body id.

    The URDF root is the stance (right) foot; ``base_position`` [m] and ``base_rotation`` (3, 3) place
    its frame R0 in the world (default: identity, i.e. the world *is* R0).
    """
    R = np.eye(3) if base_rotation is None else np.asarray(base_rotation, dtype=float)
    body = pb.loadURDF(str(urdf_path(robot)), basePosition=list(map(float, base_position)),
                       baseOrientation=list(quaternion_xyzw_from_matrix(R)), useFixedBase=fixed_base,
                       flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    if body < 0:
        raise RuntimeError(f"PyBullet could not load the URDF of {robot.name}")
    n = pb.getNumJoints(body, physicsClientId=client)
    if n != robot.n_joints:
        raise RuntimeError(f"URDF of {robot.name} has {n} joints, the description {robot.n_joints}")
    return body


def set_configuration(client: int, body: int, q, qd=None) -> None:
    """Reset joint j (PyBullet index j, chain joint j+1) to q[j] [rad] and qd[j] [rad/s]."""
    qd = np.zeros(len(q)) if qd is None else qd
    for j, (qj, vj) in enumerate(zip(q, qd)):
        pb.resetJointState(body, j, float(qj), float(vj), physicsClientId=client)


def _pose(position, quaternion) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = matrix_from_quaternion_xyzw(quaternion)
    T[:3, 3] = position
    return T


def base_link_frame(client: int, body: int) -> np.ndarray:
    """World pose (4, 4) of the URDF frame of the base link (PyBullet reports its inertial frame)."""
    pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=client)
    local_pos, local_orn = pb.getDynamicsInfo(body, -1, physicsClientId=client)[3:5]
    T_world_com = _pose(pos, orn)
    T_link_com = _pose(local_pos, local_orn)
    return T_world_com @ np.linalg.inv(T_link_com)


def link_frames(client: int, body: int, n_links: int) -> np.ndarray:
    """World poses (n_links, 4, 4) of the URDF link frames, base first.

    Built from the centre-of-mass frame and the local inertial frame (link-state entries 0-3), which
    PyBullet returns in double precision; its ``worldLinkFramePosition`` (entries 4-5) is rounded to
    float32, about 1e-8 m.
    """
    frames = [base_link_frame(client, body)]
    states = pb.getLinkStates(body, list(range(n_links - 1)), computeForwardKinematics=True,
                              physicsClientId=client)
    for state in states:
        frames.append(_pose(state[0], state[1]) @ np.linalg.inv(_pose(state[2], state[3])))
    return np.stack(frames)


def total_mass(client: int, body: int) -> float:
    """Sum of the masses PyBullet holds for the base and every link [kg] (0 for a fixed base)."""
    n = pb.getNumJoints(body, physicsClientId=client)
    return float(sum(pb.getDynamicsInfo(body, i, physicsClientId=client)[0] for i in range(-1, n)))


def pybullet_inverse_dynamics(client: int, body: int, q, qd, qdd, gravity_in_base) -> np.ndarray:
    """PyBullet's ``calculateInverseDynamics`` for a fixed-base body whose base frame is the world.

    PyBullet reads the gravity vector for this call in the base's *inertial* frame (the principal
    frame of the root link), not in the world frame: measured here, a world gravity of (0, 0, -9.81)
    acts along -x0 on SPEJBL, whose foot's principal frame is turned by 90 deg. So the gravity is set
    rotated into that frame for the call and restored afterwards.
    """
    R_inertial = matrix_from_quaternion_xyzw(pb.getDynamicsInfo(body, -1, physicsClientId=client)[4])
    g_call = R_inertial.T @ np.asarray(gravity_in_base, dtype=float)
    g_before = pb.getPhysicsEngineParameters(physicsClientId=client)
    pb.setGravity(*g_call, physicsClientId=client)
    try:
        tau = pb.calculateInverseDynamics(body, list(map(float, q)), list(map(float, qd)), list(map(float, qdd)),
                                          physicsClientId=client)
    finally:
        pb.setGravity(g_before["gravityAccelerationX"], g_before["gravityAccelerationY"],
                      g_before["gravityAccelerationZ"], physicsClientId=client)
    return np.asarray(tau)
