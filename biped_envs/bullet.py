"""PyBullet plumbing shared by the envs, the render command and the tests.

Every call goes through an explicit client id; nothing touches PyBullet's default client. Import
PyBullet from here (``from biped_envs.bullet import pb``): this import silences its build banner.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import functools
import os
import socket
import sys

import numpy as np

from reference.robots import Robot
from reference.spatial import matrix_from_quaternion_xyzw, quaternion_xyzw_from_matrix

from .robot_files import urdf_path


def _import_pybullet_quietly():
    """``import pybullet`` without its build-time banner (C stdio, written at import): the process's
    stdout and stderr point to the null device for the import, and C's buffers are flushed there."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = [os.dup(1), os.dup(2)]
    except (OSError, ValueError, AttributeError):  # no usable standard streams: nothing to silence
        import pybullet
        return pybullet
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        import pybullet
        ctypes.CDLL(ctypes.util.find_library("c")).fflush(None)
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)
    return pybullet


pb = _import_pybullet_quietly()


class DisplayError(RuntimeError):
    """``render_mode="human"`` was asked for on a machine without a display."""


def x_display_reachable(display: str, timeout: float = 1.0) -> bool:
    """Whether an X server answers at ``display`` (a ``DISPLAY`` value such as ``:0``, ``host:1.0``):
    libX11's ``XOpenDisplay`` where the library exists (what PyBullet's GUI does), otherwise a
    connection to the server's socket (``/tmp/.X11-unix/X<n>``, or TCP port 6000 + n). ``timeout`` [s]."""
    library = ctypes.util.find_library("X11")
    if library:
        x11 = ctypes.CDLL(library)
        x11.XOpenDisplay.restype, x11.XOpenDisplay.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
        x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        handle = x11.XOpenDisplay(display.encode())
        if handle:
            x11.XCloseDisplay(handle)
        return bool(handle)
    host, _, rest = display.rpartition(":")
    number = rest.split(".")[0]
    if not number.isdigit():
        return False
    try:
        if host in ("", "unix"):
            path = f"/tmp/.X11-unix/X{number}"
            for address in (path, "\0" + path):  # the file, then Linux's abstract socket of the same name
                with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
                    s.settimeout(timeout)
                    try:
                        s.connect(address)
                        return True
                    except OSError:
                        continue
            return False
        with socket.create_connection((host, 6000 + int(number)), timeout=timeout):
            return True
    except OSError:
        return False


def window_available() -> bool:
    """Whether PyBullet's GUI can open a window here (what :func:`check_display` tests, as a bool): native
    windows on macOS and Windows; elsewhere an X server answering at ``DISPLAY`` (probed once per process
    and ``DISPLAY`` value: the envs' metadata ask at every construction)."""
    if sys.platform == "darwin" or os.name == "nt":
        return True
    display = os.environ.get("DISPLAY")
    return bool(display) and _reachable_once(display)


@functools.lru_cache(maxsize=None)
def _reachable_once(display: str) -> bool:
    return x_display_reachable(display)


def check_display() -> None:
    """Raise :class:`DisplayError` unless PyBullet's GUI can open a window here: its connection ends the
    whole process (exit 1, no Python exception) when there is no X server, so it is probed first."""
    if sys.platform == "darwin" or os.name == "nt":
        return  # native windows, no X server involved
    display = os.environ.get("DISPLAY")
    if not display:
        raise DisplayError("render_mode='human' needs a display (DISPLAY is not set); use 'rgb_array'")
    if not x_display_reachable(display):
        raise DisplayError(f"render_mode='human' needs a display: no X server answers at DISPLAY={display!r}; "
                           "use 'rgb_array'")


def connect(gui: bool = False) -> int:
    """A new PyBullet client (DIRECT, or GUI) with deterministic contact ordering; returns its id.

    PyBullet's GUI connection ends the whole process when there is no display, so that case is
    checked first (:func:`check_display`) and raises :class:`DisplayError` instead.
    """
    if gui:
        check_display()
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
