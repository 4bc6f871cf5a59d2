"""The walking task over a batch of robots: a native Gymnasium vector env stepping N robots a call.

``gym.make_vec("biped_envs/SpejblWalk-v2", num_envs=N, vectorization_mode="vector_entry_point", **keywords)``
returns a :class:`BipedWalkVectorEnv`: robot i is the single env (:class:`~biped_envs.walk_env.BipedWalkEnv`,
``engine="mujoco"``) of the same keywords, seeded ``seed + i``, and steps as it does (equal to the last
bits in its state; ``tests/biped_envs/test_vector_env.py``). Its physics is
:class:`~biped_envs.mujoco_batch.MujocoBatch` (MuJoCo's batch of simulations on every core); the task —
reference window, PD law and gain schedule, observation, support polygon and ZMP margin, reward terms,
termination, and the varying world's arithmetic — is array code over the robots. What runs per robot is
what draws from a robot's own random generator, in the single env's order: at its resets (the start phase
and state, the episode's world, its first random push) and, with noise on, at every step (the action's and
the observation's noise: a loop over the noisy robots' generators, one call each), and the push schedules
of the robots a push acts on or ends for in the step.

The varying world (:mod:`biped_envs.randomization`, :mod:`biped_envs.pushes`) is batched: every
randomisation keyword — each robot's link masses, centres of mass, sole friction and torque limits
(MuJoCo's per-simulation model fields, :class:`~biped_envs.mujoco_batch.MujocoBatch`), PD gain scales,
action latency (each robot's FIFO, rows of one array), action and observation noise — and pushes: random
(``push_interval``, ``push_duration``, ``push_dv``, ``push_direction``) and single, ``reset(options={"push":
{...}})`` (one push for every robot reset, or a list of N: a push's dict or None each). Each robot keeps a
:class:`~biped_envs.pushes.PushSchedule` drawing from its generator; only those whose earliest pending push
starts before a step's end run it in that step (a robot without a push acting costs nothing), and the
physics gets their forces as one (N, k, 3) array. ``set_world(**keywords)`` (the single env's curriculum
hook) changes the randomisation and push keywords, each robot taking them at its next reset. Robot i stays
the single env of seed s + i with the same keywords, reset options and ``set_world`` calls.

Autoreset: ``SAME_STEP`` (Gymnasium 1.x's :class:`~gymnasium.vector.AutoresetMode`), as Gymnasium's own
SyncVectorEnv of the single envs gives it: a robot that falls, diverges or times out is reset within the
step that ended its episode; the observation returned is its new episode's first, its row of ``info`` holds
its reset's entries (the new episode's ``time``, ``randomization``, ``reference_rate``, ``command``) with the
step's own masked out, and ``info["final_obs"]``, ``info["final_info"]`` (masked by ``info["_final_obs"]``,
``info["_final_info"]``; sharing no array with ``info``) hold the ended episode's last. ``info`` is a dict of
arrays (N, ...) with Gymnasium's ``_key`` masks, nested for ``reward_terms``, ``push``, ``randomization`` and
``command``. An episode diverges as the single env's does, and also where MuJoCo reset the robot's simulation
itself (its BADQACC, BADQPOS, BADQVEL warnings: ``BatchFrame.engine_reset``).

The timing action (``timing_scale``, ``timing_time_constant``; :mod:`biped_envs.timing`) is batched: each
robot's reference clock is a fractional tick and a rate, rows of two arrays, advanced as
:meth:`~biped_envs.timing.ReferenceClock.advance` does (the rate's lag, the points of the step, the window
read linearly between the track's ticks, the gain rows at the nearest tick) over every robot at once: one
gather of every robot's window from its own first tick, of a count the largest rate needs. The torso
reference, the observation's phase and ``info["time"]`` are at the clock's time, as the single env's;
``info["reference_rate"]`` each robot's rate. The reference lead (``observe_reference_lead``, the
observation's last entry; ``reference_leads()``, every robot's lead now, the single env's ``reference_lead()``)
is batched in both frames (``reference_lead_frame``): the world's origin taken at each episode's first reading,
the feet's from the soles' corners.

Speed commands (``planner="library"`` or a GaitLibrary; ``command``, ``command_hold``, ``command_speeds``,
``command_half_steps``) are batched: each robot draws its command plan from its generator at its reset (first,
as the single env's reset does) and walks its own :class:`~reference.optimal.ladder.LadderGait` on the plan's
schedule, with its own reference track, torso reference, gain-row schedule and reset sampler made on it — all
views of the library's tables, cached per library and shared (none rebuilt). The reference track's chunks are
each robot's single env's (the same planner calls: a transition's values depend in their last bits on the batch
they are computed in), refilled robot by robot, amortised over a chunk; a step's work is array code: one gather
of the reference, and per robot per half step, tabulated at its reset, what the single env's ``_command_info``
gives — the observation's ``command`` and ``reference_speed`` entries, the progress term's target (the command
the step was taken under) and ``info["command"]`` (``speed``, ``reference_speed``, ``grid_speed``, ``half_step``
(N,) each; at an autoreset the new episode's, the ended one's in ``final_info``). The reference lead reads each
robot's ladder footprints, composed as its half steps are entered. ``reset(options={"command": c})``: a speed
or a flat sequence of speeds per half step for every robot reset, or a list of N — a speed, a sequence, or None
(the robot's source) each, some entry a sequence or None (per-robot constants: ``[[v0], [v1], ...]``) —, or a
2-D array's rows; checked before any robot is reset.

Not yet batched (each refused by name, ValueError): terrain, rendering; ``engine="pybullet"`` (the batch is
MuJoCo's: for PyBullet, ``vectorization_mode="async"``).
"""
from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .commands import CommandPlan
from .config import EnvConfig, _check, _spec
from .contact import support_polygons, zmp_margins
from .control import AIRBORNE, GainSchedule
from .gait_tables import gait_table
from .mujoco_batch import MujocoBatch
from .pushes import Push, PushSchedule
from .randomization import Randomizer
from .reference_torso import ReferenceTorso
from .reference_track import BatchTrack, ReferenceTrack
from .reset import ResetSampler
from .rewards import TERMS, weighted_terms
from .simulation import body_points
from .walk_env import RESET_OPTIONS, WORLD_GROUPS, BipedWalkEnv

NEVER = np.iinfo(np.int64).max
"""A robot's next push tick when it has none pending."""
DYNAMICS = ("mass_scale", "com_offset", "friction_scale", "motor_strength")
"""The randomised entries that are the physics' (MujocoBatch's per-robot model fields and torque limits)."""


def _robot_seeds(seed, count: int) -> list:
    """Each robot's seed of a vector reset's ``seed`` (None; an int s: s + i; a list of N ints or Nones),
    checked whole before any robot is seeded (ValueError naming what is wrong)."""
    if not isinstance(seed, (list, tuple, np.ndarray)):
        first = _check("seed", seed, _spec("int", 0, optional=True))
        return [None if first is None else first + i for i in range(count)]
    if len(seed) != count:
        raise ValueError(f"seed must be None, an integer >= 0, or a list of {count} such numbers (or None), "
                         f"got {len(seed)}: {seed!r:.80}")
    return [_check(f"seed[{i}]", s, _spec("int", 0, optional=True)) for i, s in enumerate(seed)]


def unbatched_keywords(config) -> list:
    """The keywords of ``config`` the vector env does not batch yet, with their values."""
    out = []
    t = config.terrain
    if t.slope_pitch or t.slope_roll or t.roughness:
        out.append("terrain keywords (slope_pitch, slope_roll, roughness)")
    if config.render.mode is not None:
        out.append(f"render_mode={config.render.mode!r}")
    return out


class _Ladders:
    """Speed commands over the robots (``planner="library"`` or a GaitLibrary): each robot's command plan and
    its own :class:`~reference.optimal.ladder.LadderGait` following the plan's schedule, with the single env's
    parts made on it — its reference track (the torso and gain-row extras), torso reference, gain schedule
    and reset sampler — and, per robot per half step, what the single env's ``_command_info`` gives, as rows of
    arrays (a step's command entries, progress target and ``info["command"]`` one gather).

    A ladder is cheap to make (its library's pieces and a dict; about 20 us, and 25 us to follow a schedule),
    and every table made from it is the library's, cached per library (:mod:`biped_envs.gait_tables`): the
    robots' ladders share the task's torque, torso and gain tables (checked here), none is rebuilt.
    """

    def __init__(self, task, count: int):
        from reference.optimal.ladder import LadderGait

        self.source = source = task.commands
        library, config = source.library, task.config
        self.template = template = task.gait
        self.count = count
        self._split = template.split  # every ladder's half steps last the library's Ts
        up, timestep = body_points(task.robot).up_in_torso, config.sim.timestep
        schedule = task.controller.schedule
        self.gaits, self.torsos, self.tracks, self.samplers = [], [], [], []
        for _ in range(count):
            gait = LadderGait(library)
            torso = ReferenceTorso(gait, timestep, up)
            gains = GainSchedule(task.robot, gait, schedule.frequency, schedule.damping, schedule._stance_ankle_gain,
                                 task.dt, schedule.pivoting)
            track = ReferenceTrack(gait, timestep, chunk=task.track.chunk, torques=task.track.with_torques,
                                   extras={"torso": torso.at, "gain_row": gains.rows})
            shared = torso.local is task.torso_reference.local and gains.table is schedule.table and \
                (not track.with_torques or track._torque_table is task.track._torque_table)
            if not shared:
                raise RuntimeError("a robot's ladder rebuilt the library's tables instead of sharing the task's")
            self.gaits.append(gait)
            self.torsos.append(torso)
            self.tracks.append(track)
            self.samplers.append(ResetSampler(gait, config.reset, task.dt))
        self._feasible_speeds = np.array([p.speed for p in library.feasible])
        self._torso = task.torso_reference
        self._over_feet = None  # the ladder's hip-over-feet table, on first use
        self.plans = [None] * count
        self.width = 0
        """Columns of the per-half-step rows: half steps 0 .. width - 1, the last one's values holding beyond
        (every plan's half steps and one more: beyond its schedule a ladder walks its last speed's gait)."""
        self.speed = self.reference_speed = self.grid_speed = np.zeros((count, 0))
        self.pieces = np.zeros((count, 0), dtype=np.int64)
        self._footprints = np.zeros((count, 0, 4, 4))
        self._placed = np.zeros(count, dtype=np.int64)
        """Each robot's half steps whose stance footprints are in ``_footprints`` (the reference lead's)."""
        # a robot never reset walks the ladder's default (its least-cost speed, held)
        default = template.schedule.copy()
        for i in range(count):
            self.begin(i, CommandPlan(self._feasible_speeds[default], default))

    def draw(self, rng, override=None) -> CommandPlan:
        """A robot's episode plan, as the single env's reset draws it (:meth:`CommandSource.draw`)."""
        return self.source.draw(rng, override)

    def begin(self, i: int, plan: CommandPlan) -> None:
        """Robot i's new episode under ``plan``: its ladder follows the schedule; its rows per half step."""
        gait = self.gaits[i]
        gait.follow(plan.schedule)
        self.plans[i] = plan
        width = len(plan.speeds) + 1
        if width > self.width:  # wider rows: the others' last column holds beyond their plans
            extra = width - self.width

            def widen(a):
                tail = a[:, -1:] if a.shape[1] else np.zeros((self.count, 1), dtype=a.dtype)
                return np.concatenate([a, np.repeat(tail, extra, axis=1)], axis=1)

            self.speed, self.reference_speed = widen(self.speed), widen(self.reference_speed)
            self.grid_speed, self.pieces = widen(self.grid_speed), widen(self.pieces)
            self.width = width
        k = np.arange(self.width)
        # the single env's _command_info of each half step: plan.command(k), half_step_speed(k), grid_index(k)
        self.speed[i] = plan.speeds[np.minimum(k, len(plan.speeds) - 1)]
        self.reference_speed[i] = gait.half_step_speed(k)
        self.grid_speed[i] = self._feasible_speeds[gait.grid_index(k)]
        self.pieces[i] = gait.piece_of(k)
        self._placed[i] = 0

    def half_steps(self, times) -> np.ndarray:
        """The half step (N,) of each robot's reference time [s] (``gait.half_step_index``'s arithmetic)."""
        return self._split(times)[0]

    def info(self, k) -> dict:
        """``info["command"]`` of every robot in half step k (N,): fresh arrays (N,)."""
        column, rows = np.minimum(k, self.width - 1), np.arange(self.count)
        return {"speed": self.speed[rows, column], "reference_speed": self.reference_speed[rows, column],
                "grid_speed": self.grid_speed[rows, column], "half_step": np.array(k, dtype=np.int64)}

    def command(self, k) -> np.ndarray:
        """Every robot's commanded speed [m/s] in half step k (N,)."""
        return self.speed[np.arange(self.count), np.minimum(k, self.width - 1)]

    # ------------------------------------------------------------------ the reference lead, over the robots
    def footprints(self, ids, k) -> np.ndarray:
        """(len(ids), 4, 4) robots ``ids``' stance footprints in their half steps k, each its ladder's
        ``footprint(k)``; the half steps not placed yet are composed now (a loop over the robots entering them)."""
        short = k >= self._placed[ids]
        if short.any():
            need = int(k[short].max()) + 1
            if need > self._footprints.shape[1]:
                grown = np.zeros((self.count, max(need, 2 * self._footprints.shape[1]), 4, 4))
                grown[:, :self._footprints.shape[1]] = self._footprints
                self._footprints = grown
            for i, last in zip(ids[short].tolist(), k[short].tolist()):
                gait = self.gaits[i]
                for j in range(int(self._placed[i]), last + 1):
                    self._footprints[i, j] = gait.footprint(j)
                self._placed[i] = last + 1
        return self._footprints[ids, k]

    def _rows(self, ids, local, spacing, times):
        """:meth:`ReferenceTorso._ladder_rows` over robots ``ids`` at their times (len(ids),): each robot's
        ladder table rows (its piece of each half step) and its stance footprints."""
        k, t_step = self._split(times)
        x = t_step / spacing
        i = np.minimum(x.astype(np.int64), local.shape[2] - 2)
        a = (x - i)[:, None]
        p, leg = self.pieces[ids, np.minimum(k, self.width - 1)], k % 2
        rows = (1.0 - a) * local[p, leg, i] + a * local[p, leg, i + 1]
        return rows, self.footprints(ids, k)

    def hip_position(self, ids, times) -> np.ndarray:
        """(len(ids), 3) robots ``ids``' reference hip centres [m] at their times: each robot's
        :meth:`ReferenceTorso.hip_position` (a ladder's), as arrays."""
        torso = self._torso
        local, F = self._rows(ids, torso.local[..., :3], torso.spacing, times)
        return np.einsum("kij,kj->ki", F[:, :3, :3], local) + F[:, :3, 3]

    def hip_over_feet(self, ids, times) -> np.ndarray:
        """(len(ids), 3) robots ``ids``' reference hip over the midpoint of its soles [m] at their times: each
        robot's :meth:`ReferenceTorso.hip_over_feet` (a ladder's), as arrays."""
        if self._over_feet is None:  # the ladder's table, as ReferenceTorso.hip_over_feet makes it (shared)
            gait, spacing = self.template, self._torso.spacing
            self._over_feet = gait_table(gait, ("hip over feet on footprint", spacing),
                                         lambda: ReferenceTorso._build_hip_over_feet_local(gait, spacing))
        spacing, local = self._over_feet
        rows, F = self._rows(ids, local, spacing, times)
        return np.einsum("kij,kj->ki", F[:, :3, :3], rows)


def _copied(info: dict) -> dict:
    """A copy of an info dict's arrays (nested dicts alike): ``final_info`` shares nothing with ``info``."""
    return {key: _copied(value) if isinstance(value, dict) else np.array(value, copy=True)
            for key, value in info.items()}


def _same_step(step: dict, reset: dict, done) -> dict:
    """The masked info of a step in which robots ``done`` were reset, as Gymnasium's SAME_STEP autoreset
    makes it: an entry of both the step's and the reset's info takes the reset's value in the ended
    robots' rows (mask every robot), one of the step's alone is masked out there, one of the reset's alone
    is there only."""
    everyone = np.ones(len(done), dtype=bool)
    out = {}
    for key in list(step) + [k for k in reset if k not in step]:
        if key in step and key in reset:
            a, b = step[key], reset[key]
            if isinstance(a, dict):
                out[key] = _same_step(a, b, done)
            else:
                a, b = np.asarray(a), np.asarray(b)
                out[key] = np.where(done.reshape((-1,) + (1,) * (a.ndim - 1)), b, a)
            out["_" + key] = everyone.copy()
        else:
            value, mask = (step[key], ~done) if key in step else (reset[key], done.copy())
            out[key] = BipedWalkVectorEnv._masked(value, mask) if isinstance(value, dict) else value
            out["_" + key] = mask
    return out


class _World:
    """One world config's parts, shared by the robots in it (the single env's ``_build_world``): its
    randomiser, observation noise (None: off), action noise and push config."""

    def __init__(self, task, config: EnvConfig):
        self.config = config
        self.randomizer = Randomizer(task.robot, config.randomization)
        self.noise_std = self.randomizer.noise_std(task.observation_layout)
        self.action_noise = float(config.randomization.action_noise)
        self.push = config.push
        self.dynamics = {name for name in DYNAMICS if getattr(config.randomization, name)}
        """The physics' entries this world randomises."""


class BipedWalkVectorEnv(VectorEnv):
    """N bipeds tracking a reference gait in MuJoCo, stepped together (module docstring).

    Args:
        num_envs: N, the robots (>= 1).
        robot, planner, **keywords: the single env's keywords (:class:`~biped_envs.config.EnvConfig`);
            ``engine`` is ``"mujoco"``.
        max_episode_steps: [control steps] an episode is truncated after this many (the id's, from
            ``gym.make_vec``; None: never).
        threads: MuJoCo's batch threads (0: every core).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, robot: str = "spejbl", planner="optimal", max_episode_steps=None,
                 threads: int = 0, **keywords):
        count = _check("num_envs", num_envs, _spec("int", 1))
        engine = keywords.pop("engine", "mujoco")
        if engine != "mujoco":
            raise ValueError(f"engine must be 'mujoco' for the native vector env (MuJoCo's batch), got {engine!r}; "
                             "for PyBullet use gym.make_vec(..., vectorization_mode='async')")
        max_episode_steps = _check("max_episode_steps", max_episode_steps, _spec("int", 1, optional=True))
        threads = _check("threads", threads, _spec("int", 0))  # (0: every core)
        # every keyword checked (and the unbatched ones refused) before the task's tables and world are made
        unbatched = unbatched_keywords(EnvConfig.from_kwargs(robot=robot, planner=planner, engine="mujoco", **keywords))
        if unbatched:
            raise ValueError("the vector env does not batch these keywords yet: " + "; ".join(unbatched))
        # the task's parts (gait, tables, control law, reset sampler, layout, spaces) are the single env's:
        # one task, whose per-robot state lives here as arrays
        self.task = BipedWalkEnv(robot, planner, engine="mujoco", **keywords)
        self.physics = None
        self._closed = False
        try:
            self._build(count, max_episode_steps, threads)
        except BaseException:  # what was made is released: a failed construction leaves no thread or world
            self.close_extras()
            raise

    def _build(self, count: int, max_episode_steps, threads: int) -> None:
        """The batch, the per-robot state and the world of a constructed task (``__init__``'s second half)."""
        task = self.task
        self.num_envs, self.max_episode_steps = count, max_episode_steps
        self.config, self.robot, self.gait = task.config, task.robot, task.gait
        self.frame_skip, self.dt = task.frame_skip, task.dt
        self.observation_layout = task.observation_layout
        self.single_observation_space = task.observation_space
        self.single_action_space = task.action_space
        self.observation_space = batch_space(task.observation_space, count)
        self.action_space = batch_space(task.action_space, count)
        self.metadata = dict(self.metadata, render_fps=task.metadata["render_fps"])
        self.render_mode = None
        sim = task.config.sim
        self.physics = MujocoBatch(task.robot, count, sim.timestep, sim.friction_combination, threads)
        # speed commands: each robot its own plan and ladder (None: every robot walks the task's one gait)
        self._ladders = _Ladders(task, count) if task.commands is not None else None
        self.track = BatchTrack(task.track, count, tracks=None if self._ladders is None else self._ladders.tracks)
        controller = task.controller
        self._mode, self._controller = controller.mode, controller
        self._table = controller.schedule.table
        self._free = controller.schedule.free if controller.free_when_airborne else None
        self._low, self._high = self.single_observation_space.low, self.single_observation_space.high
        n = task.robot.n_joints
        self._ticks = np.zeros(count, dtype=np.int64)
        """Each robot's physics tick (its pushes'; the reference's too without the timing action)."""
        self._steps = np.zeros(count, dtype=np.int64)
        # the timing action (the single env's ReferenceClock, as arrays): each robot's reference time in
        # fractional physics ticks and its rate; the window's common count covers the largest rate's step
        clock = task.clock
        self._timed = clock is not None
        self._timing_scale = 0.0 if clock is None else clock.scale
        self._smoothing = 0.0 if clock is None else clock.smoothing
        self._clock_ticks = np.zeros(count)
        self._rates = np.ones(count)
        fs = self.frame_skip
        self._offsets = np.arange(fs + 1, dtype=float)
        self._lookahead = np.arange(1, fs + 1, dtype=float)
        self._clock_count = int(math.floor((2.0 + self._timing_scale) * fs)) + 4
        """A step's window at rate r spans floor(ticks + (1 + r) fs) - floor(ticks) + 2 <= floor((1 + r) fs) + 3
        ticks (r <= 1 + s); one more for the rounding of the points."""
        # the reference lead: each episode's origin in the world (the reference's hip x and the robot's at
        # its first reading), or counted over the feet
        observation = task.config.observation
        self._observes_lead = bool(observation.reference_lead)
        self._lead_over_feet = observation.reference_lead_frame == "feet"
        self._lead_x, self._lead_reference = np.zeros(count), np.full(count, np.nan)
        """Each episode's world origin: the hip's x at its first reading and the reference hip's at its start
        (NaN: not computed yet; on first use, as the single env's)."""
        self._x_prev = np.zeros(count)
        self._reference_now = (np.zeros((count, n)), np.zeros((count, n)))
        self._reference_next = (np.zeros((count, n)), np.zeros((count, n)))
        self._loads = np.zeros((count, 2))
        self._rngs = [None] * count
        self._started = np.zeros(count, dtype=bool)
        self._obs = np.zeros((count, self.observation_layout.size), dtype=np.float32)
        self._all = np.arange(count)
        # the varying world: each robot's world (an index into _worlds: set_world appends one, taken at a
        # robot's next reset), its episode's draw as arrays, its latency FIFO and its push schedule
        self._worlds = [_World(task, task.config)]
        self._world_of = np.full(count, -1, dtype=np.int64)  # none yet: the first reset takes world 0
        self._world_config = task.config
        self._dynamics = set()
        """The physics' entries some robot's world has randomised (set at every reset from then on)."""
        links = task.robot.n_links
        self._mass_scale, self._com_offset = np.ones((count, links)), np.zeros((count, links, 3))
        self._friction_scale, self._motor_strength = np.ones(count), np.ones((count, n))
        self._gain_scale, self._latency = np.ones((count, n)), np.zeros(count, dtype=np.int64)
        self._scales_gains = False  # some robot's gains are scaled (a scale of 1 leaves the others' bits)
        self._fifo = np.zeros((count, 0, self.single_action_space.shape[0]))
        self._fifo_head = np.zeros(count, dtype=np.int64)
        self._delayed = np.zeros(0, dtype=np.int64)  # the robots with a latency
        self._action_noise = np.zeros(count)
        self._action_noisy = np.zeros(0, dtype=np.int64)
        self._noise_std = np.zeros((count, self.observation_layout.size))
        self._observation_noisy = np.zeros(count, dtype=bool)
        self._action_draws = np.empty((count, self.single_action_space.shape[0]))
        self._observation_draws = np.empty((count, self.observation_layout.size))
        self._schedules = [None] * count
        self._push_first = np.full(count, NEVER, dtype=np.int64)
        """Each robot's earliest pending push's first tick: its schedule has nothing to do in a step before it."""
        self._push_dv, self._push_heading = np.zeros(count), np.zeros(count)
        self._push_count = np.zeros(count, dtype=np.int64)
        self._needs_reset = True
        self.frame = None
        """The last :class:`~biped_envs.mujoco_batch.BatchFrame` read of every robot (the single env's ``frame``)."""

    # ------------------------------------------------------------------ the varying world
    @property
    def world_config(self) -> EnvConfig:
        """The config of the world robots take at their next reset (:meth:`set_world`'s last)."""
        return self._world_config

    def set_world(self, **keywords) -> None:
        """Change the varied world — any randomisation and push keywords, as ``gym.make`` takes them (None
        or 0 turns an entry off) — from each robot's next reset on, as the single env's
        :meth:`~biped_envs.walk_env.BipedWalkEnv.set_world` (validated now; another group's keyword
        refused)."""
        table = EnvConfig.keywords()
        other = sorted(k for k in keywords if k not in table or table[k][0] not in WORLD_GROUPS)
        if other:
            raise ValueError(f"set_world takes the randomisation and push keywords only, got {other}")
        self._world_config = self._world_config.replace(**keywords)
        self._worlds.append(_World(self.task, self._world_config))

    def _take_worlds(self, ids) -> None:
        """Robots ``ids`` at a reset take the latest world (a new one: a new push schedule, as the single
        env's ``_take_world``), and the per-step parts of theirs are set."""
        latest = len(self._worlds) - 1
        new = ids[self._world_of[ids] != latest]
        if len(new):
            world = self._worlds[latest]
            self._world_of[new] = latest
            self._dynamics |= world.dynamics
            timestep = self.physics.timestep
            for i in new:
                self._schedules[i] = PushSchedule(world.push, timestep)
            self._push_first[new] = NEVER
            self._push_dv[new], self._push_heading[new], self._push_count[new] = 0.0, 0.0, 0
            self._action_noise[new] = world.action_noise
            self._action_noisy = np.flatnonzero(self._action_noise)
            self._observation_noisy[new] = world.noise_std is not None
            self._noise_std[new] = 0.0 if world.noise_std is None else world.noise_std
            self._scales_gains = self._scales_gains or bool(world.config.randomization.pd_gain_scale)
            longest = world.config.randomization.action_latency
            if longest > self._fifo.shape[1]:  # a longer FIFO (the robots' heads stay below their latencies)
                self._fifo = np.concatenate([self._fifo, np.zeros((self.num_envs, longest - self._fifo.shape[1],
                                                                   self._fifo.shape[2]))], axis=1)

    def _draw_worlds(self, ids, draws) -> None:
        """Robots ``ids``' episode worlds (``draws``, one WorldDraw each) into the arrays and the physics."""
        self._mass_scale[ids] = np.stack([d.mass_scale for d in draws])
        self._com_offset[ids] = np.stack([d.com_offset for d in draws])
        self._friction_scale[ids] = [d.friction_scale for d in draws]
        self._motor_strength[ids] = np.stack([d.motor_strength for d in draws])
        self._gain_scale[ids] = np.stack([d.pd_gain_scale for d in draws])
        self._latency[ids] = [d.action_latency for d in draws]
        self._delayed = np.flatnonzero(self._latency)
        self._fifo[ids] = 0.0  # filled with zero actions
        self._fifo_head[ids] = 0
        # the physics' entries any world has changed, nominal where a robot's world has them off (the
        # single env's world brought back to the nominal): stale inertias are set_const at physics.reset
        physics, dynamics = self.physics, self._dynamics
        if "mass_scale" in dynamics:
            physics.set_mass_scales(ids, self._mass_scale[ids])
        if "com_offset" in dynamics:
            physics.set_com_offsets(ids, self._com_offset[ids])
        if "friction_scale" in dynamics:
            physics.set_friction_scales(ids, self._friction_scale[ids])
        if "motor_strength" in dynamics:
            physics.set_torque_limit_scales(ids, self._motor_strength[ids])

    def _reset_pushes(self, ids, singles) -> None:
        """Robots ``ids``' push schedules at their reset, as the single env's (after the world: a push's force
        is for the robot's drawn mass; the random schedule's first push drawn from the robot's generator)."""
        masses = self.physics.batch.expanded("body_mass")
        bodies = self.physics.template.bodies
        nominal = None
        for i in ids:  # per robot: its schedule draws from its generator
            schedule = self._schedules[i]
            single = None if singles is None else singles[i]
            if schedule.random or single is not None:
                if masses is None:
                    nominal = float(self.physics.template.model.body_mass[bodies].sum()) if nominal is None \
                        else nominal
                    mass = nominal
                else:
                    mass = float(masses[i][bodies].sum())  # as MujocoSim.total_mass sums one robot's
                schedule.reset(self._rngs[i], mass, single)
            elif schedule.active:
                schedule.reset(self._rngs[i], 0.0)  # the last episode's single push is over
            else:
                continue  # the single env keeps the schedule's count and last push
            self._push_first[i] = min((entry[1] for entry in schedule._pushes), default=NEVER)
            self._push_dv[i], self._push_heading[i], self._push_count[i] = 0.0, 0.0, 0

    def _push_forces(self):
        """The pushes' forces of the step, (N, k, 3) [N] (None when no robot is pushed), and each robot's
        ``info["push"]``. Only the robots whose earliest pending push starts before the step's end run their
        schedules (a push acts or ends in the step), as the single env's, robot by robot (few)."""
        fs, count = self.frame_skip, self.num_envs
        active, force = np.zeros(count, dtype=bool), np.zeros((count, 3))
        external = None
        for i in np.flatnonzero(self._push_first < self._ticks + fs):
            schedule = self._schedules[i]
            forces = schedule.forces(int(self._ticks[i]), fs)
            self._push_first[i] = min((entry[1] for entry in schedule._pushes), default=NEVER)
            if forces is not None:
                if external is None:
                    external = np.zeros((count, fs, 3))
                external[i] = forces
            row = schedule.info(forces)
            active[i], force[i] = row["active"], row["force"]
            self._push_dv[i], self._push_heading[i], self._push_count[i] = row["dv"], row["heading"], row["count"]
        info = {"active": active, "force": force, "dv": self._push_dv.copy(), "heading": self._push_heading.copy(),
                "count": self._push_count.copy()}
        return external, info

    def _delay_and_noise(self, actions) -> np.ndarray:
        """The actions applied: each robot's from its latency FIFO (the action given d steps before), then its
        actuation noise (drawn from its generator, a loop over the noisy robots), clipped to [-1, 1]."""
        rows = self._delayed
        if len(rows):
            heads = self._fifo_head[rows]
            given = actions[rows]
            actions[rows] = self._fifo[rows, heads]
            self._fifo[rows, heads] = given
            self._fifo_head[rows] = (heads + 1) % self._latency[rows]
        rows = self._action_noisy
        if len(rows):
            noise, rngs = self._action_draws[:len(rows)], self._rngs
            for i, out in zip(rows.tolist(), noise):  # each robot's own draws, from its generator (one call each)
                rngs[i].standard_normal(out=out)
            actions[rows] = np.minimum(np.maximum(actions[rows] + self._action_noise[rows, None] * noise, -1.0), 1.0)
        return actions

    def _observation_noise(self, observations, ids) -> None:
        """The sensors' noise on robots ``ids``' observations (those with noise on: each robot's draws from its
        generator, a loop over them), in place, clipped into the space as the single env's."""
        ids = ids[self._observation_noisy[ids]]
        if not len(ids):
            return
        noise, rngs = self._observation_draws[:len(ids)], self._rngs
        for i, out in zip(ids.tolist(), noise):  # each robot's own draws, from its generator (one call each)
            rngs[i].standard_normal(out=out)
        every = len(ids) == self.num_envs  # (ids ascending: then every robot, in order)
        noise *= self._noise_std if every else self._noise_std[ids]
        noisy = observations if every else observations[ids]
        noisy += noise.astype(np.float32)
        np.minimum(np.maximum(noisy, self._low, out=noisy), self._high, out=noisy)
        if not every:
            observations[ids] = noisy

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed=None, options=None):
        """Reset every robot (or those of ``options["reset_mask"]``, (N,) bool): robot i seeded ``seed + i``
        (a list: one seed each; None: each goes on with its own generator, fresh ones at the first reset).
        ``options["push"]``: a single push (the single env's, :meth:`biped_envs.pushes.Push.from_options`)
        for every robot reset, or a list of N (a push's dict or None each). Returns (observations (N, size),
        info of the reset robots); the robots not reset keep their last observation."""
        count = self.num_envs
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        unknown = sorted(set(options) - RESET_OPTIONS)
        if unknown:
            raise ValueError(f"reset options must be among {sorted(RESET_OPTIONS | {'reset_mask'})}, got {unknown}")
        singles = self._single_pushes(options.pop("push")) if "push" in options else None
        plans = self._command_plans(options.pop("command")) if "command" in options else None
        if mask is None:
            mask = np.ones(count, dtype=bool)
        mask = np.asarray(mask)
        if mask.dtype != bool or mask.shape != (count,):
            raise ValueError(f"options['reset_mask'] must be a bool array of shape ({count},), got {mask!r:.80}")
        seeds = _robot_seeds(seed, count)
        unstarted = ~self._started & ~mask
        if unstarted.any():
            raise ValueError(f"options['reset_mask'] leaves out robots {np.flatnonzero(unstarted).tolist()[:10]}, "
                             "never reset: a robot's first reset starts its episode (reset them too)")
        ids = np.flatnonzero(mask)
        for i in ids:
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = gym.utils.seeding.np_random(seeds[i])
        self._reset_robots(ids, singles, plans)
        frame = self.physics.read()
        self.frame = frame
        self._start_leads(ids, frame)
        obs, _ = self._observation(frame)
        self._observation_noise(obs, ids)
        self._obs[ids] = obs[ids, :]
        self._x_prev[ids] = frame.hip[ids, 0]
        self._loads[ids] = frame.foot_forces[ids] * self.task._inverse_weight
        self._needs_reset = False
        return self._obs.copy(), self._masked(self._reset_info(), mask)

    def _reset_info(self) -> dict:
        """The info a reset gives, for every robot (arrays (N, ...)): the reference's time, the episode's world,
        the reference's rate (the timing action) and command (speed commands)."""
        info = {"time": self.track.time(self._reference_ticks()), "randomization": self._world_info()}
        if self._timed:
            info["reference_rate"] = self._rates.copy()
        if self._ladders is not None:
            info["command"] = self._ladders.info(self._command_half_steps)
        return info

    def _command_plans(self, option) -> list:
        """``options["command"]`` as one CommandPlan or None (the robot draws its own) per robot, each checked
        as the single env checks its option (ValueError naming what is wrong, before any robot is reset): a
        speed [m/s] or a flat sequence of speeds per half step for every robot reset, or a list of N — each a
        speed, a sequence, or None (its configured source) — with some entry a sequence or None (a flat list
        of numbers is one schedule: per robot constants are [[v0], [v1], ...]; a 2-D array's rows, per robot)."""
        if self._ladders is None:
            raise ValueError(f'options["command"] is for a speed-command env (planner="library"); this env walks '
                             f"one gait at {self.gait.speed:.4f} m/s")
        count = self.num_envs
        if option is None:  # as the single env's: no override, every robot draws from its source
            return None
        if isinstance(option, np.ndarray):
            option = option.tolist()
        per_robot = isinstance(option, (list, tuple)) and any(
            entry is None or isinstance(entry, (list, tuple, np.ndarray)) for entry in option)
        if not per_robot:
            return [self._ladders.draw(None, option)] * count  # (an override draws nothing from the generator)
        if len(option) != count:
            raise ValueError(f'options["command"] per robot must be a list of {count} (a speed, a list of speeds '
                             f"per half step, or None each), got {len(option)} entries: {option!r:.80}")
        return [None if entry is None else self._ladders.draw(None, entry) for entry in option]

    def _single_pushes(self, option) -> list:
        """``options["push"]`` as one Push or None per robot (ValueError naming what is wrong)."""
        count = self.num_envs
        if isinstance(option, dict):
            push = Push.from_options(option)
            return [push] * count
        if not isinstance(option, (list, tuple)) or len(option) != count:
            raise ValueError(f"options['push'] must be a push's dict (every robot reset) or a list of {count} "
                             f"(a push's dict or None each), got {option!r:.80}")
        return [None if entry is None else Push.from_options(entry) for entry in option]

    def _reset_robots(self, ids, singles=None, plans=None) -> None:
        """New episodes of robots ``ids`` from their generators, as the single env's reset draws them in its
        order, robot by robot (its draws are the robot's own): under speed commands its command plan (``plans``:
        a CommandPlan of the reset option or None per robot) and its ladder's schedule, a start phase and a
        perturbed state on the reference, the episode's world, then its pushes (``singles``: a single push or
        None per robot)."""
        if len(ids) == 0:
            return
        self._take_worlds(ids)
        task, fs, ladders = self.task, self.frame_skip, self._ladders
        sampler, gait, timestep = task.reset_sampler, self.gait, task.config.sim.timestep
        starts, draws = [], []
        t0s = np.empty(len(ids))
        worlds, world_of = self._worlds, self._world_of
        for row, i in enumerate(ids):
            rng = self._rngs[i]
            if ladders is not None:  # the plan first (the single env's reset), then the robot's own ladder
                plan = None if plans is None else plans[i]
                ladders.begin(i, ladders.draw(rng) if plan is None else plan)
                sampler, gait = ladders.samplers[i], ladders.gaits[i]
            t0 = sampler.phase(rng)
            q_ref, qd_ref, _ = gait.sample(np.array([t0, t0 + fs * timestep]))
            starts.append(sampler.state(rng, t0, q_ref[0], qd_ref[0]))
            t0s[row] = t0
            self._reference_now[0][i], self._reference_now[1][i] = q_ref[0], qd_ref[0]
            self._reference_next[0][i], self._reference_next[1][i] = q_ref[1], qd_ref[1]
            randomizer = worlds[world_of[i]].randomizer
            draws.append(randomizer.draw(rng) if randomizer.enabled else randomizer.nominal())
        self.track.start(ids, t0s)
        self._ticks[ids] = 0
        self._clock_ticks[ids], self._rates[ids] = 0.0, 1.0  # the clock's start: tick 0, rate 1
        self._steps[ids] = 0
        self._draw_worlds(ids, draws)
        self.physics.reset(ids, np.stack([s.q for s in starts]), np.stack([s.qd for s in starts]),
                           np.stack([s.root_pose for s in starts]), np.stack([s.root_twist for s in starts]))
        self._reset_pushes(ids, singles)
        self._started[ids] = True

    def step(self, actions):
        if self._needs_reset or not self._started.all():
            raise gym.error.ResetNeeded("call reset() before step() (every robot reset once)")
        actions = self._delay_and_noise(self._check_actions(actions))
        task, fs = self.task, self.frame_skip
        # the command the step is taken under (the observation's before it): the progress term's target
        commanded = None if self._ladders is None else self._ladders.command(self._command_half_steps)
        if self._timed:  # the last entry sets the reference's rate over the step; the others act on the joints
            window, torso = self._advance_clocks(actions[:, -1])
            actions = actions[:, :-1]
        else:
            window = self.track.window(self._ticks, 2 * fs + 1)
            torso = window["torso"][:, fs]
        q_refs, qd_refs = window["q"], window["qd"]
        external, push = self._push_forces()
        taus = self._control(actions, window, external)
        self._ticks += fs
        self._steps += 1
        self._reference_now = (q_refs[:, fs], qd_refs[:, fs])
        self._reference_next = (q_refs[:, 2 * fs], qd_refs[:, 2 * fs])
        frame = self.physics.read()
        obs, nonfinite = self._observation(frame)
        self._observation_noise(obs, self._all)
        status = self._status(frame, torso, nonfinite)
        scaled = (taus * task._inverse_torque_limits).reshape(self.num_envs, -1)
        torque_cost = np.einsum("ij,ij->i", scaled, scaled) / scaled.shape[1]
        rewards, terms = self._rewards(frame, status, torque_cost, commanded)
        terminated = status["fall"] | status["ground_contact"] | status["diverged"]
        truncated = np.zeros(self.num_envs, dtype=bool) if self.max_episode_steps is None else \
            self._steps >= self.max_episode_steps  # as TimeLimit: also on a step that terminates
        flat = taus.reshape(self.num_envs, -1)
        info = dict(status, reward_terms=terms, time=self.track.time(self._reference_ticks()),
                    torques=taus[:, -1].copy(),
                    torque_square_integral=np.einsum("ij,ij->i", flat, flat) * self.physics.timestep,
                    push=push)
        if self._timed:
            info["reference_rate"] = self._rates.copy()
        if self._ladders is not None:
            info["command"] = self._ladders.info(self._command_half_steps)
        self._x_prev = frame.hip[:, 0].copy()
        self._loads = frame.foot_forces * task._inverse_weight
        everyone = np.ones(self.num_envs, dtype=bool)
        done = terminated | truncated
        if done.any():  # SAME_STEP autoreset: the ended episodes' last observation and info, then new ones
            ids = np.flatnonzero(done)
            final_obs, final_info = obs.copy(), self._masked(_copied(info), done)
            self._reset_robots(ids)
            frame = self.physics.read()
            self._start_leads(ids, frame)
            new_obs, _ = self._observation(frame)
            self._observation_noise(new_obs, ids)
            obs[ids, :] = new_obs[ids, :]
            self._x_prev[ids] = frame.hip[ids, 0]
            self._loads[ids] = frame.foot_forces[ids] * task._inverse_weight
            # Gymnasium's SAME_STEP: an ended robot's row holds its reset's info (its step's entries masked
            # out, the reset's in), the others' their step's
            info = _same_step(info, self._reset_info(), done)
            info.update(final_obs=final_obs, _final_obs=done.copy(), final_info=final_info, _final_info=done.copy())
            self._obs, self.frame = obs.copy(), frame
            return obs, rewards, terminated, truncated, info
        self._obs, self.frame = obs.copy(), frame
        return obs, rewards, terminated, truncated, self._masked(info, everyone)

    # ------------------------------------------------------------------ the task, over the robots
    @property
    def _command_half_steps(self) -> np.ndarray:
        """Under speed commands, the half step (N,) each robot's reference is in now, at the single env's
        ``_reference_tick()`` (its physics tick, or its timing clock's nearest whole one)."""
        ticks = np.floor(self._clock_ticks + 0.5).astype(np.int64) if self._timed else self._ticks
        return self._ladders.half_steps(self.track.time(ticks))

    @property
    def reference_ticks(self) -> np.ndarray:
        """(N,) each robot's reference time now in physics ticks since its episode's start: its physics tick,
        or with the timing action its clock's (a float)."""
        return np.array(self._reference_ticks(), dtype=float)

    @property
    def ladders(self):
        """Under speed commands, the robots' own ladders, plans and command rows (None otherwise)."""
        return self._ladders

    def _reference_ticks(self) -> np.ndarray:
        """Each robot's reference time now in physics ticks (N,): its physics tick, or its timing clock's (float)."""
        return self._clock_ticks if self._timed else self._ticks

    def _advance_clocks(self, timing):
        """One control step of every robot's reference clock at the rate 1 + s ``timing`` (N,) (after the
        rate's lag), as :meth:`~biped_envs.timing.ReferenceClock.advance` over the robots: the reference's
        window (the dict of :meth:`_control`: q, qd (N, 2 fs + 1, n) at the substeps, the step's end and one
        control step later at rate 1, qd x the rate up to the step's end; tau (N, 2 fs + 1, n); the gain rows
        (N, fs) at the nearest ticks), and the torso reference (N, 4) at the clock's nearest tick after the
        step; the clocks then stand at the step's end."""
        fs, rows = self.frame_skip, self._all[:, None]
        rate = 1.0 + self._timing_scale * timing
        if self._smoothing:  # a first-order lag towards the action's rate
            rate = self._rates + (1.0 - self._smoothing) * (rate - self._rates)
        points = np.empty((self.num_envs, 2 * fs + 1))
        points[:, :fs + 1] = self._clock_ticks[:, None] + rate[:, None] * self._offsets
        points[:, fs + 1:] = points[:, fs:fs + 1] + self._lookahead
        first = np.floor(points[:, 0]).astype(np.int64)
        counts = np.floor(points[:, -1]).astype(np.int64) - first + 2  # each robot's own window, as the clock's
        track = self.track.window(first, max(self._clock_count, int(counts.max())), counts)
        x = points - first[:, None]
        i = np.minimum(x.astype(np.int64), (counts - 2)[:, None])
        a = (x - i)[:, :, None]
        j = i + 1

        def linear(values):
            low = values[rows, i]
            return low + a * (values[rows, j] - low)

        window = {"q": linear(track["q"]), "qd": linear(track["qd"])}
        window["qd"][:, :fs + 1] *= rate[:, None, None]
        if "tau" in track:
            window["tau"] = linear(track["tau"])
        window["gain_row"] = track["gain_row"][rows, np.floor(x[:, :fs] + 0.5).astype(np.int64)]
        self._clock_ticks, self._rates = points[:, fs].copy(), rate
        nearest = np.floor(self._clock_ticks + 0.5).astype(np.int64)  # the clock's tick: within the window
        torso = track["torso"][self._all, nearest - first]
        return window, torso

    def _start_leads(self, ids, frame) -> None:
        """The world lead's origin of robots ``ids``' new episodes at their first reading ``frame`` (the single
        env's ``_lead_origin``): the hip's x; the reference hip's at the episode's start on first use."""
        self._lead_x[ids] = frame.hip[ids, 0]
        self._lead_reference[ids] = np.nan

    def reference_leads(self) -> np.ndarray:
        """(N,) [m] each robot's reference lead now — the single env's
        :meth:`~biped_envs.walk_env.BipedWalkEnv.reference_lead` over the robots (the observation's last entry
        with ``observe_reference_lead``, in float64), counted as ``reference_lead_frame`` says."""
        if self._needs_reset:
            raise gym.error.ResetNeeded("call reset() before reference_leads()")
        return self._reference_leads(self.frame, self.track.time(self._reference_ticks()))

    def _reference_leads(self, frame, times) -> np.ndarray:
        """(N,) [m] each robot's reference lead at the reference's times ``times`` (N,) and ``frame``, as the
        single env's :meth:`~biped_envs.walk_env.BipedWalkEnv.reference_lead`: in the world, the reference's x
        run since the episode's start minus the hip's; over the feet, the hip's x over the midpoint of the
        soles' centres, the reference's minus the robot's."""
        torso, hip_x, ladders = self.task.torso_reference, frame.hip[:, 0], self._ladders
        if ladders is None:  # one gait: the task's torso reference over every robot's time
            def hip_position(ids, t):
                return torso.hip_position(t)

            def hip_over_feet(t):
                return torso.hip_over_feet(t)
        else:  # each robot's own ladder (its pieces and footprints), as arrays
            hip_position = ladders.hip_position

            def hip_over_feet(t):
                return ladders.hip_over_feet(self._all, t)
        if self._lead_over_feet:
            corners = frame.sole_corners_xy[..., 0].reshape(self.num_envs, -1)  # right's corners, then left's
            feet_x = corners[:, 0]
            for k in range(1, corners.shape[1]):  # summed in the single env's order (as many per foot)
                feet_x = feet_x + corners[:, k]
            feet_x = feet_x / corners.shape[1]
            return hip_over_feet(times)[:, 0] - (hip_x - feet_x)
        pending = np.isnan(self._lead_reference)
        if pending.any():  # the reference hip at the episodes' starts (tick 0: the reference's t0)
            ids = np.flatnonzero(pending)
            self._lead_reference[ids] = hip_position(ids, self.track.t0[ids])[:, 0]
        return (hip_position(self._all, times)[:, 0] - self._lead_reference) - (hip_x - self._lead_x)

    def _check_actions(self, actions) -> np.ndarray:
        shape = self.action_space.shape
        a = np.asarray(actions)
        if a.dtype.kind not in "fiu":
            raise ValueError(f"actions must be real numbers (a float or integer array of shape {shape}), got dtype "
                             f"{a.dtype}")
        if a.shape != shape:
            raise ValueError(f"actions must have shape {shape} (num_envs, action size), got {a.shape}")
        a = a.astype(float)
        finite = np.isfinite(a).all(axis=1)
        if not finite.all():
            bad = np.flatnonzero(~finite)
            raise ValueError(f"actions must be finite: robots {bad.tolist()[:10]} have {a[bad[0]]}")
        return np.minimum(np.maximum(a, -1.0), 1.0)

    def _control(self, actions, window, external=None) -> np.ndarray:
        """One control step of every robot's control law (:class:`~biped_envs.control.ControlLaw`, as
        arrays) with the pushes' forces ``external`` (N, k, 3) (or None): its torques at each substep (N, k, n)."""
        fs, n, mode, law = self.frame_skip, self.robot.n_joints, self._mode, self._controller
        if mode == "torque":
            command = actions * law.torque_limits  # the robot's limits: motor strength clips, not scales
            return self.physics.step_pd(np.repeat(command[:, None], fs, axis=1), None, external)
        rows = window["gain_row"][:, :fs]
        # a robot whose gain row holds over the step has one matrix (N, n, 2n); one whose stance changes in
        # it, one per substep — each robot's bias made as the single env makes it (the same products in the
        # same order: its state bit for bit)
        changing = rows[:, 0] != rows[:, -1]
        table = self._table
        G = table[rows[:, 0]]
        if self._free is not None:  # the free-floating gains for robots in the air
            airborne = ~(self._loads[:, 0] + self._loads[:, 1] >= AIRBORNE)
            if airborne.any():
                G[airborne] = self._free[rows[airborne, 0]]
        if self._scales_gains:  # each joint's row of [Kp | Kd] x its draw (x 1, the same bits, where off)
            G *= self._gain_scale[:, :, None]
        count = self.num_envs
        if mode == "pd":
            targets = np.concatenate([law.pd_center + actions * law.pd_half_range, np.zeros((count, n))], axis=1)
            bias = np.repeat(np.matmul(G, targets[:, :, None])[:, None, :, 0], fs, axis=1)
        else:
            targets = np.concatenate([window["q"][:, :fs] + law.config.residual_scale * actions[:, None],
                                      window["qd"][:, :fs]], axis=2)
            bias = np.matmul(targets, G.transpose(0, 2, 1))
        if changing.any():
            ids = np.flatnonzero(changing)
            G_steps = table[rows[ids]] if self._free is None else \
                np.where(airborne[ids, None, None, None], self._free[rows[ids]], table[rows[ids]])
            if self._scales_gains:
                G_steps = G_steps * self._gain_scale[ids, None, :, None]
            if mode == "pd":
                bias[ids] = np.matmul(G_steps, targets[ids][:, None, :, None])[..., 0]
            else:
                bias[ids] = np.einsum("nkij,nkj->nki", G_steps, targets[ids])
            G = np.repeat(G[:, None], fs, axis=1)
            G[ids] = G_steps
        if mode != "pd" and law.uses_feedforward:
            bias = bias + window["tau"][:, :fs]
        return self.physics.step_pd(bias, G, external)

    def _observation(self, frame):
        """(observations (N, size) float32, which robots' were non-finite or out of bounds)."""
        task, count = self.task, self.num_envs
        quat = np.where(frame.torso_quaternion[:, 3:] >= 0, frame.torso_quaternion, -frame.torso_quaternion)
        ticks = self._reference_ticks()
        times = self.track.time(ticks + self.frame_skip)
        phase = 2 * np.pi * np.mod(times / self.gait.period, 1.0)
        scale = task._inverse_weight
        q_ref, qd_ref = self._reference_next
        parts = [frame.q, frame.qd, quat, frame.torso_angular_velocity, frame.hip[:, 2:3], frame.hip_velocity,
                 frame.foot_forces * scale, np.sin(phase)[:, None], np.cos(phase)[:, None], q_ref, qd_ref]
        if self._ladders is not None:  # the command of the half step each robot's reference is in now
            ladders = self._ladders
            column = np.minimum(self._command_half_steps, ladders.width - 1)
            parts += [ladders.speed[self._all, column, None], ladders.reference_speed[self._all, column, None]]
        if self._observes_lead:
            parts.append(self._reference_leads(frame, self.track.time(ticks))[:, None])
        obs = np.concatenate(parts, axis=1).astype(np.float32)
        nonfinite = ~((obs >= self._low) & (obs <= self._high)).all(axis=1)
        if nonfinite.any():
            obs[nonfinite, :] = np.clip(np.nan_to_num(obs[nonfinite, :], nan=0.0), self._low, self._high)
        if obs.shape != (count, self.observation_layout.size):
            raise RuntimeError(f"observation shape {obs.shape} differs from the layout's")
        return obs, nonfinite

    def _status(self, frame, torso_reference, nonfinite) -> dict:
        robot, term = self.robot, self.config.termination
        down = frame.foot_forces > 0
        polygons, sizes = support_polygons(frame.sole_corners_xy, down)
        margin = zmp_margins(frame.cop, polygons, sizes, planar=bool(robot.planar))
        ref_height, u = torso_reference[:, 0], torso_reference[:, 1:4]
        cosine = np.einsum("ij,ij->i", frame.torso_up, u) / np.sqrt(np.einsum("ij,ij->i", u, u))
        tilt = np.arccos(np.minimum(np.maximum(cosine, -1.0), 1.0))
        v = frame.base_velocity
        diverged = nonfinite | ~(np.einsum("ij,ij->i", v, v) <= 100.0) | frame.engine_reset
        hip_height = frame.hip[:, 2]
        fall = (hip_height < term.fall_height * ref_height) | (tilt > term.fall_tilt)
        error = frame.q - self._reference_now[0]
        return {"fall": fall, "ground_contact": frame.ground_contact.copy(), "diverged": diverged,
                "zmp": frame.cop.copy(), "support_polygon": polygons, "support_polygon_size": sizes,
                "zmp_margin": margin, "hip_centre": frame.hip.copy(), "reference_hip_height": ref_height.copy(),
                "q_error": np.sqrt(np.einsum("ij,ij->i", error, error) / robot.n_joints),
                "foot_forces": frame.foot_forces.copy(), "torso_tilt": tilt}

    def _rewards(self, frame, status, torque_cost, commanded=None):
        """(rewards (N,), {term: (N,)}): the single env's named terms (:mod:`biped_envs.rewards`) as arrays;
        ``commanded`` (N,) [m/s]: under speed commands, the progress term's target (the step's command)."""
        task, config = self.task, self.config.reward
        scales = config.scales
        qd_error = frame.qd - self._reference_now[1]
        e_qd = np.einsum("ij,ij->i", qd_error, qd_error) / self.robot.n_joints
        speed = (frame.hip[:, 0] - self._x_prev) / self.dt
        reference_speed = task._reference_speed if commanded is None else commanded
        height_error = frame.hip[:, 2] - status["reference_hip_height"]
        margin = status["zmp_margin"]
        values = {
            "tracking_joint_position": np.exp(-scales.tracking_joint_position * status["q_error"] ** 2),
            "tracking_joint_velocity": np.exp(-scales.tracking_joint_velocity * e_qd),
            "tracking_torso": np.exp(-scales.tracking_torso * ((height_error / task._leg) ** 2
                                                                 + status["torso_tilt"] ** 2)),
            "progress": np.exp(-((speed - reference_speed) / reference_speed) ** 2),
            "alive": np.ones(self.num_envs),
            "zmp_margin": np.where(np.isnan(margin), -1.0, margin / self.robot.foot_length),
            "torque": torque_cost}
        if tuple(values) != TERMS:
            raise RuntimeError(f"the batched reward's terms {tuple(values)} differ from {TERMS}")
        terms = weighted_terms(config.weights, values)
        total = np.zeros(self.num_envs)
        for value in terms.values():
            total = total + value
        return total, terms

    # ------------------------------------------------------------------ info
    def _world_info(self) -> dict:
        """``info["randomization"]``: every robot's episode world (nominal where an entry is off), fresh arrays."""
        return {"mass_scale": self._mass_scale.copy(), "com_offset": self._com_offset.copy(),
                "friction_scale": self._friction_scale.copy(), "motor_strength": self._motor_strength.copy(),
                "pd_gain_scale": self._gain_scale.copy(), "action_latency": self._latency.copy()}

    @staticmethod
    def _masked(info: dict, mask) -> dict:
        """Gymnasium's vector info: each entry beside its ``_key`` mask (nested dicts alike)."""
        out = {}
        for key, value in info.items():
            out[key] = BipedWalkVectorEnv._masked(value, mask) if isinstance(value, dict) else value
            out["_" + key] = mask.copy()
        return out

    # ------------------------------------------------------------------ lifecycle
    def close_extras(self, **kwargs):
        if not self._closed:
            if self.physics is not None:
                self.physics.close()
            self.task.close()
            self._closed = True

