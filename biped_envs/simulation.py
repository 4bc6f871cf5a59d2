"""The simulation interface the environments run on, whatever the physics engine.

An engine backend (PyBullet: :class:`biped_envs.sim.BulletSim`; MuJoCo:
:class:`biped_envs.mujoco_sim.MujocoSim`; :func:`make_simulation` picks one) loads one robot on a ground once,
resets by restoring its state, steps torques or a joint PD law evaluated at every physics step, and
reads once per control step what the task needs (:class:`SimFrame`). The task (observation, reward,
termination) sees only this interface.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from reference.kinematics import forward_kinematics


@dataclass(frozen=True)
class BodyPoints:
    """Points and axes fixed on the robot's links that the task reads, in the links' own frames
    (the description's R_j): every backend reports them in the world."""

    hip_in_torso: np.ndarray
    """The hip centre (midpoint of the two hip joints) in the torso link frame [m] (3,)."""
    up_in_torso: np.ndarray
    """The torso's upright axis in its own frame (x0, vertical, in the standing pose) (3,)."""
    sole_corners: tuple
    """The sole corners (4, 3) [m] of the right and the left foot, each in its foot link frame."""


def body_points(robot) -> BodyPoints:
    """:class:`BodyPoints` of ``robot``, from its standing (zero) configuration."""
    frames = forward_kinematics(robot, np.zeros(robot.n_joints))
    k = robot.torso_link
    T_torso = frames[k]
    hip = T_torso[:3, :3].T @ (0.5 * (frames[k, :3, 3] + frames[k + 1, :3, 3]) - T_torso[:3, 3])
    up = T_torso[:3, :3].T @ np.array([1.0, 0.0, 0.0])
    corners = np.asarray(robot.sole_corners(), dtype=float)
    tip = np.asarray(robot.swing_foot_frame, dtype=float)
    return BodyPoints(hip, up, (corners, corners @ tip[:3, :3].T + tip[:3, 3]))


@dataclass(slots=True)
class SimFrame:
    """What one environment step reads of the simulation (world frame: z up, x forward)."""

    q: np.ndarray
    """(n,) joint positions [rad], the robot's joint order."""
    qd: np.ndarray
    """(n,) joint velocities [rad/s]."""
    torso_quaternion: tuple
    """The torso link frame's orientation (x, y, z, w)."""
    torso_angular_velocity: tuple
    """[rad/s] (3,), world axes."""
    hip: tuple
    """Hip-centre position [m] (3,)."""
    hip_velocity: tuple
    """Hip-centre velocity [m/s] (3,)."""
    torso_up: tuple
    """The torso's upright axis (3,), a unit vector."""
    base_velocity: tuple
    """Linear velocity [m/s] (3,) of the root link (the right foot), for the divergence check."""
    foot_forces: list
    """Normal ground force on the right and the left foot [N]."""
    cop: np.ndarray | None
    """Measured ZMP: the normal-force weighted mean of the foot contact points, world (x, y) [m];
    None when no foot presses on the ground."""
    ground_contact: bool
    """A link other than a foot touches the ground."""
    feet: tuple
    """Per foot (0 right, 1 left): (position (3,), quaternion (x, y, z, w)) of a frame fixed to it."""
    sole_corners_in_feet: tuple
    """Per foot: its sole corners [m] in that frame, a list of (x, y, z)."""

    def sole_corners_xy(self, i: int) -> list:
        """The world (x, y) [m] of foot i's sole corners (0 right, 1 left), a list of pairs."""
        (px, py, _), (x, y, z, w) = self.feet[i]
        r00, r01, r02 = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
        r10, r11, r12 = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
        return [(px + r00 * a + r01 * b + r02 * c, py + r10 * a + r11 * b + r12 * c)
                for a, b, c in self.sole_corners_in_feet[i]]


class Simulation(ABC):
    """One world with one robot (the interface of every physics backend).

    Attributes: ``robot`` (the description), ``timestep`` (physics step [s]) and ``torque_limits``
    [N m] (n,).
    """

    robot = None
    timestep: float = 0.0
    torque_limits: np.ndarray
    engine_reset: bool = False
    """The engine itself reset the simulation since the previous read (MuJoCo does, on a non-finite or
    huge state, acceleration or velocity — its BADQACC, BADQPOS, BADQVEL warnings —, and carries on from
    its model's initial state); the envs end such an episode as diverged. Set by :meth:`read`."""

    @abstractmethod
    def reset(self, q, qd, root_pose, root_velocity=None) -> None:
        """Restore the loaded world, then place the robot: joints q [rad], qd [rad/s], the world pose
        (4, 4) of the root link (the right foot) and optionally its twist (v of the link origin [m/s],
        w [rad/s])."""

    @abstractmethod
    def step(self, torques, external=None) -> np.ndarray:
        """One physics step with joint torques [N m] clipped to the limits (and a world force [N] (3,) on
        the torso's centre of mass, if ``external``); returns the torques applied."""

    @abstractmethod
    def step_pd(self, bias, gains, external=None) -> np.ndarray:
        """len(bias) physics steps of tau_k = clip(bias_k - [Kp | Kd] [q; qd]) evaluated at every step
        (``gains`` (n, 2n) or one per step (k, n, 2n)), with ``external`` (k, 3) world forces [N] on the
        torso's centre of mass (or None); returns the applied torques (k, n)."""

    @abstractmethod
    def set_mass_scales(self, scales) -> None:
        """Each link's mass and inertia = nominal x ``scales`` (n_links,) (until changed again)."""

    @abstractmethod
    def set_com_offsets(self, offsets) -> None:
        """Each link's centre of mass moved by ``offsets`` (n_links, 3) [m] in its frame."""

    @abstractmethod
    def set_friction_scale(self, scale: float) -> None:
        """The soles' friction coefficient with the ground = nominal x ``scale``."""

    @abstractmethod
    def set_torque_limit_scales(self, scales) -> None:
        """The joints' torque limits (clipping) = nominal x ``scales`` (n,)."""

    @abstractmethod
    def total_mass(self) -> float:
        """The simulated robot's mass [kg]."""

    @abstractmethod
    def read(self) -> SimFrame:
        """Everything a control step reads, in one pass."""

    @abstractmethod
    def foot_pose(self, foot: int) -> np.ndarray:
        """World pose (4, 4) of foot ``foot``'s link frame (0 right: R0, 1 left: R_n), at the last read."""

    @abstractmethod
    def hip_centre(self) -> np.ndarray:
        """World position of the hip centre [m] (3,)."""

    @abstractmethod
    def render(self, width: int, height: int, target, distance: float, yaw: float = 60.0,
               pitch: float = -15.0) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 of a camera at ``distance`` [m] from ``target`` (3,)
        [m], turned by ``yaw`` and ``pitch`` [deg]."""

    @abstractmethod
    def close(self) -> None:
        """Release the engine's resources (idempotent)."""


def make_simulation(config, robot, terrain=None, gui: bool = False) -> Simulation:
    """The backend of a :class:`~biped_envs.config.SimConfig` (its ``engine``) for ``robot`` on
    ``terrain`` (None: a flat ground); ``gui``: PyBullet's window (``render_mode="human"``). An engine's
    module is imported only when it is asked for."""
    if config.engine == "mujoco":
        if gui:
            raise ValueError("render_mode='human' is PyBullet's window; with engine='mujoco' use "
                             "render_mode='rgb_array'")
        from .mujoco_sim import MujocoSim

        return MujocoSim(robot, config.timestep, friction_combination=config.friction_combination,
                         terrain=terrain)
    if config.engine != "pybullet":
        raise ValueError(f"engine must be 'pybullet' or 'mujoco', got {config.engine!r}")
    from .sim import BulletSim

    return BulletSim(robot, config.timestep, gui=gui, friction_combination=config.friction_combination,
                     terrain=terrain)
