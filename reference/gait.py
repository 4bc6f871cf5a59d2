"""The reference-gait interface: what every planner returns and every env and expert consumes.

A cyclic gait alternates half steps: right foot in stance, then the left foot, each of duration
``half_period`` = single support + double support (the optimal gait's double support is instantaneous).
Within a half step the planner works in the *stance convention* of the dynamics (link 0 is the stance
foot); :meth:`ReferenceGait.sample` returns the *physical* joint values in ``robot.joint_names`` order:
for the left-stance half steps the stance-convention values are mapped through E (Tlalolini eq 23), so
``q_physical = E q_stance`` — the same E maps torques and velocities.

Times are seconds from the start of the cycle (t = 0: the right foot has just landed); every method is
vectorised over ``t`` and periodic. Within half step k (:meth:`ReferenceGait.split`), ``t_step`` is the
time since the start of that half step [s], in [0, half_period). (``tau`` names torques only.) World
frame: z up, x forward (the walking direction, i.e. the direction of the stride), y left; the first
right footprint's toe at the origin.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from .dynamics import inverse_dynamics
from .kinematics import forward_kinematics
from .spatial import inverse_transform, rot_z
from .validation import check_array

RIGHT, LEFT = 0, 1
"""Stance-leg codes returned by :meth:`ReferenceGait.stance_leg`."""
SWITCH_TOLERANCE = 1e-9
"""[s] a time this close below the end of a half step is the next half step's start (t0 + i dt rarely
lands on a switch exactly)."""


class ReferenceGait(ABC):
    """Base class of every planner's gait. Subclasses implement :meth:`half_step` and the attributes."""

    robot = None
    planner: str = ""
    """Name of the planner that made the gait ("optimal", "lipm", "cubic")."""

    # ----------------------------------------------------------------- timing
    @property
    @abstractmethod
    def single_support_duration(self) -> float:
        """[s]"""

    @property
    def double_support_duration(self) -> float:
        """[s] (0: instantaneous double support)."""
        return 0.0

    @property
    def half_period(self) -> float:
        """Duration of one half step (one step) [s]."""
        return self.single_support_duration + self.double_support_duration

    @property
    def period(self) -> float:
        """Duration of the cycle: two half steps [s]."""
        return 2.0 * self.half_period

    @property
    @abstractmethod
    def step_length(self) -> float:
        """d: forward distance between successive footprints [m]."""

    @property
    def speed(self) -> float:
        """Mean forward speed d / half_period [m/s]."""
        return self.step_length / self.half_period

    # ----------------------------------------------------------------- the planner's half step
    @abstractmethod
    def half_step(self, t_step):
        """q [rad], qd [rad/s], qdd [rad/s^2] (..., n) in the stance convention at t_step (...) [s], the
        time since the start of the half step, in [0, half_period)."""

    def half_step_dynamics(self, t_step):
        """Planned torques (..., n) [N m] and ground wrench (..., 6 or 3) [N, N m] in the stance convention
        at half-step times t_step (...) [s].

        By default the Newton-Euler inverse dynamics (Tlalolini section 2.3) of the half step's joint
        motion with the stance foot flat on the ground — exact for single support; a planner with a
        finite double support, where the feet share the load, overrides it.
        """
        q, qd, qdd = self.half_step(t_step)
        n = self.robot.n_joints
        torques, wrench = inverse_dynamics(self.robot, q.reshape(-1, n), qd.reshape(-1, n), qdd.reshape(-1, n))
        shape = np.shape(t_step)
        return torques.reshape(shape + (n,)), wrench.reshape(shape + wrench.shape[-1:])

    def rear_foot_share(self, t_step) -> np.ndarray:
        """Share in [0, 1] of the planned total ground force carried by the rear (swing-convention) foot
        at half-step times t_step [s]: 0 outside a finite double support."""
        return np.zeros(np.shape(t_step))

    def pivot_twists(self, t_step):
        """(front, front_turns, rear, rear_turns): the base twists [v; w] (K, 6) of R0 per unit rate of the
        stance foot turning about its heel and of the rear foot about its toe, and the masks (K,) of the
        half-step times t_step [s] at which each turns. Here the feet stay flat: no turns (a planner
        whose feet turn overrides it)."""
        K = np.size(t_step)
        return np.zeros((K, 6)), np.zeros(K, bool), np.zeros((K, 6)), np.zeros(K, bool)

    # ----------------------------------------------------------------- the distinct half steps
    # A cyclic gait repeats one half step; a reference that changes speed (reference.optimal.ladder)
    # walks several. Tables made per half step (PD gains, planned torques) are made per piece.
    @property
    def pieces(self) -> tuple:
        """The distinct half steps the gait walks, each with ``half_step``, ``half_step_dynamics``,
        ``rear_foot_share``, ``pivot_twists``, ``end_configuration``, ``half_period``, ``step_length`` and
        ``speed``: a cyclic gait's is itself."""
        return (self,)

    def piece_of(self, k) -> np.ndarray:
        """Index into :attr:`pieces` of each half step k (int64, k.shape): 0 for a cyclic gait."""
        return np.zeros(np.shape(k), np.int64)

    @property
    def periodic(self) -> bool:
        """Whether every cycle is the same (t and t + period alike)."""
        return True

    @property
    def tables_owner(self):
        """The object whose lifetime keys tables made of :attr:`pieces` (the envs' gain and torque
        tables): the gait itself, or what it shares its pieces with."""
        return self

    # ----------------------------------------------------------------- sampling
    def split(self, t):
        """(k, t_step) for cycle times t [s]: the half step k (int64, t.shape; even k: right stance) and
        t_step [s], the time since the start of half step k, in [0, half_period)."""
        t = check_array(t, "t")
        k = np.floor(t / self.half_period)
        t_step = t - k * self.half_period
        # rounding can put t_step at (or a hair below) half_period: that instant belongs to the next half
        # step — times within 1 ns of a switch are the switch (t0 + i dt rarely lands on it exactly)
        wrap = t_step >= self.half_period - SWITCH_TOLERANCE
        k = np.where(wrap, k + 1, k)
        t_step = np.where(wrap, 0.0, t_step)
        return k.astype(np.int64), t_step

    def half_step_index(self, t: float) -> int:
        """:meth:`split`'s half step k of one time t [s], in scalar arithmetic (an env's every step)."""
        Ts = self.half_period
        k = math.floor(t / Ts)
        return k + 1 if t - k * Ts >= Ts - SWITCH_TOLERANCE else k

    def stance_leg(self, t) -> np.ndarray:
        """RIGHT (0) or LEFT (1) for each time."""
        k, _ = self.split(t)
        return (k % 2).astype(np.int64)

    def phase(self, t) -> np.ndarray:
        """Position in the cycle, in [0, 1)."""
        t = check_array(t, "t")
        return np.mod(t / self.period, 1.0)

    def in_double_support(self, t) -> np.ndarray:
        """True during the (finite) double-support phase at the start of each half step."""
        _, t_step = self.split(t)
        return t_step < self.double_support_duration

    def to_physical(self, leg, *arrays):
        """Stance-convention joint arrays (..., n) (q, rates, accelerations, torques) in the physical joint
        order, for the stance ``leg`` (...) of each row (RIGHT, LEFT, e.g. ``k % 2`` of :meth:`split`):
        unchanged in right stance, E a in left stance (Tlalolini eq 23). Returns a tuple, one per array."""
        E = np.asarray(self.robot.leg_exchange)
        left = (np.asarray(leg) == LEFT)[..., None]
        return tuple(np.where(left, a @ E.T, a) for a in arrays)

    def sample(self, t):
        """q [rad], qd [rad/s], qdd [rad/s^2] at times t, shape t.shape + (n,), physical joint order."""
        k, t_step = self.split(t)
        q, qd, qdd = self.half_step(t_step)
        return self.to_physical(k % 2, q, qd, qdd)

    def torques(self, t):
        """Planned joint torques [N m], t.shape + (n,), physical joint order."""
        k, t_step = self.split(t)
        return self.to_physical(k % 2, self.half_step_dynamics(t_step)[0])[0]

    def ground_wrench(self, t):
        """Planned ground wrench on the stance foot (..., 6), at its toe, in its stance-convention frame
        (x up, y outward, z forward)."""
        _, t_step = self.split(t)
        return self.half_step_dynamics(t_step)[1]

    def zmp_in_sole(self, t):
        """Planned CoP (..., 3) = (0, y, z) in the stance foot's frame (y outward, z forward); NaN where the
        stance foot carries (almost) nothing — below 0.1 % of the robot's weight, at the start of a
        finite double support — and has no CoP."""
        w = self.ground_wrench(t)
        out = np.zeros(w.shape[:-1] + (3,))
        loaded = w[..., 0] > 1e-3 * self.robot.total_mass * 9.81
        fx = np.where(loaded, w[..., 0], 1.0)
        out[..., 2] = np.where(loaded, w[..., 2 if w.shape[-1] == 3 else 4] / fx, np.nan)  # planar (Fx, Fz, My) or 6-D
        if not self.robot.planar:
            out[..., 1] = np.where(loaded, -w[..., 5] / fx, np.nan)
        return out

    # ----------------------------------------------------------------- placement in the world
    def _footprint_transforms(self):
        """(T_w0, A, G): the first right footprint, right->left footprint, right->next right footprint."""
        cached = getattr(self, "_footprints_cache", None)
        if cached is None:
            cached = self._compute_footprint_transforms()
            self._footprints_cache = cached
        return cached

    def _compute_footprint_transforms(self, qT=None):
        """``qT``: the half step's end configuration with both feet flat (default: end_configuration())."""
        robot = self.robot
        W = np.eye(4)
        W[:3, :3] = robot.world_from_base
        qT = self.end_configuration() if qT is None else np.asarray(qT, dtype=float)
        A, B = landing_transforms(robot, qT)
        G = A @ inverse_transform(B)
        # the world x axis is the walking direction: the direction of the stride G (a swing-foot yaw
        # makes it slightly oblique to the first foot's z0)
        stride = W[:3, :3] @ G[:3, 3]
        heading = np.arctan2(stride[1], stride[0])
        turn = np.eye(4)
        turn[:3, :3] = rot_z(-heading)
        return turn @ W, A, G

    def end_configuration(self):
        """q at the end of the half step, in the stance convention (= E q(0) for a cyclic gait)."""
        return np.asarray(self.robot.leg_exchange) @ self.half_step(np.array(0.0))[0]

    def footprint(self, k):
        """World pose (4, 4) of the stance foot's toe frame in half step k: R0 of the right foot for
        even k, the left foot's tip frame R_{n+1} (x down) for odd k."""
        W, A, G = self._footprint_transforms()
        k = int(k)
        T = W @ np.linalg.matrix_power(G, k // 2)
        return T @ A if k % 2 else T

    def root_pose(self, t, q=None):
        """World pose (..., 4, 4) of the URDF root link (the right foot) when the stance foot stays flat
        on its footprint — the pose to place the simulated robot at time t. ``q``: the gait's
        configurations at t (``sample(t)[0]``) when the caller has them already."""
        k, _ = self.split(t)
        q = self.sample(t)[0] if q is None else np.asarray(q, dtype=float)
        flat_k, flat_q = np.ravel(k), q.reshape(-1, self.robot.n_joints)
        halves, where = np.unique(flat_k, return_inverse=True)
        out = np.array([self.footprint(j) for j in halves])[where.ravel()]  # each half step's stance footprint
        left = flat_k % 2 == 1
        if np.any(left):
            # left stance: the root sits where the left foot's tip frame is on its footprint
            tip = self.robot.swing_foot_frame
            tips = forward_kinematics(self.robot, flat_q[left])[:, -1] @ tip
            out[left] = out[left] @ inverse_transform(tips)
        return out.reshape(np.shape(k) + (4, 4))

    # ----------------------------------------------------------------- persistence
    @abstractmethod
    def save(self, path) -> None:
        """Write the gait with its robot and planner settings to ``path``."""


def landing_transforms(robot, qT):
    """(A, B) (4, 4): the swing foot's tip frame in the stance foot's R0 when a half step ends in ``qT``
    (stance convention, both feet flat), in the configuration of a right-stance half step (A: where the
    left foot lands from the right one) and of a left-stance one, E qT (B: the left foot's in the right
    R0 as the right foot lands: the next right footprint is the left one's times B^-1)."""
    tip = robot.swing_foot_frame
    A = forward_kinematics(robot, qT)[-1] @ tip
    B = forward_kinematics(robot, np.asarray(robot.leg_exchange) @ qT)[-1] @ tip
    return A, B
