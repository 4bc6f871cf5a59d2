"""Gymnasium environments in which a biped tracks a planner's reference gait in PyBullet."""
from __future__ import annotations

import math
from collections import deque

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from reference.kinematics import forward_kinematics
from reference.robots import get_robot

from .commands import CommandSource
from .config import EnvConfig
from .contact import support_polygon_points, zmp_margin
from .control import ControlLaw
from .gaits import reference_gait, reference_library, solved_gait
from .observation import walking_layout
from .pushes import Push, PushSchedule
from .randomization import Randomizer
from .reference_torso import ReferenceTorso
from .reference_track import ReferenceTrack
from .reset import ResetSampler
from .rewards import (
    cost_torque,
    reward_alive,
    reward_progress,
    reward_tracking_joint_position,
    reward_tracking_joint_velocity,
    reward_tracking_torso,
    reward_zmp_margin,
    weighted_terms,
)
from .simulation import body_points, make_simulation
from .terrain import Terrain
from .timing import ReferenceClock

WORLD_GROUPS = ("randomization", "push")
"""The config groups :meth:`BipedWalkEnv.set_world` changes between episodes (the terrain and the task
need a new env)."""
RESET_OPTIONS = {"push", "command"}
"""The keys ``reset(options=...)`` takes: a single push (:meth:`biped_envs.pushes.Push.from_options`) and a
speed-command env's command."""
MAX_POLYGON_VERTICES = 8
"""``info["support_polygon"]`` rows: the hull of two soles has at most 8 vertices."""


def check_action(action, shape) -> np.ndarray:
    """A valid action as float64, clipped to [-1, 1]: real numbers (float or integer dtype) of
    ``shape``, all finite; ValueError naming what is wrong otherwise, before anything is simulated."""
    if action is None:
        raise ValueError(f"action must be an array of shape {shape} of real numbers, got None")
    a = np.asarray(action)
    if a.dtype.kind not in "fiu":  # bool, complex, object, strings and bytes are no actions
        raise ValueError(f"action must be real numbers (a float or integer array of shape {shape}), got dtype "
                         f"{a.dtype} ({action!r:.80})")
    if a.shape != shape:
        raise ValueError(f"action must have shape {shape}, got {a.shape}")
    a = a.astype(float)
    if not np.isfinite(a).all():
        raise ValueError(f"action must be finite, got {a}")
    return np.minimum(np.maximum(a, -1.0), 1.0)


class BipedWalkEnv(gym.Env):
    """A biped tracks a reference gait in PyBullet.

    ## Action
    ``Box(-1, 1, (n,))``, one entry per joint in ``robot.joint_names`` order, as ``control`` says
    (:mod:`biped_envs.control`): ``torque`` a * tau_max; ``pd`` PD towards mid-range + a * half-range of
    the joint limits (``pd_center="nominal"``: the reference's mean pose + a * ``pd_scale`` [rad], the
    legged-locomotion convention); ``residual`` PD towards the reference q_ref(t) + a * ``residual_scale`` [rad], with
    qd_ref, plus the planned torques when ``feedforward`` (default; the planner's inverse dynamics). The
    PD runs at every physics substep with inertia-matrix gains Kp = w^2 M, Kd = 2 zeta w M switched with
    the stance leg (and blended with the rear foot's in a finite double support), the loaded ankle kept
    compliant; with the zero action, residual control walks each robot along its reference
    (:mod:`biped_envs.experts`). Torques are clipped to the robot's limits. Actions must be finite real
    numbers of shape (n,); out-of-range entries are clipped. With ``timing_scale`` s > 0 (residual control
    with ``feedforward``) the action has n + 1 entries: the last, a_t, sets how fast the reference runs over
    the step, 1 + s a_t reference seconds a second (:mod:`biped_envs.timing`; ``info["reference_rate"]``),
    so that a policy can wait for a robot pushed behind its reference; the expert's a_t is 0.

    ## Observation (float32)
    Named entries (``env.observation_layout``: name -> slice, unit; ``observation_structure``: sizes):
    ``joint_position`` q (n) [rad], ``joint_velocity`` qd (n) [rad/s], ``torso_quaternion`` (x, y, z, w),
    w >= 0 (4), ``torso_angular_velocity`` (world, 3) [rad/s], ``hip_height`` (1) [m], ``hip_velocity``
    (world, 3) [m/s], ``foot_forces`` right, left / (m g) (2), ``phase`` (sin, cos) of the gait phase at
    the next control step (2), ``reference_joint_position`` (n) [rad] and ``reference_joint_velocity``
    (n) [rad/s] at the next control step; a speed-command env (below) appends ``command`` (1) [m/s], the
    commanded speed, and ``reference_speed`` (1) [m/s], the reference half step's own mean speed, both
    of the half step the robot is in; with ``observe_reference_lead`` the last entry is ``reference_lead``
    (1) [m], how far the reference hip centre has gone on along x beyond the robot's since the episode's
    start (:meth:`reference_lead`; what a timing policy needs to wait for a robot pushed behind its
    reference); with ``reference_lead_frame="feet"``, the hip's x over the midpoint of its soles' centres,
    the reference's minus the robot's instead (a lag of the pose, which forgets where the feet stand).
    Every bound is finite (joint speeds: 10x their limits); a value beyond
    them, or a non-finite one, ends the episode as diverged and is clipped into the space.

    ## Rewards
    The named terms of :mod:`biped_envs.rewards`, each times its weight (a ``gym.make`` keyword of the
    term's name; the tracking kernels' scales are ``<term>_scale``), in ``info["reward_terms"]``; the
    reward is exactly their sum (costs enter with a minus sign). ``progress`` compares the hip's forward
    speed over the step with the reference's, or in a speed-command env with the command the step was
    taken under (the one in the observation before it).

    ## Speed commands
    ``planner="library"`` (the robot's shipped gait library) or a
    :class:`~reference.optimal.library.GaitLibrary`: each episode draws a command plan
    (:mod:`biped_envs.commands`: ``command`` a random schedule changing at half-step boundaries — the
    default —, a constant speed, or a (low, high) range drawn per episode; ``reset(options={"command":
    v or [v per half step]})`` for one episode) and the reference walks towards the commanded grid speed
    one grid step per half step through the library's optimal transitions
    (:class:`reference.optimal.ladder.LadderGait`), dynamically consistent throughout;
    ``info["command"]``, of the half step the robot is now in (as the observation's entries):
    ``speed`` (commanded), ``reference_speed`` (the half step's own), ``grid_speed`` (the library speed
    walked at or towards) [m/s], ``half_step``. The expert follows any plan in every control mode.

    ## Info (fixed shapes and dtypes, so vector envs stack them)
    ``zmp`` measured ZMP, world (x, y) [m] (NaN when no foot presses); ``support_polygon`` (8, 2) [m]:
    the hull of the soles down, counter-clockwise, its first ``support_polygon_size`` rows (padded by
    repeating the first vertex; zeros with no foot down); ``zmp_margin`` [m] (signed distance to its
    edge, NaN when undefined; planar7's is the forward one: its rig carries the roll moment);
    ``foot_forces`` [N]; ``hip_centre`` [m]; ``reference_hip_height`` [m]; ``q_error`` (rms [rad]);
    ``torso_tilt`` [rad]; ``torques`` (the last substep's [N m]); ``torque_square_integral`` (sum over
    the substeps of tau^T tau dt [N^2 m^2 s]); ``time`` [s]; the termination flags.

    ## Episode end
    ``terminated`` when the robot falls (hip height below ``fall_height`` x its reference, or torso tilt
    from the reference torso's upright axis above ``fall_tilt``), a non-foot link touches the ground, or
    the simulation diverges (non-finite state, joint speed above 10x its limit, base speed above 10 m/s, or
    MuJoCo itself reset the simulation on a state it could not go on from):
    ``info["fall"]``, ``info["ground_contact"]``, ``info["diverged"]``. Truncation by ``TimeLimit``.

    ## Arguments
    Every field of :class:`biped_envs.config.EnvConfig` is a keyword (see its groups for units, ranges and
    defaults): ``robot``, ``planner`` ("optimal", "lipm", "cubic", a :class:`~reference.gait.ReferenceGait`, or
    "library" / a GaitLibrary), ``step_duration`` [s] and ``speed`` [m/s] (the optimal planner solves at
    construction, 3-30 s, cached per process); sim ``sim_timestep`` [s], ``frame_skip``; control ``control``,
    ``residual_scale`` [rad], ``pd_frequency`` [rad/s] (registered per robot, :mod:`biped_envs.registry`),
    ``pd_damping``, ``stance_ankle_gain``, ``pd_center``, ``pd_scale`` [rad], ``feedforward``,
    ``airborne_gains``, ``turning_foot_gains``, ``timing_scale``, ``timing_time_constant`` [s];
    observation ``observe_reference_lead``, ``reference_lead_frame``; reset ``reset_noise_scale``,
    ``reference_state_init``;
    termination ``fall_height``, ``fall_tilt`` [rad]; reward weights and scales; speed commands ``command``,
    ``command_hold`` [half steps], ``command_speeds`` [m/s], ``command_half_steps``; ``render_mode``
    ("rgb_array", "human"), ``width``, ``height`` [pixels]. A bad value raises ValueError naming the keyword.
    ``reset(options=...)`` takes ``"push"`` (a single push) and, in a speed-command env, ``"command"``;
    another key raises ValueError naming it. ``env.metadata`` is the instance's: ``render_modes`` those
    it can serve (``human`` is PyBullet's window: with ``engine="mujoco"``, or no display to open it on,
    ``["rgb_array"]`` only, so Gymnasium's ``check_env`` passes headless) and ``render_fps`` the control
    rate 1 / ``dt`` (real time for a recorded video).
    ``env.set_world(**keywords)`` changes the randomisation and push keywords from the next reset on (a
    curriculum); the episodes are then those of an env made with them.

    ## Version history
    * v2, revised (every episode bit-identical): the metadata per instance (the render modes the env can
      serve; ``render_fps`` its control rate, was 50); unknown ``reset`` options refused.
    * v2, revised (every episode without it bit-identical): the reference's lead in the observation
      (``observe_reference_lead``), counted in the world or over the feet (``reference_lead_frame``).
    * v2, revised (every episode without it bit-identical): the timing action (``timing_scale``).
    * v2, revised (the envs of one gait bit-identical): speed commands through a gait library
      (``planner="library"``).
    * v2: the soles slide on the ground at the robot's friction coefficient mu (0.7 SPEJBL, 0.5
      planar7, Dany Walker's): PyBullet multiplies the two bodies' coefficients, and v1 gave both mu, so
      its robots walked on mu^2 (0.49, 0.25; measured: a box slips at F / m g = mu^2). v1 stays
      registered (``friction_combination="product"``, ``keep_feet_on_ground=False``,
      ``airborne_gains="stance"``, ``turning_foot_gains="held"``) and reproduces its episodes bit for
      bit. When the feet carry less than 5 % of the weight the residual control's PD gains are the
      free-floating ones (``airborne_gains``, :mod:`biped_envs.control`): the stance foot's, on a robot in
      the air, made the light links' explicit update unstable at the 1 ms step (planar7's experts from
      noisy starts: 12-19 of 20 -> 19-20 of 20). A noisy start with both feet down keeps the swing foot on
      its footprint. A foot turning about its heel or toe (walking patterns 2, 3) has gains rooted at that
      edge (``turning_foot_gains``; v1: ``"held"``): planar7's pattern 3 walks 20 of 20 noisy starts (held: 18).
    * v1: the planners "lipm" and "cubic" (finite double supports: the PD gains blended with those
      rooted at the rear foot, the feed-forward shared between the feet); the robot placed 1 um into
      the ground at a reset (``biped_envs.sim.CONTACT_SINK``); planar7's ``zmp_margin`` is the forward
      one. Revised (episodes bit-identical): ``info`` entries of fixed shape (``zmp`` and ``zmp_margin``
      NaN instead of None, ``support_polygon`` padded to 8 rows, ``support_polygon_size``); every
      keyword validated; stepping before ``reset`` raises ``ResetNeeded``.
    * v0: first version. Physics: PyBullet with the robot's own inertias, no link damping, contact
      ERP 0.01 and 150 solver iterations, ground friction from the robot's paper.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 100}
    """Every mode the class serves somewhere and its default control rate; an instance's own (``env.metadata``)
    lists those it can serve where it runs and its control rate."""

    def __init__(self, robot: str = "spejbl", planner="optimal", **overrides):
        config = EnvConfig.from_kwargs(robot=robot, planner=planner, **overrides)  # every check first
        self.config = config
        self.robot = get_robot(config.robot)
        self.commands = None
        if config.walks_library:  # speed commands: a ladder through the library, scheduled per episode
            from reference.optimal.ladder import LadderGait

            library = reference_library(self.robot.name) if config.planner == "library" else config.planner
            self.commands = CommandSource(library, config.command)
            self.gait = LadderGait(library)
        elif not isinstance(config.planner, str):
            self.gait = config.planner
        elif config.step_duration is None and config.speed is None:
            self.gait = reference_gait(self.robot.name, config.planner)
        else:
            self.gait = solved_gait(self.robot.name, config.planner, config.step_duration, config.speed)
        self.render_mode = config.render.mode
        self.frame_skip, self.dt = config.sim.frame_skip, config.control_timestep
        # the modes this env can serve (Gymnasium's check_env makes one env per advertised mode): the
        # window is PyBullet's and needs a display; render_fps the control rate (an integer where it is one:
        # gymnasium.utils.play takes no other)
        fps = 1.0 / self.dt
        self.metadata = {"render_modes": ["rgb_array", "human"] if self._can_open_window(config) else ["rgb_array"],
                         "render_fps": int(round(fps)) if abs(fps - round(fps)) < 1e-9 else fps}
        robot, n = self.robot, self.robot.n_joints
        self.controller = ControlLaw(robot, self.gait, config.control, self.dt)
        self.reset_sampler = ResetSampler(self.gait, config.reset, self.dt)
        self.torso_reference = ReferenceTorso(self.gait, config.sim.timestep, body_points(robot).up_in_torso)
        self.track = ReferenceTrack(self.gait, config.sim.timestep, torques=self.controller.uses_feedforward,
                                    extras={"torso": self.torso_reference.at,
                                            "gain_row": self.controller.schedule.rows})
        lag = config.control.timing_time_constant
        self.clock = ReferenceClock(self.track, self.frame_skip, config.control.timing_scale,
                                    math.exp(-self.dt / lag) if lag else 0.0) if config.control.timing_scale else None
        """The reference's clock under the timing action (None: the physics clock; :mod:`biped_envs.timing`)."""
        self.terrain = Terrain(config.terrain, flat_length=4 * self.gait.step_length + robot.foot_length + 0.1)
        self.observation_layout = walking_layout(robot, commands=self.commands is not None,
                                                 lead=config.observation.reference_lead)
        self._build_world(config)
        self._latency = None
        self.observation_structure = self.observation_layout.structure
        self.action_space = spaces.Box(-1.0, 1.0, (n if self.clock is None else n + 1,), np.float32)
        self.observation_space = spaces.Box(self.observation_layout.low, self.observation_layout.high,
                                            (self.observation_layout.size,), np.float32)
        self._leg = float(np.linalg.norm(forward_kinematics(robot, np.zeros(n))[robot.torso_link, :3, 3]))
        self._inverse_torque_limits = 1.0 / np.asarray(robot.torque_limits, dtype=float)
        self._inverse_weight = 1.0 / (robot.total_mass * 9.81)
        self._reference_speed = max(float(self.gait.speed), 1e-6)  # [m/s], the progress term's target
        self.tick, self._needs_reset, self._nonfinite, self.frame, self._hip_height = 0, True, False, None, 0.0
        self._step_reference_tick = 0
        """The reference's tick at the last step's start (the command it was taken under)."""
        self._reference_now = self._reference_next = None
        self._lead_origin = None
        """(reference time [s], hip x [m], reference hip x [m] or None) at the episode's first reading."""
        self._observes_lead = config.observation.reference_lead
        self._lead_over_feet = config.observation.reference_lead_frame == "feet"
        self._pending_config = None
        """The config of :meth:`set_world`, taken at the next reset."""
        self.plan, self._commands_by_half_step = None, {}
        """A speed-command env's episode: its CommandPlan (commanded speeds, the reference's schedule)."""
        # last: the one resource to release (every check above raised before it existed)
        varied_ground = self.terrain.sloped or self.terrain.rough
        self.sim = make_simulation(config.sim, robot, self.terrain if varied_ground else None,
                                   gui=(self.render_mode == "human"))

    # the former names of the config's fields, read by scripts
    control = property(lambda self: self.config.control.mode)
    residual_scale = property(lambda self: self.config.control.residual_scale)
    weights = property(lambda self: self.config.reward.weights)

    @staticmethod
    def _can_open_window(config: EnvConfig) -> bool:
        if config.sim.engine != "pybullet":
            return False  # MuJoCo's renderer is offscreen only
        from .bullet import window_available

        return window_available()

    @property
    def world_config(self) -> EnvConfig:
        """The config the next episode runs in (:meth:`set_world`'s, until a reset takes it)."""
        return self._pending_config or self.config

    def set_world(self, **keywords) -> None:
        """Change the varied world — any randomisation and push keywords, as ``gym.make`` takes them (None
        or 0 turns an entry off) — from the next reset on: a curriculum on the ranges
        (:class:`train.learning.WorldCurriculum`). Every keyword is validated now (ValueError naming it);
        one of another group (terrain, task, control) is refused: those need a new env."""
        table = EnvConfig.keywords()
        other = sorted(k for k in keywords if k not in table or table[k][0] not in WORLD_GROUPS)
        if other:
            raise ValueError(f"set_world takes the randomisation and push keywords only, got {other}")
        self._pending_config = self.world_config.replace(**keywords)

    def _take_world(self, config: EnvConfig) -> None:
        """Make the env's world that of ``config`` (at a reset): a simulation the last world changed is
        brought back to the nominal first, so that an entry turned off is off."""
        if self.randomizer.changes_the_world:
            self.randomizer.apply(self.sim, self.randomizer.nominal())
        self.config = config
        self._build_world(config)

    def _build_world(self, config: EnvConfig) -> None:
        """The randomiser, the nominal draw, the push schedule and the noise of ``config``'s world."""
        self.randomizer = Randomizer(self.robot, config.randomization)
        self.world = self.randomizer.nominal()
        self.pushes = PushSchedule(config.push, config.sim.timestep)
        self._noise_std = self.randomizer.noise_std(self.observation_layout)
        self._action_noise = float(config.randomization.action_noise)

    @property
    def t(self) -> float:
        """Reference time now [s]."""
        return self.track.time(self._reference_ticks())

    def _reference_ticks(self) -> float:
        """The reference's time now in physics ticks: the physics tick, or the timing clock's (a float)."""
        return self.tick if self.clock is None else self.clock.ticks

    def _reference_tick(self) -> int:
        """The reference's tick now: the physics tick, or the timing clock's nearest whole one."""
        return self.tick if self.clock is None else self.clock.tick

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed=None, options=None):
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"reset options must be a dict (keys {sorted(RESET_OPTIONS)}), got {options!r:.80}")
        unknown = sorted(set(options) - RESET_OPTIONS) if options else []
        if unknown:
            raise ValueError(f"reset options must be among {sorted(RESET_OPTIONS)}, got {unknown}")
        super().reset(seed=seed)
        if options and "command" in options and self.commands is None:
            raise ValueError(f'options["command"] is for a speed-command env (planner="library"); this env walks '
                             f"one gait at {self.gait.speed:.4f} m/s")
        if self.commands is not None:
            self.plan = self.commands.draw(self.np_random, None if not options else options.get("command"))
            self.gait.follow(self.plan.schedule)
            self._commands_by_half_step = {}
        if self._pending_config is not None:
            self._take_world(self._pending_config)
            self._pending_config = None
        t0 = self.reset_sampler.phase(self.np_random)
        self.track.start(t0)
        self.tick = 0
        if self.clock is not None:
            self.clock.start()
        # the reference now and at the first observation's "next control step"
        q_ref, qd_ref, _ = self.gait.sample(np.array([t0, self.track.time(self.frame_skip)]))
        start = self.reset_sampler.state(self.np_random, t0, q_ref[0], qd_ref[0])
        self.sim.reset(start.q, start.qd, start.root_pose, start.root_twist)
        # the episode's world (drawn only for the randomisations that are on), then its pushes
        if self.randomizer.enabled:
            self.world = self.randomizer.draw(self.np_random)
            self.randomizer.apply(self.sim, self.world)
        if self.terrain.rough:
            self.sim.set_ground_heights(self.terrain.heights(self.np_random))
        self._latency = deque([np.zeros(self.action_space.shape)] * self.world.action_latency) \
            if self.world.action_latency else None
        single = None if not options or "push" not in options else Push.from_options(options["push"])
        if self.pushes.random or single is not None:
            self.pushes.reset(self.np_random, self.sim.total_mass(), single)
        elif self.pushes.active:
            self.pushes.reset(self.np_random, 0.0)  # the last episode's single push is over
        self._reference_now, self._reference_next = (q_ref[0], qd_ref[0]), (q_ref[1], qd_ref[1])
        self._lead_origin = None  # taken by the first observation's reading
        obs = self._observation()
        self._x_prev, self._needs_reset = self.frame.hip[0], False
        info = {"time": self.t, "randomization": self.world.as_info()}
        if self.clock is not None:
            info["reference_rate"] = self.clock.rate
        if self.commands is not None:
            info["command"] = dict(self._command_info(self._reference_tick()))
        return obs, info

    def step(self, action):
        if self._needs_reset:
            raise ResetNeeded("call reset() before step() (a new, copied or unpickled env starts unreset)")
        action = check_action(action, self.action_space.shape)
        if self._latency is not None:  # the action given d control steps ago acts now
            self._latency.append(action)
            action = self._latency.popleft()
        if self._action_noise:  # actuation noise on what is applied
            action = np.minimum(np.maximum(action + self._action_noise * self.np_random.standard_normal(action.shape),
                                           -1.0), 1.0)
        fs = self.frame_skip
        # the reference at every substep, at the end of the step and one control step later
        self._step_reference_tick = self._reference_tick()
        if self.clock is None:
            q_refs, qd_refs, tau_refs = self.track.window(self.tick, 2 * fs + 1)
            rows = None if self.controller.mode == "torque" else self.track.extra("gain_row", self.tick, fs)
        else:  # the last entry sets the reference's rate over the step; the others act on the joints
            q_refs, qd_refs, tau_refs, rows = self.clock.advance(action[-1])
            action = action[:-1]
        forces = self.pushes.forces(self.tick, fs) if self.pushes.active else None
        gain_scale = self.world.pd_gain_scale if self.config.randomization.pd_gain_scale else None
        loads = self.frame.foot_forces[0] * self._inverse_weight, self.frame.foot_forces[1] * self._inverse_weight
        taus = self.controller.run(self.sim, action, rows, q_refs[:fs], qd_refs[:fs],
                                   None if tau_refs is None else tau_refs[:fs], gain_scale, forces, loads)
        flat = taus.ravel()
        self.tick += fs
        self._reference_now, self._reference_next = (q_refs[fs], qd_refs[fs]), (q_refs[2 * fs], qd_refs[2 * fs])
        obs = self._observation()
        info = self._status()
        reward, terms = self._get_rew(info, cost_torque((taus * self._inverse_torque_limits).ravel()))
        terminated = bool(info["fall"] or info["ground_contact"] or info["diverged"])
        info.update(reward_terms=terms, time=self.t, torques=taus[-1].copy(),
                    torque_square_integral=float(flat @ flat) * self.sim.timestep)
        info["zmp_margin"] = math.nan if info["zmp_margin"] is None else info["zmp_margin"]
        info["push"] = self.pushes.info(forces)
        if self.clock is not None:
            info["reference_rate"] = self.clock.rate
        if self.commands is not None:
            info["command"] = dict(self._command_info(self._reference_tick()))
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, False, info

    # ------------------------------------------------------------------ task
    def contact_zmp(self):
        """Read the simulation now: (measured CoP (x, y) [m] or None, support polygon (k, 2) or None,
        signed margin [m] or None) — the ZMP from the contact forces over the feet."""
        self.frame = self.sim.read()
        info = self._status()
        k = info["support_polygon_size"]
        return self.frame.cop, (info["support_polygon"][:k] if k else None), info["zmp_margin"]

    def reference_hip_height(self, t) -> float:
        """Height of the reference's hip centre at time t [s] [m]."""
        return self.torso_reference.hip_height(t)

    def reference_torso_up(self, t) -> np.ndarray:
        """The reference torso's upright axis in the world at time t [s] (unit vector)."""
        return self.torso_reference.up(t)

    def reference_lead(self) -> float:
        """[m] how far the robot's hip centre is behind its reference's along x, at the reference's time
        now and the last reading of the robot (positive: behind), counted as ``reference_lead_frame``
        says: ``world`` — the reference's x run since the episode's start minus the hip's (0 at the
        reset); ``feet`` — the hip's x over the midpoint of the two soles' centres, the reference's minus
        the robot's (:meth:`~biped_envs.reference_torso.ReferenceTorso.hip_over_feet`)."""
        if self._lead_over_feet:
            f = self.frame
            soles = [c for i in (0, 1) for c in f.sole_corners_xy(i)]
            feet_x = sum(c[0] for c in soles) / len(soles)  # as many corners per foot: the centres' midpoint
            reference = float(self.torso_reference.hip_over_feet(np.array([self.t]))[0, 0])
            return reference - (f.hip[0] - feet_x)
        t_start, x_start, reference_start = self._lead_origin
        if reference_start is None:  # computed on first use: envs that never ask pay nothing
            reference_start = float(self.torso_reference.hip_position(np.array([t_start]))[0, 0])
            self._lead_origin = (t_start, x_start, reference_start)
        reference = float(self.torso_reference.hip_position(np.array([self.t]))[0, 0])
        return (reference - reference_start) - (self.frame.hip[0] - x_start)

    def _observation(self) -> np.ndarray:
        f = self.frame = self.sim.read()
        if self._lead_origin is None:  # an episode's first reading
            self._lead_origin = (self.t, f.hip[0], None)
        quat, omega, hip = f.torso_quaternion, f.torso_angular_velocity, f.hip
        if self.terrain.sloped:  # what an IMU reads: relative to gravity, not to the ground
            quat = self.terrain.quaternion_to_gravity_frame(quat)
            omega = tuple(self.terrain.rotation @ np.array(omega))
        # the hip's height above the ground under it (0 but on a rough ground)
        self._hip_height = hip[2] - self.sim.ground_height(hip[0], hip[1]) if self.terrain.rough else hip[2]
        quat = quat if quat[3] >= 0 else tuple(-v for v in quat)
        scale = self._inverse_weight
        right, left = f.foot_forces
        # gait phase at the next control step, as ReferenceGait.phase
        phase = 2 * math.pi * ((self.track.time(self._reference_ticks() + self.frame_skip) / self.gait.period) % 1.0)
        q_ref, qd_ref = self._reference_next
        middle = (*quat, *omega, self._hip_height, *f.hip_velocity, right * scale, left * scale,
                  math.sin(phase), math.cos(phase))
        if self.commands is None:
            obs = np.concatenate([f.q, f.qd, middle, q_ref, qd_ref]).astype(np.float32)
        else:
            command = self._command_info(self._reference_tick())  # now: the step the action is for
            tail = (command["speed"], command["reference_speed"])
            obs = np.concatenate([f.q, f.qd, middle, q_ref, qd_ref, tail]).astype(np.float32)
        if self._observes_lead:
            obs = np.append(obs, np.float32(self.reference_lead()))
        # a non-finite or out-of-bounds value means the simulation diverged: the episode ends (see
        # _status) and the observation is brought back inside its space (NaN fails both comparisons)
        low, high = self.observation_space.low, self.observation_space.high
        self._nonfinite = not bool(((obs >= low) & (obs <= high)).all())
        if self._nonfinite:
            obs = np.clip(np.nan_to_num(obs, nan=0.0), low, high)
        if self._noise_std is not None:  # the sensors' noise, on the true state's observation
            noise = self.np_random.standard_normal(obs.shape)
            noise *= self._noise_std
            obs += noise.astype(np.float32)
            np.minimum(np.maximum(obs, low, out=obs), high, out=obs)  # np.clip's result, without its wrapper
        return obs

    def _status(self) -> dict:
        robot, f = self.robot, self.frame
        down = (f.foot_forces[0] > 0, f.foot_forces[1] > 0)
        points = support_polygon_points([f.sole_corners_xy(i) if down[i] else None for i in (0, 1)], down)
        cop = f.cop
        if cop is None or points is None or len(points) < 3:
            margin = None
        elif robot.planar:
            # the rig carries the roll moment, so the lateral CoP of a planar robot is arbitrary (it sits on
            # a sole edge as often as not): its margin is the forward one, in the sagittal plane
            xs = [p[0] for p in points]
            margin = min(cop[0] - min(xs), max(xs) - cop[0])
        else:
            margin = zmp_margin(cop, points)
        # fixed shape for vector envs: padded by repeating the first vertex (still the same polygon)
        polygon = np.zeros((MAX_POLYGON_VERTICES, 2))
        if points is not None:
            polygon[:len(points)] = points
            polygon[len(points):] = points[0]
        hip, q = f.hip, f.q
        q_ref = self._reference_now[0]
        ref_height, ux, uy, uz = self.track.extra("torso", self._reference_tick())[0].tolist()
        # tilt: the angle of the torso's upright axis from the reference torso's (a yaw is no tilt)
        ax, ay, az = f.torso_up
        tilt = math.acos(min(max((ax * ux + ay * uy + az * uz) / math.sqrt(ux * ux + uy * uy + uz * uz), -1.0), 1.0))
        vx, vy, vz = f.base_velocity
        # _nonfinite covers non-finite q and qd and joint speeds beyond their bounds in the space
        # and a simulation the engine itself reset (MuJoCo's, on a state it cannot go on from)
        diverged = bool(self._nonfinite or not vx * vx + vy * vy + vz * vz <= 100.0 or self.sim.engine_reset)
        term = self.config.termination
        fall = bool(self._hip_height < term.fall_height * ref_height or tilt > term.fall_tilt)
        return {"fall": fall, "ground_contact": bool(f.ground_contact), "diverged": diverged,
                "zmp": np.array([np.nan, np.nan]) if cop is None else cop, "support_polygon": polygon,
                "support_polygon_size": 0 if points is None else len(points), "zmp_margin": margin,
                "hip_centre": np.array(hip), "reference_hip_height": ref_height,
                "q_error": math.sqrt(float(np.dot(q - q_ref, q - q_ref)) / robot.n_joints),
                "foot_forces": np.array(f.foot_forces), "torso_tilt": tilt}

    def _get_rew(self, info, torque_cost):
        """(reward, {name: weighted term}): the weighted sum of the named terms (costs negative)."""
        scales = self.config.reward.scales
        qd_ref = self._reference_now[1]
        e_qd = float(np.dot(self.frame.qd - qd_ref, self.frame.qd - qd_ref) / self.robot.n_joints)
        hip = self.frame.hip
        speed = (hip[0] - self._x_prev) / self.dt
        self._x_prev = hip[0]
        terms = weighted_terms(self.config.reward.weights, {
            "tracking_joint_position": reward_tracking_joint_position(info["q_error"] ** 2,
                                                                      scales.tracking_joint_position),
            "tracking_joint_velocity": reward_tracking_joint_velocity(e_qd, scales.tracking_joint_velocity),
            "tracking_torso": reward_tracking_torso(self._hip_height - info["reference_hip_height"], self._leg,
                                                    info["torso_tilt"], scales.tracking_torso),
            # the command the step was taken under (the observation's before it), not the next one
            "progress": reward_progress(speed, self._reference_speed if self.commands is None else
                                        self._command_info(self._step_reference_tick)["speed"]),
            "alive": reward_alive(),
            "zmp_margin": reward_zmp_margin(info["zmp_margin"], self.robot.foot_length),
            "torque": torque_cost})
        return float(sum(terms.values())), terms

    def _command_info(self, tick) -> dict:
        """``info["command"]`` at a physics tick: the commanded speed [m/s], the reference half step's own
        mean speed [m/s], the grid speed [m/s] the reference walks at or towards, the half step (made once
        per half step of the episode: read by the observation, the reward and the info)."""
        k = self.gait.half_step_index(self.track.time(tick))
        if self._commands_by_half_step.get(k) is None:
            grid = self.commands.library.feasible[int(self.gait.grid_index(k))].speed
            self._commands_by_half_step[k] = {"speed": self.plan.command(k), "half_step": k,
                                              "reference_speed": float(self.gait.half_step_speed(k)),
                                              "grid_speed": float(grid)}
        return self._commands_by_half_step[k]

    # ------------------------------------------------------------------ rendering and lifecycle
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        r = self.config.render
        return self.sim.render(r.width, r.height, self.sim.hip_centre(), 4 * self._leg)

    def close(self):
        if getattr(self, "sim", None) is not None:
            self.sim.close()

    # A PyBullet client cannot be pickled: a pickled or copied env is a new env of the same config with
    # its own client and a copy of the random generator; it must be reset before it steps.
    def __getstate__(self):
        rng = None if self._np_random is None else self._np_random.bit_generator.state
        return {"config": self.world_config.to_kwargs(), "rng": rng}

    def __setstate__(self, state):
        self.__init__(**state["config"])
        if state["rng"] is not None:
            self._np_random, _ = gym.utils.seeding.np_random(0)
            self._np_random.bit_generator.state = state["rng"]
