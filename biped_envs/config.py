"""The environment's configuration: one tree of frozen dataclasses, validated in one place.

Groups: :class:`SimConfig`, :class:`ControlConfig`, :class:`ResetConfig`, :class:`TerminationConfig`,
:class:`RewardConfig` (weights and kernel scales), :class:`RandomizationConfig`, :class:`PushConfig`,
:class:`TerrainConfig`, :class:`CommandConfig` and :class:`RenderConfig`, under :class:`EnvConfig`.
Every field is also a flat ``gym.make`` keyword (its name, or the one in its metadata):

>>> from biped_envs.config import EnvConfig
>>> config = EnvConfig.from_kwargs(robot="planar7", frame_skip=5, torque=0.1)
>>> config.sim.frame_skip, config.reward.weights.torque
(5, 0.1)

A bad value raises ``ValueError`` naming the keyword, the value and what is allowed; bools must be
bools and numbers numbers (a string, a bool for a number, NaN or inf are refused).
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, fields, replace

import numpy as np

from reference.gait import ReferenceGait
from reference.robots import ROBOT_NAMES, get_robot

from .observation import OBSERVATION_ENTRIES
from .registry import ROBOT_ENVS

PLANNER_NAMES = ("optimal", "lipm", "cubic", "library")
CONTROL_MODES = ("torque", "pd", "residual")
RENDER_MODES = (None, "rgb_array", "human")
MAX_IMAGE_SIDE = 4096
"""[pixels] the largest render width or height (PyBullet's renderer aborts the process on sizes it
cannot allocate)."""


def _spec(kind, low=None, high=None, *, keyword=None, low_open=False, high_open=False, choices=None,
          optional=False):
    """Field metadata: the check of a value and the flat keyword that sets it."""
    return {"kind": kind, "low": low, "high": high, "low_open": low_open, "high_open": high_open,
            "choices": choices, "optional": optional, "keyword": keyword}


def _interval_text(spec) -> str:
    lo, hi = spec["low"], spec["high"]
    left = "(" if spec["low_open"] else "["
    right = ")" if spec["high_open"] or hi is None else "]"
    return f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"


def _describe(spec) -> str:
    kind = spec["kind"]
    if kind == "bool":
        text = "a bool (True or False)"
    elif kind == "choice":
        text = f"one of {spec['choices']}"
    elif kind == "range":
        text = f"a pair (low, high) of finite numbers in {_interval_text(spec)} with low <= high"
    elif kind == "command":
        text = ('"random", a speed [m/s] > 0 (a finite number), or a pair (low, high) of speeds with '
                "0 < low <= high")
    elif kind == "noise":
        text = (f"a mapping of observation entries {spec['choices']} to standard deviations, finite numbers "
                ">= 0 (in each entry's unit)")
    else:
        noun = "an integer" if kind == "int" else "a finite number"
        if spec["low"] is None and spec["high"] is None:
            text = noun
        else:
            text = f"{noun} in {_interval_text(spec)}"
    return text + (" or None" if spec["optional"] else "")


def _check(keyword: str, value, spec):
    """The value, converted to its plain Python type; ValueError naming ``keyword`` otherwise."""
    if value is None and spec["optional"]:
        return None
    kind = spec["kind"]
    bad = ValueError(f"{keyword} must be {_describe(spec)}, got {value!r} ({type(value).__name__})")
    if kind == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise bad
        return bool(value)
    if kind == "choice":
        if not isinstance(value, str) or value not in spec["choices"]:
            raise bad
        return value
    if kind == "range":
        if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__len__") or len(value) != 2:
            raise bad
        number = dict(spec, kind="float", optional=False)
        try:
            low, high = (_check(keyword, v, number) for v in value)
        except ValueError:
            raise bad from None
        if low > high:
            raise bad
        return (low, high)
    if kind == "command":
        if isinstance(value, str):
            if value != "random":
                raise bad
            return value
        positive = _spec("float", 0.0, low_open=True)
        if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
            try:
                return _check(keyword, value, positive)
            except ValueError:
                raise bad from None
        try:
            return _check(keyword, value, dict(positive, kind="range"))
        except ValueError:
            raise bad from None
    if kind == "noise":
        items = value.items() if isinstance(value, dict) else value
        try:
            pairs = [(name, _check(keyword, std, _spec("float", 0.0))) for name, std in items]
        except (TypeError, ValueError):
            raise bad from None
        if any(name not in spec["choices"] for name, _ in pairs) or len({n for n, _ in pairs}) != len(pairs):
            raise bad
        return tuple(sorted(pairs))
    # numbers: a bool is not a number here, nor is a numeric string
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise bad
    if kind == "int":
        if not isinstance(value, numbers.Integral):
            raise bad
        value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise bad
    lo, hi = spec["low"], spec["high"]
    if lo is not None and (value < lo or (spec["low_open"] and value == lo)):
        raise bad
    if hi is not None and (value > hi or (spec["high_open"] and value == hi)):
        raise bad
    return value


class _Validated:
    """Checks (and normalises) every field of a config dataclass against its metadata when built."""

    def __post_init__(self):
        for f in fields(self):
            if "kind" in f.metadata:
                keyword = f.metadata["keyword"] or f.name
                object.__setattr__(self, f.name, _check(keyword, getattr(self, f.name), f.metadata))


ENGINES = ("pybullet", "mujoco")
"""The physics engines the envs run on (``engine``)."""


@dataclass(frozen=True)
class SimConfig(_Validated):
    """The physics."""

    timestep: float = field(default=0.001, metadata=_spec("float", 0.0, 0.02, low_open=True, keyword="sim_timestep"))
    """Physics step [s] (keyword ``sim_timestep``)."""
    frame_skip: int = field(default=10, metadata=_spec("int", 1, 1000))
    """Physics steps per action: the control step is ``frame_skip x sim_timestep``."""
    friction_combination: str = field(default="exact", metadata=_spec("choice", choices=("exact", "product")))
    """``exact``: the soles slide on the ground at the robot's friction coefficient mu; ``product``: at
    mu^2, as the v1 envs did (PyBullet multiplies the two bodies' coefficients and v1 gave both mu)."""
    engine: str = field(default="pybullet", metadata=_spec("choice", choices=ENGINES))
    """The physics engine: ``pybullet`` (:mod:`biped_envs.sim`) or ``mujoco`` (:mod:`biped_envs.mujoco_sim`),
    the same robot, task and control law on either."""


@dataclass(frozen=True)
class ControlConfig(_Validated):
    """What an action means (:mod:`biped_envs.control`)."""

    mode: str = field(default="residual", metadata=_spec("choice", choices=CONTROL_MODES, keyword="control"))
    """``torque``, ``pd`` or ``residual`` (keyword ``control``)."""
    residual_scale: float = field(default=0.3, metadata=_spec("float", 0.0))
    """[rad] per unit of action in residual control."""
    pd_frequency: float | None = field(default=None, metadata=_spec("float", 0.0, low_open=True, optional=True))
    """PD bandwidth w [rad/s]; None: the robot's (:data:`biped_envs.registry.ROBOT_ENVS`, with its reason)."""
    pd_damping: float = field(default=1.0, metadata=_spec("float", 0.0, low_open=True))
    """PD damping ratio zeta."""
    stance_ankle_gain: float = field(default=0.05, metadata=_spec("float", 0.0, 1.0, low_open=True))
    """The loaded foot's ankle PD as a fraction of its diagonal inertia gains."""
    feedforward: bool = field(default=True, metadata=_spec("bool"))
    """Add the planned torques in residual control."""
    airborne_gains: str | None = field(default=None, metadata=_spec("choice", choices=("free", "stance"),
                                                                   optional=True))
    """The PD gains when the feet carry less than 5 % of the weight (a step's start): ``free`` — the
    free-floating ones; ``stance`` — the planned stance foot's (the v1 envs); None: ``free`` in
    residual control, ``stance`` in pd and torque control (where an action is a joint target or a
    torque, whose meaning a switch in the air would change). :mod:`biped_envs.control`."""
    pd_center: str = field(default="mid_range", metadata=_spec("choice", choices=("mid_range", "nominal")))
    """``pd`` control's action centre: ``mid_range`` — q_des = mid-range + a x half-range of the joint
    limits (the v1/v2 default); ``nominal`` — q_des = q_nominal + pd_scale x a, q_nominal the reference's
    mean configuration over its cycle (a ladder's: its slowest gait's), the legged-locomotion convention
    (the middle of the joint ranges is a crouch no robot stands in)."""
    pd_scale: float = field(default=1.0, metadata=_spec("float", 0.0, 3.2, low_open=True))
    """[rad] per unit of action about q_nominal (``pd_center="nominal"``): 1 rad, where the pd experts'
    actions fit in [-1, 1] on every robot (0.5 rad clipped 5-18 % of their entries; measured)."""
    turning_foot_gains: str = field(default="pivot", metadata=_spec("choice", choices=("pivot", "held")))
    """The PD gains while a loaded foot turns about its heel or toe (walking patterns 2 and 3):
    ``pivot`` — rooted at that edge, the foot's turn a free coordinate; ``held`` — the foot held flat
    (the v1 envs). Gaits whose feet stay flat have the same gains either way. :mod:`biped_envs.control`."""
    timing_scale: float = field(default=0.0, metadata=_spec("float", 0.0, 0.9))
    """0: the reference runs on the physics clock (every env before). s > 0: the action has one more
    entry a_t, last, and over the control step the reference advances at 1 + s a_t reference seconds a
    second (:mod:`biped_envs.timing`); residual control with ``feedforward`` only (the expert's action is
    then zero, its timing entry included)."""
    timing_time_constant: float = field(default=0.0, metadata=_spec("float", 0.0, 1.0))
    """[s] the reference's rate follows the timing action through a first-order lag of this time
    constant (0: at once), so that exploration noise on the entry reaches the set points smoothed."""


@dataclass(frozen=True)
class ObservationConfig(_Validated):
    """What the observation holds beyond the walking envs' entries (:mod:`biped_envs.observation`)."""

    reference_lead: bool = field(default=False, metadata=_spec("bool", keyword="observe_reference_lead"))
    """One more entry, last, ``reference_lead`` [m]: how far the reference hip centre has gone on along
    x beyond the robot's since the episode's start (the hip's distance behind where its reference is,
    the lag a clock that waits for the robot reads: :class:`biped_envs.timing.WaitingClock`); the
    joint and torso entries are relative to the reference and say nothing of it (keyword
    ``observe_reference_lead``)."""
    reference_lead_frame: str = field(default="world", metadata=_spec("choice", choices=("world", "feet")))
    """How the lead is counted (the entry's and :meth:`~biped_envs.walk_env.BipedWalkEnv.reference_lead`'s,
    observed or not): ``world`` — the reference hip centre's x run since the episode's start minus the
    robot's, which also counts every offset of the robot's footprints from the reference's; ``feet`` —
    the hip centre's x over the midpoint of the two soles' centres, the reference's minus the robot's: a
    lag of the pose, which forgets where the feet stand (keyword ``reference_lead_frame``)."""


@dataclass(frozen=True)
class ResetConfig(_Validated):
    """Where an episode starts (:mod:`biped_envs.reset`)."""

    noise_scale: float = field(default=0.01, metadata=_spec("float", 0.0, keyword="reset_noise_scale"))
    """Uniform joint noise [rad] and rate noise [rad/s] x this (keyword ``reset_noise_scale``)."""
    reference_state_init: bool = field(default=True, metadata=_spec("bool"))
    """Start at a random phase of the reference (on the control-step grid); False: at its start."""
    keep_feet_on_ground: bool = field(default=True, metadata=_spec("bool"))
    """A start with both feet on the ground (a double support, or the first instant of a half step)
    re-solves the perturbed swing leg so its foot keeps its reference pose and velocity (False: v1's
    reset, whose noise could put that foot up to a centimetre into the ground)."""


@dataclass(frozen=True)
class TerminationConfig(_Validated):
    """When an episode ends (a fall; non-foot contact and divergence always end it)."""

    fall_height: float = field(default=0.6, metadata=_spec("float", 0.0, 1.0))
    """Hip height below this fraction of the reference's is a fall."""
    fall_tilt: float = field(default=0.8, metadata=_spec("float", 0.0, math.pi))
    """Torso tilt from the reference torso's upright axis above this [rad] is a fall."""


@dataclass(frozen=True)
class RandomizationConfig(_Validated):
    """The world drawn per episode from the env's seeded generator (:mod:`biped_envs.randomization`);
    every entry off by default. The planner and the expert keep the nominal model."""

    mass_scale: tuple | None = field(default=None, metadata=_spec("range", 0.0, low_open=True, optional=True))
    """(low, high): each link's mass (and inertia, at its density) x a uniform draw."""
    com_offset: float = field(default=0.0, metadata=_spec("float", 0.0, 0.1))
    """[m] each link's centre of mass moved by a uniform draw in [-c, c] per axis of its frame."""
    friction_scale: tuple | None = field(default=None, metadata=_spec("range", 0.0, low_open=True, optional=True))
    """(low, high): the soles' friction coefficient with the ground x a uniform draw."""
    motor_strength: tuple | None = field(default=None, metadata=_spec("range", 0.0, low_open=True, optional=True))
    """(low, high): each joint's torque limit (where torques are clipped) x a uniform draw."""
    pd_gain_scale: tuple | None = field(default=None, metadata=_spec("range", 0.0, low_open=True, optional=True))
    """(low, high): each joint's row of the PD gains [Kp | Kd] x a uniform draw."""
    action_latency: int = field(default=0, metadata=_spec("int", 0, 100))
    """k: the action applied is the one given action_latency_min..k control steps before (uniform per
    episode; a FIFO filled with zero actions at the reset)."""
    action_latency_min: int = field(default=0, metadata=_spec("int", 0, 100))
    """The smallest latency drawn [control steps] (= action_latency: a fixed latency)."""
    action_noise: float = field(default=0.0, metadata=_spec("float", 0.0, 1.0))
    """Std of zero-mean Gaussian noise added to every action entry at every control step [action units,
    before the clip to [-1, 1]]: actuation noise (in residual control, x ``residual_scale`` [rad] on the
    PD set point), after the latency's FIFO."""
    observation_noise: tuple | None = field(default=None, metadata=_spec("noise", choices=OBSERVATION_ENTRIES,
                                                                         optional=True))
    """{entry: std} Gaussian noise added to the named observation entries (in their units), every step."""

    @property
    def enabled(self) -> bool:
        """Some randomisation is on: a field off its default (every default is off)."""
        return any(getattr(self, f.name) != f.default for f in fields(self))


@dataclass(frozen=True)
class PushConfig(_Validated):
    """Pushes on the torso (:mod:`biped_envs.pushes`); off unless ``push_interval`` is given."""

    push_interval: tuple | None = field(default=None, metadata=_spec("range", 0.0, low_open=True, optional=True))
    """(low, high) [s]: the time from an episode's start, or a push's end, to the next push."""
    push_duration: float = field(default=0.1, metadata=_spec("float", 0.0, 1.0, low_open=True))
    """[s] the force acts on every physics step of this duration."""
    push_dv: tuple = field(default=(0.1, 0.3), metadata=_spec("range", 0.0, 10.0))
    """(low, high) [m/s]: the velocity change F duration / m the push gives the whole robot."""
    push_direction: str = field(default="any", metadata=_spec("choice",
                                                              choices=("forward", "backward", "lateral", "any")))
    """Horizontal direction: forward, backward, lateral (either side) or any."""


@dataclass(frozen=True)
class TerrainConfig(_Validated):
    """The ground (:mod:`biped_envs.terrain`): flat by default."""

    slope_pitch: float = field(default=0.0, metadata=_spec("float", -0.5, 0.5))
    """[rad] a constant slope, uphill walking forward positive."""
    slope_roll: float = field(default=0.0, metadata=_spec("float", -0.5, 0.5))
    """[rad] its sideways tilt, the left side up positive (3D robots only)."""
    roughness: float = field(default=0.0, metadata=_spec("float", 0.0, 0.1))
    """[m] a rough ground: heights uniform in [-roughness/2, roughness/2], drawn per episode."""
    roughness_cell: float = field(default=0.05, metadata=_spec("float", 0.02, 1.0))
    """[m] the heightfield's cell."""


@dataclass(frozen=True)
class CommandConfig(_Validated):
    """Speed commands (:mod:`biped_envs.commands`), for an env that walks a gait library
    (``planner="library"`` or a GaitLibrary); the other envs refuse them."""

    command: object = field(default=None, metadata=_spec("command", optional=True))
    """``"random"`` (None's meaning): a random schedule over the library's speeds that changes at
    half-step boundaries; a speed [m/s]: constant; (low, high) [m/s]: one speed drawn per episode."""
    command_hold: tuple = field(default=(2.0, 6.0), metadata=_spec("range", 1.0))
    """(low, high) [half steps], whole numbers: how long a random command holds once the reference
    walks at it."""
    command_speeds: tuple | None = field(default=None, metadata=_spec("range", 0.0, optional=True))
    """(low, high) [m/s]: only the library's speeds in it are commanded; None: the robot's registered
    range (:data:`biped_envs.registry.ROBOT_ENVS`, with its reason: planar7's and Dany Walker's leave
    out the fast gaits whose experts fall from noisy starts), or every speed where none is registered."""
    command_half_steps: int = field(default=64, metadata=_spec("int", 1, 100000))
    """[half steps] the length of the schedule drawn per episode; its last command holds beyond it."""

    def __post_init__(self):
        super().__post_init__()
        if any(float(v) != int(v) for v in self.command_hold):
            raise ValueError(f"command_hold must be whole numbers of half steps, got {self.command_hold!r}")


@dataclass(frozen=True)
class RewardWeights(_Validated):
    """Weights of the named reward terms (each a ``gym.make`` keyword of the same name), >= 0."""

    tracking_joint_position: float = field(default=0.5, metadata=_spec("float", 0.0))
    """reward_tracking_joint_position = exp(-scale ||q - q_ref||^2 / n), DeepMimic-style."""
    tracking_joint_velocity: float = field(default=0.1, metadata=_spec("float", 0.0))
    """exp(-scale ||qd - qd_ref||^2 / n)."""
    tracking_torso: float = field(default=0.2, metadata=_spec("float", 0.0))
    """exp(-scale (hip-height error^2 / l^2 + tilt^2)), l the leg length, tilt the angle between the
    torso's upright axis and the reference torso's."""
    progress: float = field(default=0.3, metadata=_spec("float", 0.0))
    """exp(-((v - v_ref) / v_ref)^2): the hip centre's forward speed v against the reference's mean
    speed (rushing forward earns no more than standing still)."""
    alive: float = field(default=0.2, metadata=_spec("float", 0.0))
    """Per control step while the episode goes on."""
    zmp_margin: float = field(default=0.1, metadata=_spec("float", 0.0))
    """Signed distance of the measured ZMP to the support polygon's edge / sole length (-1 airborne)."""
    torque: float = field(default=0.05, metadata=_spec("float", 0.0))
    """cost: mean_i (tau_i / tau_max,i)^2 over the step's physics substeps (the per-step form of J_r)."""


@dataclass(frozen=True)
class RewardScales(_Validated):
    """Kernel scales of the tracking terms (keywords ``<term>_scale``), > 0."""

    tracking_joint_position: float = field(default=5.0, metadata=_spec(
        "float", 0.0, low_open=True, keyword="tracking_joint_position_scale"))
    """[1/rad^2]"""
    tracking_joint_velocity: float = field(default=0.1, metadata=_spec(
        "float", 0.0, low_open=True, keyword="tracking_joint_velocity_scale"))
    """[s^2/rad^2]"""
    tracking_torso: float = field(default=10.0, metadata=_spec(
        "float", 0.0, low_open=True, keyword="tracking_torso_scale"))
    """[1] (the hip-height error is divided by the leg length)."""


@dataclass(frozen=True)
class RewardConfig:
    """The reward: ``sum(weight * term)`` over the named terms of :mod:`biped_envs.rewards`."""

    weights: RewardWeights = field(default_factory=RewardWeights)
    scales: RewardScales = field(default_factory=RewardScales)


@dataclass(frozen=True)
class RenderConfig(_Validated):
    """Rendering."""

    mode: str | None = field(default=None, metadata=_spec("choice", choices=RENDER_MODES[1:], optional=True,
                                                          keyword="render_mode"))
    """None, ``rgb_array`` (headless) or ``human`` (needs a display; keyword ``render_mode``)."""
    width: int = field(default=320, metadata=_spec("int", 1, MAX_IMAGE_SIDE))
    """[pixels]"""
    height: int = field(default=240, metadata=_spec("int", 1, MAX_IMAGE_SIDE))
    """[pixels]"""


GROUPS = {"sim": SimConfig, "control": ControlConfig, "observation": ObservationConfig, "reset": ResetConfig,
          "termination": TerminationConfig, "randomization": RandomizationConfig, "push": PushConfig,
          "terrain": TerrainConfig, "command": CommandConfig, "render": RenderConfig}
"""The flat groups of :class:`EnvConfig` (the reward's two are ``reward.weights``, ``reward.scales``)."""


@dataclass(frozen=True)
class EnvConfig:
    """Everything a :class:`~biped_envs.walk_env.BipedWalkEnv` is made from."""

    robot: str = "spejbl"
    """Robot name (:data:`reference.robots.ROBOT_NAMES`)."""
    planner: object = "optimal"
    """``"optimal"``, ``"lipm"``, ``"cubic"``, a :class:`~reference.gait.ReferenceGait` for the robot, or
    ``"library"`` / a :class:`~reference.optimal.library.GaitLibrary`: speed commands through the
    robot's gait library (the shipped one for ``"library"``)."""
    step_duration: float | None = None
    """Optimal planner: Ts [s] to solve for at construction (None: the shipped gait)."""
    speed: float | None = None
    """Optimal planner: imposed speed [m/s] to solve for at construction (None: free)."""
    sim: SimConfig = field(default_factory=SimConfig)
    control: ControlConfig = field(default_factory=ControlConfig)
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    reset: ResetConfig = field(default_factory=ResetConfig)
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    push: PushConfig = field(default_factory=PushConfig)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    command: CommandConfig = field(default_factory=CommandConfig)
    render: RenderConfig = field(default_factory=RenderConfig)

    def __post_init__(self):
        if not isinstance(self.robot, str) or self.robot not in ROBOT_NAMES:
            raise ValueError(f"robot must be one of {ROBOT_NAMES}, got {self.robot!r}")
        if isinstance(self.planner, ReferenceGait):
            if self.planner.robot.name != self.robot:
                raise ValueError(f"planner gait is for {self.planner.robot.name!r}, not {self.robot!r}")
            if not self.planner.periodic:
                raise ValueError(f"planner {self.planner!r} is a speed ladder: give its GaitLibrary (or "
                                 "planner='library'), and the env schedules it from its speed commands")
            if self.step_duration is not None or self.speed is not None:
                raise ValueError("step_duration and speed are planner parameters: give them with a planner name")
        elif _is_library(self.planner):
            if self.planner.robot.name != self.robot:
                raise ValueError(f"planner library is for {self.planner.robot.name!r}, not {self.robot!r}")
        elif not isinstance(self.planner, str) or self.planner not in PLANNER_NAMES:
            raise ValueError(f"planner must be one of {PLANNER_NAMES}, a ReferenceGait or a GaitLibrary, got "
                             f"{self.planner!r}")
        if self.walks_library and (self.step_duration is not None or self.speed is not None):
            raise ValueError("step_duration and speed are the optimal planner's; a library env takes speed commands "
                             f"(keyword command), got step_duration={self.step_duration!r}, speed={self.speed!r}")
        if not self.walks_library and self.command != CommandConfig():
            raise ValueError(f"command, command_hold, command_speeds and command_half_steps are for a gait library "
                             f"(planner='library'); planner {self.planner!r} walks one speed")
        for name in ("step_duration", "speed"):
            value = _check(name, getattr(self, name), _spec("float", 0.0, low_open=True, optional=True))
            object.__setattr__(self, name, value)
        if (self.step_duration is not None or self.speed is not None) and self.planner in ("lipm", "cubic"):
            raise ValueError(f"step_duration and speed are optimal-planner parameters; for {self.planner!r} pass a "
                             f"gait planned with reference.{self.planner}.plan(robot, ...) as the planner")
        r = self.randomization
        if r.action_latency_min > r.action_latency:
            raise ValueError(f"action_latency_min must be <= action_latency ({r.action_latency}), got "
                             f"{r.action_latency_min!r}")
        if self.terrain.slope_roll and get_robot(self.robot).planar:
            raise ValueError(f"slope_roll must be 0 for the planar robot {self.robot!r} (its rig holds it in its "
                             f"sagittal plane), got {self.terrain.slope_roll!r}")
        if self.walks_library and self.command.command_speeds is None:
            registered = ROBOT_ENVS[self.robot].command_speeds
            object.__setattr__(self, "command", replace(self.command, command_speeds=registered))
        if self.control.pd_frequency is None:
            object.__setattr__(self, "control", replace(self.control, pd_frequency=ROBOT_ENVS[self.robot].pd_frequency))
        c, dt = self.control, self.sim.timestep
        if c.timing_scale and not (c.mode == "residual" and c.feedforward):
            raise ValueError(f"timing_scale is for residual control with feedforward (the expert's action is then 0 "
                             f"and the reference's time the one thing it sets), got timing_scale={c.timing_scale!r} "
                             f"with control={c.mode!r}, feedforward={c.feedforward!r}")
        if 2 * c.pd_damping * c.pd_frequency * dt > 0.5:
            raise ValueError(f"pd_frequency x pd_damping too high for sim_timestep {dt} s: 2 zeta w dt = "
                             f"{2 * c.pd_damping * c.pd_frequency * dt:.3g} must stay below 0.5 for a stable "
                             "explicit PD")

    @property
    def walks_library(self) -> bool:
        """The env walks a gait library under speed commands."""
        return self.planner == "library" if isinstance(self.planner, str) else _is_library(self.planner)

    @property
    def control_timestep(self) -> float:
        """The control step [s]: frame_skip physics steps."""
        return self.sim.timestep * self.sim.frame_skip

    # ------------------------------------------------------------------ flat keywords
    @classmethod
    def keywords(cls) -> dict:
        """{flat keyword: (group path, field name)} of every nested field."""
        out = {}
        for path, group in {**GROUPS, "reward.weights": RewardWeights, "reward.scales": RewardScales}.items():
            for f in fields(group):
                out[f.metadata.get("keyword") or f.name] = (path, f.name)
        return out

    @classmethod
    def from_kwargs(cls, **kwargs) -> "EnvConfig":
        """The config of the flat ``gym.make`` keywords (every one optional); ValueError naming an
        unknown keyword."""
        robot = kwargs.pop("robot", "spejbl")
        return cls(robot=robot).replace(**kwargs)

    def replace(self, **kwargs) -> "EnvConfig":
        """A copy with flat keywords overridden (validated). A new ``robot`` without ``pd_frequency``
        takes the new robot's PD bandwidth."""
        table = self.keywords()
        top = {f.name for f in fields(EnvConfig)} - set(GROUPS) - {"reward"}
        unknown = sorted(set(kwargs) - set(table) - top)
        if unknown:
            raise ValueError(f"unknown keyword(s) {unknown}; the env takes {sorted(top | set(table))}")
        groups = {path: {} for path in (*GROUPS, "reward.weights", "reward.scales")}
        for key, value in kwargs.items():
            if key in table:
                path, name = table[key]
                groups[path][name] = value
        if kwargs.get("robot", self.robot) != self.robot and "pd_frequency" not in kwargs:
            groups["control"]["pd_frequency"] = None
        new = {path: replace(self._group(path), **values) for path, values in groups.items() if values}
        reward = self.reward
        if "reward.weights" in new or "reward.scales" in new:
            reward = RewardConfig(new.pop("reward.weights", reward.weights), new.pop("reward.scales", reward.scales))
        return replace(self, **{k: v for k, v in kwargs.items() if k in top}, **new, reward=reward)

    def _group(self, path: str):
        value = self
        for part in path.split("."):
            value = getattr(value, part)
        return value

    def to_kwargs(self) -> dict:
        """The flat keywords that rebuild this config (``EnvConfig.from_kwargs(**c.to_kwargs()) == c``)."""
        out = {name: getattr(self, name) for name in ("robot", "planner", "step_duration", "speed")}
        for key, (path, name) in self.keywords().items():
            out[key] = getattr(self._group(path), name)
        return out


def _is_library(planner) -> bool:
    if isinstance(planner, (str, ReferenceGait)):
        return False
    from reference.optimal.library import GaitLibrary  # the optimal package only where a library is given

    return isinstance(planner, GaitLibrary)
