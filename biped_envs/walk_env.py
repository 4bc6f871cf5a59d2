"""Gymnasium environments in which a biped tracks a planner's reference gait in PyBullet."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import gymnasium as gym
import numpy as np
import pybullet as pb
from gymnasium import spaces

from reference.dynamics import mass_matrix
from reference.gait import ReferenceGait
from reference.kinematics import swing_foot_pose
from reference.robots import get_robot

from .contact import foot_contact, support_polygon_points, zmp_margin
from .gaits import reference_gait, solved_gait
from .reference_track import ReferenceTrack
from .sim import BipedSim


@dataclass
class RewardWeights:
    """Weights of the named reward terms (each a ``gym.make`` keyword of the same name)."""

    tracking_joint_position: float = 0.5
    """reward_tracking_joint_position = exp(-scale ||q - q_ref||^2 / n), DeepMimic-style."""
    tracking_joint_velocity: float = 0.1
    """exp(-scale ||qd - qd_ref||^2 / n)."""
    tracking_torso: float = 0.2
    """exp(-scale (hip-height error^2 / l^2 + tilt^2)), l the leg length, tilt the angle between the
    torso's upright axis and the reference torso's."""
    progress: float = 0.3
    """exp(-((v - v_ref) / v_ref)^2): the hip centre's forward speed v against the reference's mean
    speed (rushing forward earns no more than standing still)."""
    alive: float = 0.2
    """Per control step while the episode goes on."""
    zmp_margin: float = 0.1
    """Signed distance of the measured ZMP to the support polygon's edge / sole length (-1 airborne)."""
    torque: float = 0.05
    """cost: mean_i (tau_i / tau_max,i)^2 over the step's physics substeps (the per-step form of J_r)."""


TRACKING_SCALES = {"q": 5.0, "qd": 0.1, "torso": 10.0}
"""Kernel scales of the tracking terms (1/rad^2, s^2/rad^2, 1)."""


class BipedWalkEnv(gym.Env):
    """A biped tracks a reference gait in PyBullet.

    ## Action
    ``Box(-1, 1, (n,))``, one entry per joint in ``robot.joint_names`` order, scaled by ``control``:

    | control | joint torque |
    |---|---|
    | ``"torque"`` | a * tau_max |
    | ``"pd"`` | PD towards q_des = mid-range + a * half-range of the joint limits |
    | ``"residual"`` | PD towards the reference q_ref(t) + a * ``residual_scale`` [rad], with qd_ref, plus the
    planned torques when ``feedforward`` (default; the planner's inverse dynamics — stance foot flat, or
    in a finite double support with the load shared with the rear foot) |

    The PD is evaluated every physics substep with gain matrices Kp = w^2 M, Kd = 2 zeta w M (w =
    ``pd_frequency``, zeta = ``pd_damping``), M the joint-space inertia with the reference's stance foot
    held, at the reference configuration (tabulated per control step of the half step, switched with the
    stance leg): every joint error decays at w whatever it moves, and the explicit update is stable. In a
    finite double support (the LIPM and cubic gaits) the gains are blended with those rooted at the rear
    foot by its planned share of the load: a barely loaded front foot is no root. The loaded foot's
    ankle, the centre-of-pressure actuator, keeps an uncoupled compliant PD (``stance_ankle_gain`` x its
    diagonal gains) on top of the planned torque, so that feedback does not tip the foot. With the
    zero action, residual control walks each robot along its reference (see :mod:`biped_envs.experts`).
    Torques are clipped to the robot's limits.

    ## Observation (float32)

    | entries | quantity | unit |
    |---|---|---|
    | n | joint positions q | rad |
    | n | joint velocities qd | rad/s |
    | 4 | torso orientation, quaternion (x, y, z, w), w >= 0 | 1 |
    | 3 | torso angular velocity (world axes) | rad/s |
    | 1 | hip-centre height | m |
    | 3 | hip-centre linear velocity (world) | m/s |
    | 2 | normal ground force on the right, left foot / (m g) | 1 |
    | 2 | gait phase (sin, cos) | 1 |
    | n | reference q at the next control step | rad |
    | n | reference qd at the next control step | rad/s |

    ## Rewards
    The weighted terms of :class:`RewardWeights`, in ``info["reward_terms"]``; the reward is exactly
    their sum (costs enter with a minus sign).

    Every entry has finite bounds in ``observation_space`` (joint speeds: 10x their limits); a value
    beyond them, or a non-finite one, ends the episode as diverged and is clipped into the space.

    ``info`` also holds the measured ZMP (``zmp``, world x, y [m] or None), the ``support_polygon``
    (k, 2) and ``zmp_margin`` [m] (for planar7 the forward one: its rig carries the roll moment),
    ``foot_forces`` [N], ``hip_centre`` [m], ``q_error`` (rms [rad]),
    ``torso_tilt`` [rad], ``torques`` (the last substep's [N m]), ``torque_square_integral`` (sum over
    the substeps of tau^T tau dt [N^2 m^2 s]) and the termination flags.

    ## Episode end
    ``terminated`` when the robot falls (hip height below ``fall_height`` x its reference, or torso
    tilt — the angle between its upright axis and the reference torso's — above ``fall_tilt``), a non-foot link touches the ground, or the simulation diverges
    (non-finite state, joint speed above 10x its limit, base speed above 10 m/s): ``info["fall"]``,
    ``info["ground_contact"]``, ``info["diverged"]`` say which. Truncation by ``TimeLimit``.

    ## Arguments
    ``robot`` (name), ``planner`` ("optimal", "lipm", "cubic" or a :class:`~reference.gait.ReferenceGait`,
    e.g. ``reference.lipm.plan("planar7", single_support=0.8)``), the optimal planner's parameters
    ``step_duration`` [s] and ``speed`` [m/s] (None: the shipped gait; otherwise the planner solves at
    construction, 3-30 s, cached per process; the LIPM and cubic planners take their own parameters
    through a planned gait), ``control``,
    ``sim_timestep`` [s], ``frame_skip`` (physics steps per action), ``reset_noise_scale`` (uniform joint
    noise [rad] and rate noise [rad/s] x this), ``reference_state_init`` (start at a random phase of the
    reference, on the control-step grid; the reset noise is redrawn if it would put the swing sole into
    the ground — except at the very start of a half step, where the swing sole is on it —, and the root is
    placed so that the stance foot lies still on its footprint), ``residual_scale`` [rad],
    ``pd_frequency`` [rad/s] (registered: 40 for the 3D robots, 20 for planar7), ``pd_damping``,
    ``stance_ankle_gain``, ``fall_height``,
    ``fall_tilt`` [rad], ``feedforward`` (add the planned torques in residual control), every
    :class:`RewardWeights` field, ``render_mode`` ("rgb_array", "human").

    ## Version history
    * v1: the planners "lipm" and "cubic" (finite double supports: the PD gains blended with those
      rooted at the rear foot, the feed-forward shared between the feet); the robot placed 1 um into
      the ground at a reset (``biped_envs.sim.CONTACT_SINK``: a resting rear sole had no contact in the
      first step); planar7's ``zmp_margin`` is the forward one (its rig carries the roll moment, so its
      lateral CoP is arbitrary). The optimal gaits' episodes are unchanged but for the 1 um placement.
    * v0: first version. Physics: PyBullet with the robot's own inertias, no link damping, contact
      ERP 0.01 and 150 solver iterations (a gentler penetration recovery: the default pops a landing
      foot back out), ground friction from the robot's paper.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 50}

    def __init__(self, robot: str = "spejbl", planner="optimal", control: str = "residual",
                 step_duration: float | None = None, speed: float | None = None,
                 sim_timestep: float = 0.001, frame_skip: int = 10, reset_noise_scale: float = 0.01,
                 reference_state_init: bool = True, residual_scale: float = 0.3, pd_frequency: float = 30.0,
                 pd_damping: float = 1.0, stance_ankle_gain: float = 0.05, fall_height: float = 0.6,
                 fall_tilt: float = 0.8, feedforward: bool = True,
                 render_mode: str | None = None, width: int = 320, height: int = 240, **reward_weights):
        self._init_kwargs = dict(robot=robot, planner=planner, control=control, step_duration=step_duration,
                                 speed=speed, sim_timestep=sim_timestep,
                                 frame_skip=frame_skip, reset_noise_scale=reset_noise_scale,
                                 reference_state_init=reference_state_init, residual_scale=residual_scale,
                                 pd_frequency=pd_frequency, pd_damping=pd_damping,
                                 stance_ankle_gain=stance_ankle_gain, fall_height=fall_height,
                                 fall_tilt=fall_tilt, feedforward=feedforward, render_mode=render_mode,
                                 width=width, height=height,
                                 **reward_weights)
        if control not in ("torque", "pd", "residual"):
            raise ValueError(f"control must be 'torque', 'pd' or 'residual', got {control!r}")
        if render_mode not in (None, "rgb_array", "human"):
            raise ValueError(f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}")
        if not (np.isfinite(sim_timestep) and 0 < sim_timestep <= 0.02):
            raise ValueError(f"sim_timestep must be in (0, 0.02] s, got {sim_timestep!r}")
        if int(frame_skip) != frame_skip or frame_skip < 1:
            raise ValueError(f"frame_skip must be a positive integer, got {frame_skip!r}")
        for name, value, low, high in (("residual_scale", residual_scale, 0.0, np.inf),
                                       ("reset_noise_scale", reset_noise_scale, 0.0, np.inf),
                                       ("fall_height", fall_height, 0.0, 1.0), ("fall_tilt", fall_tilt, 0.0, np.pi),
                                       ("pd_frequency", pd_frequency, 0.0, np.inf),
                                       ("pd_damping", pd_damping, 0.0, np.inf)):
            if not (np.isfinite(value) and low <= value <= high) or (name.startswith("pd_") and value <= 0):
                raise ValueError(f"{name} must be a number in [{low}, {high}]"
                                 f"{' and positive' if name.startswith('pd_') else ''}, got {value!r}")
        if not (np.isfinite(stance_ankle_gain) and 0.0 < stance_ankle_gain <= 1.0):
            raise ValueError(f"stance_ankle_gain must be in (0, 1], got {stance_ankle_gain!r}")
        if 2 * pd_damping * pd_frequency * sim_timestep > 0.5:
            raise ValueError(f"pd_frequency x pd_damping too high for sim_timestep {sim_timestep} s: 2 zeta w dt = "
                             f"{2 * pd_damping * pd_frequency * sim_timestep:.3g} must stay below 0.5 for a stable "
                             "explicit PD")
        names = {f.name for f in fields(RewardWeights)}
        unknown = set(reward_weights) - names
        if unknown:
            raise ValueError(f"unknown keyword(s) {sorted(unknown)}; reward weights are {sorted(names)}")
        self.weights = RewardWeights(**reward_weights)
        self.robot = get_robot(robot)
        if isinstance(planner, ReferenceGait):
            if planner.robot.name != self.robot.name:
                raise ValueError(f"planner gait is for {planner.robot.name!r}, not {self.robot.name!r}")
            if step_duration is not None or speed is not None:
                raise ValueError("step_duration and speed are planner parameters: give them with a planner name")
            self.gait = planner
        elif step_duration is None and speed is None:
            self.gait = reference_gait(self.robot.name, planner)
        else:
            self.gait = solved_gait(self.robot.name, planner, step_duration, speed)
        self.control, self.frame_skip = control, int(frame_skip)
        self.reset_noise_scale, self.reference_state_init = float(reset_noise_scale), bool(reference_state_init)
        self.residual_scale = float(residual_scale)
        self.fall_height, self.fall_tilt = float(fall_height), float(fall_tilt)
        self.feedforward = bool(feedforward)
        self.pd_frequency, self.pd_damping = float(pd_frequency), float(pd_damping)
        self.stance_ankle_gain = float(stance_ankle_gain)
        self.render_mode, self.width, self.height = render_mode, int(width), int(height)
        self.dt = sim_timestep * self.frame_skip
        self.sim = BipedSim(self.robot, sim_timestep, gui=(render_mode == "human"))
        self._nonfinite = False
        n = self.robot.n_joints
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self.obs_dim = 4 * n + 15
        r = self.robot
        vmax = 10 * r.velocity_limits  # the divergence threshold
        high = np.concatenate([np.full(n, 2 * np.pi), vmax, np.ones(4), np.full(3, 100.0), [10.0],
                               np.full(3, 20.0), np.full(2, 50.0), np.ones(2), np.full(n, 2 * np.pi), vmax])
        low = -high
        low[2 * n + 7] = -10.0
        low[2 * n + 11:2 * n + 13] = 0.0  # foot forces are non-negative
        self._obs_low, self._obs_high = low.astype(np.float32), high.astype(np.float32)
        self.observation_space = spaces.Box(self._obs_low, self._obs_high, (self.obs_dim,), np.float32)
        names = self.robot.joint_names
        self._stance_ankles = tuple([i for i, name in enumerate(names) if name.startswith(side) and "ankle" in name]
                                    for side in ("r_", "l_"))
        self._gains(pd_frequency, pd_damping, sim_timestep, stance_ankle_gain)
        self._leg = float(np.linalg.norm(self.robot.forward_kinematics(np.zeros(n))[self.robot.torso_link, :3, 3]))
        # the torso's upright axis in its own frame: x0 (vertical) in the standing pose
        R0 = self.robot.forward_kinematics(np.zeros(n))[self.robot.torso_link, :3, :3]
        self._torso_up = R0.T @ np.array([1.0, 0.0, 0.0])
        # the reference hip height and torso upright axis (world) over one cycle, tabulated about every
        # physics step on a uniform grid (the gait is periodic)
        times = np.linspace(0.0, self.gait.period, int(np.ceil(self.gait.period / sim_timestep)) + 1)
        self._table_step = times[1] - times[0]
        table = [_reference_torso(self, t, self.gait.sample(np.array([t]))[0][0]) for t in times]
        self._torso_table = np.array([[hip[2], *up] for hip, up in table])
        # the hip centre (midpoint of the hip joints) is fixed in the torso frame; so is its com
        frames = self.robot.forward_kinematics(np.zeros(n))
        k = self.robot.torso_link
        T_torso = frames[k]
        self._hip_in_torso = T_torso[:3, :3].T @ (0.5 * (frames[k, :3, 3] + frames[k + 1, :3, 3]) - T_torso[:3, 3])
        com = np.asarray(self.robot.links[k].com, dtype=float)
        # ... and in PyBullet's centre-of-mass frame of the torso (which the simulation reports)
        R_link_in_com = self.sim.frame_in_com(self.sim.link_id(k))[:3, :3]
        self._hip_in_torso_com = (R_link_in_com @ (self._hip_in_torso - com)).tolist()
        self._up_in_torso_com = (R_link_in_com @ self._torso_up).tolist()
        corners = np.asarray(self.robot.sole_corners(), dtype=float)
        tip = np.asarray(self.robot.swing_foot_frame, dtype=float)
        in_link = (corners, corners @ tip[:3, :3].T + tip[:3, 3])  # the sole corners in the right, left foot link
        self._sole_corners_in_foot_com = [
            (pts @ F[:3, :3].T + F[:3, 3]).tolist()
            for pts, F in zip(in_link, (self.sim.frame_in_com(link) for link in self.sim.foot_links))]
        self._inverse_torque_limits = 1.0 / np.asarray(self.robot.torque_limits, dtype=float)
        self._inverse_weight = 1.0 / (self.robot.total_mass * 9.81)
        self._reference_speed = max(float(self.gait.speed), 1e-6)  # [m/s], the progress term's target
        self._track = ReferenceTrack(self.gait, sim_timestep, torques=self.feedforward and control == "residual",
                                     extras={"torso": self._reference_torso_at, "gain_row": self._gain_rows})
        self._tick = 0
        self._reference_now, self._reference_next = None, None

    # ------------------------------------------------------------------ control
    def _gains(self, frequency, damping, dt, stance_ankle_gain):
        """The PD gain matrices over one cycle of the reference: (K, n, 2n) rows [Kp | Kd] at the
        phases k / K, with Kp = w^2 M, Kd = 2 zeta w M.

        M is the joint-space inertia matrix with the reference's stance foot held (the joint block of the
        dynamics core's mass matrix rooted at the stance foot, mapped through E for the left stance),
        at the reference configuration. The PD thus acts on accelerations, every joint error decaying at
        w whatever inertia it moves — the swing ankle moving its foot, the stance ankle the whole robot —
        and the explicit update stays stable at the physics step (2 zeta w dt << 2), which per-joint
        diagonal gains are not: with gains from the diagonal of M, the light links' coupled modes have
        eigenvalues of M^-1 Kd dt far above 2 and chatter.
        """
        gait, robot = self.gait, self.robot
        # one row per control step of a half step, at its start; rows K.. are the left stance's
        count = max(int(np.ceil(gait.half_period / self.dt)), 2)
        tau = gait.half_period * np.arange(count) / count
        q_stance, _, _ = gait.half_step(tau)
        E = np.asarray(robot.leg_exchange, dtype=float)
        M_front = mass_matrix(robot, q_stance)[:, 6:, 6:]  # rooted at the stance foot (stance convention)
        # in a finite double support the rear foot carries part of the robot: rooted at it (E q is the
        # same configuration with the legs' roles swapped), blended by its planned share of the load —
        # gains that treat a barely loaded front foot as the robot's root drive its light leg unstable
        rear = gait.rear_foot_share(tau)
        n = robot.n_joints

        def table_of(M, compliant_leg):
            t = np.concatenate([frequency ** 2 * M, 2 * damping * frequency * M], axis=2)
            # the loaded foot's ankle is the centre-of-pressure actuator: its torque must stay what the
            # sole can hold, which the planned (feed-forward) torque is; an inertia-weighted PD on it
            # would drive the whole robot through the foot and tip it. It keeps a compliant, uncoupled
            # PD of its own.
            for j in self._stance_ankles[compliant_leg]:
                kp, kd = t[:, j, j].copy(), t[:, j, n + j].copy()
                t[:, j, :] = 0.0
                t[:, j, j], t[:, j, n + j] = stance_ankle_gain * kp, stance_ankle_gain * kd
            return t

        right, left = table_of(M_front, 0), table_of(E @ M_front @ E.T, 1)
        if np.any(rear > 0):  # (none for an instantaneous double support: no second mass matrix)
            M_rear = E @ mass_matrix(robot, q_stance @ E.T)[:, 6:, 6:] @ E.T
            w = rear[:, None, None]
            right = (1 - w) * right + w * table_of(M_rear, 1)
            left = (1 - w) * left + w * table_of(E @ M_rear @ E.T, 0)
        table = np.concatenate([right, left])  # physical joint order: right stance, then left stance
        self._gain_table = table
        self._gain_rows_per_half = count

    def _gain_rows(self, times) -> np.ndarray:
        """Row of the gain table in force at each time: the latest row of the same half step."""
        k, tau = self.gait._split(times)
        count = self._gain_rows_per_half
        row = np.minimum((tau / self.gait.half_period * count).astype(np.int64), count - 1)
        return np.where(k % 2 == 1, count + row, row)

    def gains(self, t) -> np.ndarray:
        """The PD gain matrix [Kp | Kd] (n, 2n) [N m/rad, N m s/rad] in force at reference time t."""
        return self._gain_table[int(self._gain_rows(np.array([float(t)]))[0])]

    # ------------------------------------------------------------------ gym API
    @property
    def t(self) -> float:
        """Reference time now [s]."""
        return self._track.time(self._tick)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        gait = self.gait
        # a random phase on the control-step grid: control steps then start on half-step boundaries
        # whenever the half period is a whole number of them (the shipped gaits: 58 x 10 ms), so no
        # step mixes two stance legs (and two PD gain regimes)
        t0 = self.dt * float(self.np_random.integers(0, max(int(gait.period / self.dt), 1))) \
            if self.reference_state_init else 0.0
        self._track.start(t0)
        self._tick = 0
        # the reference now and at the first observation's "next control step"
        times = np.array([t0, self._track.time(self.frame_skip)])
        q_ref, qd_ref, _ = gait.sample(times)
        q, qd = self._perturbed(t0, q_ref[0], qd_ref[0])
        # the root's pose and twist that keep the *stance* foot flat and still on its footprint for the
        # perturbed q, qd (a finite difference along qd [s])
        # (the time advances too: a stance foot turning about its heel turns the root), within the half
        # step of t0: backwards when t0 + eps would be in the next one
        eps = 1e-6
        k = gait._split(np.array([t0, t0 + eps]))[0]
        if k[1] != k[0]:
            eps = -eps
        poses = gait.root_pose(np.array([t0, t0 + eps]), np.stack([q, q + eps * qd]))
        twist = np.concatenate([(poses[1, :3, 3] - poses[0, :3, 3]) / eps, _angular_rate(poses[0], poses[1], eps)])
        self.sim.reset(q, qd, poses[0], twist)
        self._reference_now = (q_ref[0], qd_ref[0])
        self._reference_next = (q_ref[1], qd_ref[1])
        obs = self._observation()
        self._x_prev = self._frame["hip"][0]
        return obs, {"time": self.t}

    def _perturbed(self, t0, q_ref, qd_ref):
        """q, qd: the reference plus the uniform reset noise; a draw that would put the swing sole into
        the ground (the reference's clearance can be millimetres) is redrawn, up to 20 times, then none."""
        noise, robot = self.reset_noise_scale, self.robot
        leg = int(self.gait.stance_leg(np.array(t0)))
        _, tau = self.gait._split(np.array([t0]))
        # at the very start of a half step (and in a finite double support) the swing sole is on the
        # ground by construction: no draw is rejected there
        swing_on_ground = bool(tau[0] < 1e-9 or self.gait.in_double_support(np.array([t0]))[0])
        E = np.asarray(robot.leg_exchange)
        for _ in range(20):
            q = np.clip(q_ref + self.np_random.uniform(-noise, noise, q_ref.shape), robot.lower_limits,
                        robot.upper_limits)
            qd = qd_ref + self.np_random.uniform(-noise, noise, qd_ref.shape)
            if noise == 0.0 or swing_on_ground:
                return q, qd
            T = swing_foot_pose(robot, E @ q if leg == 1 else q)  # in the stance foot's R0 (x up)
            height = (np.asarray(robot.sole_corners()) @ T[:3, :3].T + T[:3, 3])[:, 0]
            if height.min() >= 0.0:
                return q, qd
        return np.clip(q_ref, robot.lower_limits, robot.upper_limits), qd_ref.copy()

    def step(self, action):
        action = np.asarray(action, dtype=float)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if not np.isfinite(action).all():
            raise ValueError(f"action must be finite, got {action}")
        action = np.minimum(np.maximum(action, -1.0), 1.0)
        fs = self.frame_skip
        # the reference at every substep, at the end of the step and one control step later
        q_refs, qd_refs, tau_refs = self._track.window(self._tick, 2 * fs + 1)
        taus = self._substeps(action, q_refs[:fs], qd_refs[:fs], None if tau_refs is None else tau_refs[:fs])
        flat = taus.ravel()
        scaled = (taus * self._inverse_torque_limits).ravel()
        torque_cost = float(scaled @ scaled) / scaled.size
        self._tick += fs
        self._reference_now = (q_refs[fs], qd_refs[fs])
        self._reference_next = (q_refs[2 * fs], qd_refs[2 * fs])
        obs = self._observation()
        info = self._status()
        terms = self._reward_terms(info, torque_cost)
        reward = float(sum(terms.values()))
        terminated = bool(info["fall"] or info["ground_contact"] or info["diverged"])
        info.update(reward_terms=terms, time=self.t, torques=taus[-1].copy(),
                    torque_square_integral=float(flat @ flat) * self.sim.timestep)
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, False, info

    def _substeps(self, action, q_refs, qd_refs, tau_refs) -> np.ndarray:
        """Run the frame_skip physics steps of one action; returns the applied torques (frame_skip, n)."""
        sim, fs = self.sim, self.frame_skip
        taus = np.empty((fs, self.robot.n_joints))
        if self.control == "torque":
            for k in range(fs):
                taus[k] = sim.step(action * sim.torque_limits)
            return taus
        # [Kp | Kd] of each substep (one matrix, unless the stance leg changes within this step)
        rows = self._track.extra("gain_row", self._tick, fs)
        G = self._gain_table[rows[0]] if rows[0] == rows[-1] else self._gain_table[rows]
        # tau = Kp (q_target - q) + Kd (qd_target - qd) = bias_k - G_k [q; qd], bias_k per substep
        if self.control == "pd":
            mid = 0.5 * (self.robot.upper_limits + self.robot.lower_limits)
            half = 0.5 * (self.robot.upper_limits - self.robot.lower_limits)
            n = self.robot.n_joints
            targets = np.concatenate([mid + action * half, np.zeros(n)])
            bias = np.broadcast_to(G @ targets, taus.shape)  # (n,) or one per substep (k, n)
        else:
            targets = np.concatenate([q_refs + self.residual_scale * action, qd_refs], axis=1)
            bias = targets @ G.T if G.ndim == 2 else np.einsum("kij,kj->ki", G, targets)
            if self.feedforward:
                bias = bias + tau_refs
        return sim.step_pd(bias, G)

    # ------------------------------------------------------------------ task
    def contact_zmp(self):
        """Read the simulation now: (measured CoP (x, y) [m] or None, support polygon (k, 2) or None,
        signed margin [m] or None) — the ZMP from the contact forces over the feet."""
        self._read_frame()
        info = self._status()
        return info["zmp"], info["support_polygon"], info["zmp_margin"]

    def reference_hip_height(self, t) -> float:
        """Height of the reference's hip centre at time t [m] (from the table made at construction)."""
        return float(self._reference_torso_table(t)[0])

    def reference_torso_up(self, t) -> np.ndarray:
        """The reference torso's upright axis in the world at time t (unit vector)."""
        up = self._reference_torso_table(t)[1:]
        return up / math.sqrt(up @ up)

    def _reference_torso_table(self, t) -> np.ndarray:
        """(hip height, upright axis (3,)) of the reference at t, linear between the table's rows."""
        return self._reference_torso_at(np.array([float(t)]))[0]

    def _reference_torso_at(self, times) -> np.ndarray:
        """(k, 4) rows (hip height [m], upright axis (3,)) of the reference at times (k,), linear
        between the table's rows."""
        x = np.mod(times, self.gait.period) / self._table_step
        i = np.minimum(x.astype(np.int64), len(self._torso_table) - 2)
        a = (x - i)[:, None]
        return (1.0 - a) * self._torso_table[i] + a * self._torso_table[i + 1]

    def _read_frame(self):
        """Everything this step reads from the simulation, read once (:meth:`BipedSim.snapshot`), and
        the hip centre's position and velocity and the torso's upright axis from it."""
        snap = self.sim.snapshot()
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = snap.torso_com_rotation.tolist()
        # the hip centre is fixed in the torso: at r from its centre of mass, moving at v_com + w x r
        a, b, c = self._hip_in_torso_com
        rx, ry, rz = r00 * a + r01 * b + r02 * c, r10 * a + r11 * b + r12 * c, r20 * a + r21 * b + r22 * c
        px, py, pz = snap.torso_com_position
        (vx, vy, vz), w = snap.torso_com_velocity
        wx, wy, wz = w
        a, b, c = self._up_in_torso_com
        forces, cop, other_link = foot_contact(snap.contacts, self.sim.foot_links)
        self._frame = {
            "snapshot": snap, "hip": (px + rx, py + ry, pz + rz),
            "hip_velocity": (vx + wy * rz - wz * ry, vy + wz * rx - wx * rz, vz + wx * ry - wy * rx), "torso_w": w,
            "torso_up": (r00 * a + r01 * b + r02 * c, r10 * a + r11 * b + r12 * c, r20 * a + r21 * b + r22 * c),
            "q": snap.q, "qd": snap.qd, "contacts": snap.contacts, "foot_forces": forces, "ground_contact": other_link,
            "cop": cop}

    def _observation(self) -> np.ndarray:
        self._read_frame()
        f = self._frame
        quat = f["snapshot"].torso_quaternion
        quat = quat if quat[3] >= 0 else tuple(-v for v in quat)
        scale = self._inverse_weight
        right, left = f["foot_forces"]
        # gait phase at the next control step, as ReferenceGait.phase
        phase = 2 * math.pi * ((self._track.time(self._tick + self.frame_skip) / self.gait.period) % 1.0)
        q_ref, qd_ref = self._reference_next
        middle = (*quat, *f["torso_w"], f["hip"][2], *f["hip_velocity"], right * scale, left * scale,
                  math.sin(phase), math.cos(phase))
        obs = np.concatenate([f["q"], f["qd"], middle, q_ref, qd_ref]).astype(np.float32)
        # a non-finite or out-of-bounds value means the simulation diverged: the episode ends (see
        # _status) and the observation is brought back inside its space
        # (NaN fails both comparisons)
        self._nonfinite = not bool(((obs >= self._obs_low) & (obs <= self._obs_high)).all())
        if self._nonfinite:
            obs = np.clip(np.nan_to_num(obs, nan=0.0), self._obs_low, self._obs_high)
        return obs

    def _status(self) -> dict:
        robot, f = self.robot, self._frame
        q, snap = f["q"], f["snapshot"]
        ground_contact = f["ground_contact"]
        forces = f["foot_forces"]
        down = (forces[0] > 0, forces[1] > 0)
        corners = [snap.foot_points_xy(i, self._sole_corners_in_foot_com[i]) if down[i] else None for i in (0, 1)]
        points = support_polygon_points(corners, down)
        cop = f["cop"]
        if cop is None or points is None or len(points) < 3:
            margin = None
        elif robot.planar:
            # the rig carries the roll moment, so the lateral CoP of a planar robot is arbitrary (it sits on
            # a sole edge as often as not): its margin is the forward one, in the sagittal plane
            xs = [p[0] for p in points]
            margin = min(cop[0] - min(xs), max(xs) - cop[0])
        else:
            margin = zmp_margin(cop, points)
        polygon = None if points is None else np.array(points)
        hip = f["hip"]
        q_ref = self._reference_now[0]
        ref_height, ux, uy, uz = self._track.extra("torso", self._tick)[0].tolist()
        # tilt: the angle of the torso's upright axis from the reference torso's (a yaw is no tilt)
        ax, ay, az = f["torso_up"]
        tilt = math.acos(min(max((ax * ux + ay * uy + az * uz) / math.sqrt(ux * ux + uy * uy + uz * uz), -1.0), 1.0))
        vx, vy, vz = snap.root_com_velocity[0]
        # _nonfinite covers non-finite q and qd and joint speeds beyond their bounds in the space
        diverged = bool(self._nonfinite or not vx * vx + vy * vy + vz * vz <= 100.0)
        fall = bool(hip[2] < self.fall_height * ref_height or tilt > self.fall_tilt)
        return {"fall": fall, "ground_contact": bool(ground_contact), "diverged": diverged, "zmp": cop,
                "support_polygon": polygon, "zmp_margin": margin, "hip_centre": np.array(hip),
                "reference_hip_height": ref_height,
                "q_error": math.sqrt(float(np.dot(q - q_ref, q - q_ref)) / robot.n_joints), "foot_forces": np.array(forces),
                "torso_tilt": tilt}

    def _reward_terms(self, info, torque_cost) -> dict:
        w = self.weights
        robot, n = self.robot, self.robot.n_joints
        qd = self._frame["qd"]
        qd_ref = self._reference_now[1]
        e_q = info["q_error"] ** 2
        e_qd = float(np.dot(qd - qd_ref, qd - qd_ref) / n)
        hip = self._frame["hip"]
        e_torso = ((hip[2] - info["reference_hip_height"]) / self._leg) ** 2 + info["torso_tilt"] ** 2
        x = hip[0]
        speed = (x - self._x_prev) / self.dt
        self._x_prev = x
        margin = -1.0 if info["zmp_margin"] is None else info["zmp_margin"] / robot.foot_length
        v_ref = self._reference_speed
        return {
            "reward_tracking_joint_position": w.tracking_joint_position * math.exp(-TRACKING_SCALES["q"] * e_q),
            "reward_tracking_joint_velocity": w.tracking_joint_velocity * math.exp(-TRACKING_SCALES["qd"] * e_qd),
            "reward_tracking_torso": w.tracking_torso * math.exp(-TRACKING_SCALES["torso"] * e_torso),
            "reward_progress": w.progress * math.exp(-((speed - v_ref) / v_ref) ** 2),
            "reward_alive": float(w.alive),
            "reward_zmp_margin": w.zmp_margin * float(margin),
            "cost_torque": -w.torque * torque_cost,
        }

    # ------------------------------------------------------------------ rendering
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        c = self.sim.client
        target = self.sim.hip_centre()
        view = pb.computeViewMatrixFromYawPitchRoll(cameraTargetPosition=target.tolist(), distance=4 * self._leg,
                                                    yaw=60.0, pitch=-15.0, roll=0.0, upAxisIndex=2, physicsClientId=c)
        proj = pb.computeProjectionMatrixFOV(fov=45.0, aspect=self.width / self.height, nearVal=0.01, farVal=20.0,
                                             physicsClientId=c)
        _, _, rgba, _, _ = pb.getCameraImage(self.width, self.height, view, proj, renderer=pb.ER_TINY_RENDERER,
                                             physicsClientId=c)
        return np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[..., :3].copy()

    def close(self):
        if getattr(self, "sim", None) is not None:
            self.sim.close()

    # A PyBullet client cannot be pickled: a pickled or copied env is a new env with the same arguments
    # and its own client (vector envs should still be built from factories, one env per worker).
    def __getstate__(self):
        return {"init_kwargs": self._init_kwargs}

    def __setstate__(self, state):
        self.__init__(**state["init_kwargs"])


def _angular_rate(T0, T1, dt):
    W = (T1[:3, :3] - T0[:3, :3]) / dt @ T0[:3, :3].T
    return np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / 2


def _reference_torso(env, t, q):
    """World hip centre and torso upright axis of the reference at time t (q: its configuration)."""
    robot = env.robot
    root = env.gait.root_pose(np.array([t]))[0]
    frames = root @ robot.forward_kinematics(q)
    k = robot.torso_link
    return 0.5 * (frames[k, :3, 3] + frames[k + 1, :3, 3]), frames[k, :3, :3] @ env._torso_up
