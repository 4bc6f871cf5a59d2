"""The joint control of the envs and of the experts: the PD gain schedule and the three control laws.

A PD that acts on accelerations is what lets the references walk in physics (measured, see the expert
report): the gain matrices are Kp = w^2 M and Kd = 2 zeta w M, with M the joint-space inertia with the
reference's stance foot held, at the reference configuration, tabulated per control step of the half
step and switched with the stance leg (:class:`GainSchedule`). Every joint error then decays at the
bandwidth w whatever inertia it moves, and the explicit update is stable at the physics step
(2 zeta w dt << 2), which per-joint gains from the diagonal of M are not (the light links' coupled modes
chatter). The loaded foot's ankle — the centre-of-pressure actuator — keeps an uncoupled compliant PD
(``stance_ankle_gain`` x its diagonal gains) on top of the planned torque, so feedback does not tip
the foot.

In the air (``airborne_gains``): when the feet's measured normal forces at a control step's start sum
to less than AIRBORNE of the weight — a foot rocking off its edge, a bounce, a late landing, the first
step after a reset (PyBullet has no contact forces before a step) — ``free`` (v2's residual control)
uses the free-floating gains (M the joint block's Schur complement: no foot held); ``stance`` (v1) keeps the
planned stance foot's. Gains sized for moving the whole robot about a foot that has left the ground
drive the light links that then move instead unstable at the 1 ms physics step: the stance foot rocks
from toe to heel, leaves the ground and the robot falls (planar7's experts from noisy starts: optimal 17,
LIPM 19, cubic 12 of 20 with ``stance``; 20, 20, 19 with ``free``; 20 of 20 at a 0.25 ms physics step
with ``stance``). In ``pd`` control an action is a joint target and the law's gains say what it
means: a switch in the air changed it, and the pipeline's behaviour-cloned students (pd control) fell
(SPEJBL: 12.1 half steps without a fall with ``stance``, 1.7-2.3 with ``free``; measured), so pd and
torque control keep ``stance`` unless told.

A foot turning about its heel or toe (walking patterns 2 and 3, ``turning_foot_gains``): ``pivot``
(v2) roots the gains at that edge where exactly one foot turns — M is the held model's less the
turn's share, D_qq - D_qs D_sq / D_ss for the base twist s of a unit turn (the gait's
``pivot_twists``): gains sized for the held foot's larger inertia tipped the foot onto its edge in the
next single support (planar7's pattern 3: 20 half steps pivoting, and 20 of 20 from noisy starts; held,
18 of 20, and from the cycle's start 4.9 or 20 by the CPU's last bits: a marginal fall). ``held`` (v1)
keeps the foot held flat. Where both feet turn at once (pattern 2) the chain closes through two edges
and the held gains are kept (measured better: SPEJBL's pattern 2 walks).

The laws, per control mode (:class:`ControlLaw`), all evaluated at every physics substep:

| mode | joint torque |
|---|---|
| ``torque`` | a * tau_max |
| ``pd`` | PD towards q_des = mid-range + a * half-range of the joint limits, qd_des = 0 |
| ``residual`` | PD towards q_ref(t) + a * residual_scale, qd_ref(t), plus the planned torques when ``feedforward`` |

The expert (:mod:`biped_envs.experts`) inverts these laws with the same schedule.
"""
from __future__ import annotations

import numpy as np

from reference.dynamics import mass_matrix

from .config import ControlConfig
from .gait_tables import gait_table

AIRBORNE = 0.05
"""[1, of the robot's weight m g] below this total normal force on the feet, the robot is in the air
(``airborne_gains``)."""


def stance_ankle_joints(robot) -> tuple:
    """The ankle joints (indices) of the right and of the left leg (their roles in the description)."""
    return robot.ankle_joints(0), robot.ankle_joints(1)


def _pivoting(D, twist, turns) -> np.ndarray:
    """The joints' inertia (K, n, n) of the model (K, 6+n, 6+n) rooted at a foot that, where ``turns``
    (K,), turns freely about an edge with the base twist ``twist`` (K, 6) per unit rate: the Schur
    complement of that one passive coordinate, D_qq - D_qs D_sq / D_ss (D_qq, the foot held, elsewhere)."""
    M = D[:, 6:, 6:].copy()
    if np.any(turns):
        s, Dk = twist[turns], D[turns]
        coupling = np.einsum("kqb,kb->kq", Dk[:, 6:, :6], s)  # D_qs (K, n)
        inertia = np.einsum("ka,kab,kb->k", s, Dk[:, :6, :6], s)  # D_ss (K,)
        M[turns] -= coupling[:, :, None] * coupling[:, None, :] / inertia[:, None, None]
    return M


class GainSchedule:
    """The PD gain matrices [Kp | Kd] (n, 2n) over one cycle of a reference gait.

    Rows: one per control step of a half step, at its start, for the right stance, then the same for the
    left stance (physical joint order); one such block per distinct half step of the gait (``gait.pieces``:
    a cyclic gait has one, a speed ladder one per gait and transition of its library). In a finite double
    support (the LIPM and cubic gaits) the gains are blended with those rooted at the rear foot by its
    planned share of the load: gains that treat a barely loaded front foot as the robot's root drive its
    light leg unstable.

    Args:
        robot, gait: the robot and its reference gait.
        frequency: w [rad/s]. damping: zeta. stance_ankle_gain: the loaded ankle's fraction of its
        diagonal gains. control_timestep: [s], the rows' spacing. pivoting: a foot that turns about its
        heel or toe (the gait's ``pivot_twists``) is a free pivot of the rooted model, not held flat.
    """

    def __init__(self, robot, gait, frequency: float, damping: float, stance_ankle_gain: float,
                 control_timestep: float, pivoting: bool = True):
        self.robot, self.gait = robot, gait
        self.frequency, self.damping = float(frequency), float(damping)
        self.rows_per_half_step = max(int(np.ceil(gait.half_period / control_timestep)), 2)
        self.pivoting = bool(pivoting)
        self._key = (self.frequency, self.damping, float(stance_ankle_gain), float(control_timestep))
        self._stance_ankle_gain = float(stance_ankle_gain)
        self._free = None
        self.table = gait_table(gait, ("gains",) + self._key + (self.pivoting,),
                                lambda: self._over_pieces(self._build_piece))
        """(2 K P, n, 2n) [N m/rad | N m s/rad], planned rooting, for each of the gait's P pieces: rows
        0..K-1 the right stance's, K..2K-1 the left's."""

    @property
    def free(self) -> np.ndarray:
        """(2 K P, n, 2n): the free-floating gains of each row (no foot held, neither ankle compliant), for
        ``airborne_gains="free"`` (made on first use, cached)."""
        if self._free is None:
            self._free = gait_table(self.gait, ("free gains",) + self._key,
                                    lambda: self._over_pieces(self._build_free_piece))
        return self._free

    def _table_of(self, M, compliant_leg):
        """Kp = w^2 M, Kd = 2 zeta w M (rows, n, 2n); the ankle(s) of ``compliant_leg`` (0 right, 1 left,
        None: neither) keep a compliant, uncoupled PD of their own (module docstring)."""
        n, w, zeta = self.robot.n_joints, self.frequency, self.damping
        t = np.concatenate([w ** 2 * M, 2 * zeta * w * M], axis=2)
        if compliant_leg is not None:
            for j in stance_ankle_joints(self.robot)[compliant_leg]:
                kp, kd = t[:, j, j].copy(), t[:, j, n + j].copy()
                t[:, j, :] = 0.0
                t[:, j, j], t[:, j, n + j] = self._stance_ankle_gain * kp, self._stance_ankle_gain * kd
        return t

    def _over_pieces(self, build_piece) -> np.ndarray:
        """``build_piece(piece)``'s rows for each of the gait's pieces, in order, as one read-only table."""
        table = np.concatenate([build_piece(piece) for piece in self.gait.pieces])
        table.setflags(write=False)
        return table

    def _build_free_piece(self, gait) -> np.ndarray:
        robot = self.robot
        count = self.rows_per_half_step
        q_stance, _, _ = gait.half_step(gait.half_period * np.arange(count) / count)
        E = np.asarray(robot.leg_exchange, dtype=float)
        D = mass_matrix(robot, q_stance)  # floating base at the stance foot (stance convention)
        # the joints' inertia with no foot held: the Schur complement of the base block
        M_free = D[:, 6:, 6:] - D[:, 6:, :6] @ np.linalg.solve(D[:, :6, :6], D[:, :6, 6:])
        return np.concatenate([self._table_of(M_free, None), self._table_of(E @ M_free @ E.T, None)])

    def _build_piece(self, gait) -> np.ndarray:
        """The rows (2 K, n, 2n) of one half step ``gait`` (one of the gait's pieces)."""
        robot = self.robot
        count = self.rows_per_half_step
        t_step = gait.half_period * np.arange(count) / count  # [s] into the half step
        q_stance, _, _ = gait.half_step(t_step)
        E = np.asarray(robot.leg_exchange, dtype=float)
        twists = None
        if self.pivoting:
            # one foot turning about an edge while the other is flat (pattern 3): rooted at the edge, the
            # turn a free coordinate; when both turn at once (pattern 2) the chain closes through two
            # edges, which neither one-pivot model is, and the held gains walked where they fell
            # (SPEJBL's pattern 2: 20 half steps held, 3.7 with one pivot each; measured)
            front, front_turns, rear, rear_turns = gait.pivot_twists(t_step)
            twists = (front, front_turns & ~rear_turns, rear, rear_turns & ~front_turns)
        D = mass_matrix(robot, q_stance)  # rooted at the stance foot (stance convention)
        M_front = D[:, 6:, 6:] if twists is None else _pivoting(D, twists[0], twists[1])
        # in a finite double support the rear foot carries part of the robot: rooted at it (E q is the
        # same configuration with the legs' roles swapped), blended by its planned share of the load
        rear = gait.rear_foot_share(t_step)
        table_of = self._table_of
        right, left = table_of(M_front, 0), table_of(E @ M_front @ E.T, 1)
        if np.any(rear > 0):  # (none for an instantaneous double support: no second mass matrix)
            D_rear = mass_matrix(robot, q_stance @ E.T)
            M_rear = E @ (D_rear[:, 6:, 6:] if twists is None else _pivoting(D_rear, twists[2], twists[3])) @ E.T
            w = rear[:, None, None]
            right = (1 - w) * right + w * table_of(M_rear, 1)
            left = (1 - w) * left + w * table_of(E @ M_rear @ E.T, 0)
        return np.concatenate([right, left])

    def rows(self, times) -> np.ndarray:
        """Row of the table in force at each reference time [s]: the latest row of the same half step."""
        k, t_step = self.gait.split(times)
        count = self.rows_per_half_step
        row = np.minimum((t_step / self.gait.half_period * count).astype(np.int64), count - 1)
        return 2 * count * self.gait.piece_of(k) + np.where(k % 2 == 1, count + row, row)

    def at(self, t) -> np.ndarray:
        """[Kp | Kd] (n, 2n) in force at reference time t [s]."""
        return self.table[int(self.rows(np.array([float(t)]))[0])]


class ControlLaw:
    """An env's control mode: action in [-1, 1]^n -> the torques of each physics substep.

    Args:
        robot, gait: the robot and its reference gait.
        config: the :class:`~biped_envs.config.ControlConfig`.
        control_timestep: [s] (the gain schedule's row spacing).
    """

    def __init__(self, robot, gait, config: ControlConfig, control_timestep: float):
        self.robot, self.config, self.mode = robot, config, config.mode
        self.schedule = GainSchedule(robot, gait, config.pd_frequency, config.pd_damping,
                                     config.stance_ankle_gain, control_timestep,
                                     pivoting=config.turning_foot_gains == "pivot")
        self.torque_limits = np.asarray(robot.torque_limits, dtype=float)
        if config.pd_center == "nominal":
            self.pd_center, self.pd_half_range = nominal_pose(gait), np.full(robot.n_joints, config.pd_scale)
        else:
            self.pd_center = 0.5 * (robot.upper_limits + robot.lower_limits)
            self.pd_half_range = 0.5 * (robot.upper_limits - robot.lower_limits)
        self.uses_feedforward = self.mode == "residual" and config.feedforward
        """The law adds the planned torques (the reference track must serve them)."""
        airborne = config.airborne_gains or ("free" if self.mode == "residual" else "stance")
        self.free_when_airborne = airborne == "free"
        """The free-floating gains when the feet carry less than AIRBORNE (module docstring)."""

    # ------------------------------------------------------------------ forward: action -> torques
    def run(self, sim, action, rows, q_refs, qd_refs, tau_refs, gain_scale=None, external=None,
            foot_loads=None) -> np.ndarray:
        """Run one action over the k physics substeps of a control step on ``sim``.

        ``q_refs``, ``qd_refs`` (k, n): the reference at each substep; ``rows``: the gain-schedule row of
        each substep (None in torque mode); ``tau_refs`` (k, n) the planned torques (or None);
        ``gain_scale`` (n,): each joint's PD gains x this (randomised gains); ``external`` (k, 3): world
        forces [N] on the torso at each substep (pushes); ``foot_loads`` (right, left) [m g]: the feet's
        normal forces at the step's start (``airborne_gains``). Returns the applied torques (k, n)."""
        if self.mode == "torque":
            taus = np.empty((len(q_refs), self.robot.n_joints))
            command = action * self.torque_limits  # the robot's limits: motor strength clips, not scales
            for k in range(len(q_refs)):
                taus[k] = sim.step(command, None if external is None else external[k])
            return taus
        G = self.gains(rows, foot_loads)
        if gain_scale is not None:
            G = G * (gain_scale[:, None] if G.ndim == 2 else gain_scale[None, :, None])
        # tau = Kp (q_target - q) + Kd (qd_target - qd) = bias_k - G_k [q; qd], bias_k per substep
        if self.mode == "pd":
            targets = np.concatenate([self.pd_target(action), np.zeros(self.robot.n_joints)])
            bias = np.broadcast_to(G @ targets, (len(rows), self.robot.n_joints))  # one per substep
        else:
            targets = np.concatenate([q_refs + self.config.residual_scale * action, qd_refs], axis=1)
            bias = targets @ G.T if G.ndim == 2 else np.einsum("kij,kj->ki", G, targets)
            if self.uses_feedforward:
                bias = bias + tau_refs
        return sim.step_pd(bias, G, external)

    def gains(self, rows, foot_loads=None) -> np.ndarray:
        """[Kp | Kd] of the substeps' gain rows (k,): one matrix (n, 2n), unless the stance leg changes
        within the step (k, n, 2n); free-floating when ``airborne_gains="free"`` and the feet's loads
        ``foot_loads`` (right, left) [m g] sum to less than :data:`AIRBORNE` (NaN loads too)."""
        table = self.schedule.free if self.airborne(foot_loads) else self.schedule.table
        return table[rows[0]] if rows[0] == rows[-1] else table[rows]

    def airborne(self, foot_loads) -> bool:
        """Whether this law's step with the feet's loads ``foot_loads`` (right, left) [m g] uses the
        free-floating gains: ``airborne_gains="free"`` and the loads sum to less than :data:`AIRBORNE`
        (NaN loads too)."""
        if not self.free_when_airborne:
            return False
        if foot_loads is None:
            raise ValueError("airborne_gains='free' needs foot_loads (right, left) [m g]")
        return not float(foot_loads[0]) + float(foot_loads[1]) >= AIRBORNE

    def pd_target(self, action) -> np.ndarray:
        """``pd`` mode: the joint target [rad] of an action, centre + a * half-range (``pd_center``:
        mid-range and half the joint range, or the nominal pose and ``pd_scale``)."""
        return self.pd_center + action * self.pd_half_range

    # ------------------------------------------------------------------ inverse: what an action must be
    def pd_action(self, q_des) -> np.ndarray:
        """``pd`` mode: the (unclipped) action whose joint target is q_des [rad]."""
        return (q_des - self.pd_center) / self.pd_half_range

    def torque_action(self, tau) -> np.ndarray:
        """``torque`` mode: the (unclipped) action of joint torques tau [N m]."""
        return tau / self.robot.torque_limits


def nominal_pose(gait) -> np.ndarray:
    """q_nominal (n,) [rad]: the reference's mean configuration over its cycle, physical joint order —
    both legs' mean of the half step and its mirror (a speed ladder's: its first, slowest, piece's)."""
    piece = gait.pieces[0]
    t_step = piece.half_period * (np.arange(200) + 0.5) / 200
    q = piece.half_step(t_step)[0]
    E = np.asarray(gait.robot.leg_exchange, dtype=float)
    return 0.5 * (q.mean(axis=0) + E @ q.mean(axis=0))
