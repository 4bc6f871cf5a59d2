"""The training configuration: one dataclass, read from ``train/configs/<robot>.toml``."""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import tomllib

from biped_envs.config import CONTROL_MODES
from biped_envs.registry import ENV_IDS

CONFIG_DIR = Path(__file__).resolve().parent / "configs"


PPO_OVERRIDES = ("learning_rate", "clip_range", "target_kl", "n_epochs", "gamma", "gae_lambda", "log_std_init")
"""The PPO hyperparameters :func:`train.learning.new_model` takes over the config's ``ppo_*``
(``TrainConfig.scratch_ppo``)."""
SCRATCH_PPO = {"learning_rate": 3e-4}
"""PPO from scratch's settings that a ``scratch_ppo`` table leaves out (over the fine-tuning's ``ppo_*``)."""


def json_object(text: str | None, argument: str, of: str = "") -> dict:
    """The JSON object ``text`` (None or empty: {}) of a command-line ``argument`` (whose entries are
    ``of``, for the message); ValueError naming the argument and the text unless it is valid JSON of an
    object (one parse for every such flag)."""
    what = f" of {of}" if of else ""
    if not text:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        raise ValueError(f"{argument} must be a JSON object{what}, got {text!r} ({error})") from None
    if not isinstance(value, dict):
        raise ValueError(f"{argument} must be a JSON object{what}, got {text!r}")
    return value


PUSH_SCAN_HELP = ("comma-separated push sizes dv [m/s] at which each direction's survival is also measured "
                  "(e.g. 0,0.05,0.1,0.15,0.2)")
"""The help of the panel's push-scan flag (train.robustness --push-scan, train.sweep --panel-push-scan)."""


def checkpoint_argument(text: str) -> Path:
    """argparse ``type`` of a policy-checkpoint argument: :func:`train.learning.checkpoint_stem` of it; a
    missing checkpoint is argparse's error (exit 2, naming the argument and the path)."""
    import argparse

    from .learning import checkpoint_stem  # torch's import: only when a checkpoint is given

    try:
        return checkpoint_stem(text)
    except FileNotFoundError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def comma_floats(text: str, argument: str) -> tuple:
    """The numbers of a comma-separated command-line ``argument`` ("0,0.05,0.1"); ValueError naming the
    argument and the text unless each is a finite number."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"{argument} must be comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"{argument} must be finite numbers, got {text!r}")
    return values


def check_ppo_overrides(name: str, values: dict) -> None:
    """ValueError naming ``name`` and the entry unless every entry of ``values`` is a PPO override of a
    valid value: a positive learning rate and clip range, a positive integer of epochs, gamma and
    gae_lambda in (0, 1], a finite log std, and target_kl positive or "off"."""
    unknown = set(values) - set(PPO_OVERRIDES)
    if unknown:
        raise ValueError(f"{name}: unknown key(s) {sorted(unknown)}; the keys are {list(PPO_OVERRIDES)}")
    for key, value in values.items():
        number = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        ok = {"learning_rate": number and value > 0, "clip_range": number and value > 0,
              "n_epochs": isinstance(value, int) and not isinstance(value, bool) and value >= 1,
              "gamma": number and 0 < value <= 1, "gae_lambda": number and 0 < value <= 1,
              "log_std_init": number, "target_kl": value == "off" or (number and value > 0)}[key]
        if not ok:
            raise ValueError(f"{name}[{key!r}] = {value!r} is not valid (learning_rate, clip_range > 0; n_epochs a "
                             "positive integer; gamma, gae_lambda in (0, 1]; log_std_init finite; target_kl > 0 "
                             'or "off")')


def _numbers(name: str, value, low: float | None = None):
    """``value`` as a finite number or a tuple of them (a list becomes a tuple), each >= ``low`` if
    given; ValueError naming ``name`` otherwise."""
    if isinstance(value, (list, tuple)):
        value = tuple(value)
    entries = value if isinstance(value, tuple) else (value,)
    if not entries or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                              and (low is None or v >= low) for v in entries):
        bound = "" if low is None else f" >= {low:g}"
        raise ValueError(f"{name} must be a finite number{bound} or a list of them, got {value!r}")
    return value


TEACHERS = ("planner", "waiting_clock")
"""The experts that label imitation data (``TrainConfig.teacher``)."""


@dataclass(frozen=True)
class TrainConfig:
    robot: str = "spejbl"
    """Robot name (an env id per robot, see ENV_IDS)."""
    planner: str = "optimal"
    """The planner whose gait is tracked and whose expert teaches."""
    control: str = "pd"
    """The env's control mode for the student (in residual control with the env's feed-forward the
    expert's action is identically zero: the clone is the expert, and PPO learns a correction on top
    of its law — the configs' ``residual_*`` variants)."""
    env_kwargs: dict = field(default_factory=dict)
    """Further keywords of the env (:class:`biped_envs.config.EnvConfig`'s, checked when the config is
    made): the task, in which every policy is evaluated."""
    variant: str = "nominal"
    """The name of the training world (a ``[variants.<name>]`` table of the robot's config file)."""
    train_world: dict = field(default_factory=dict)
    """gym.make keywords of the world the policy learns in — the datasets, DAgger and PPO — on top of
    ``env_kwargs``: randomisation and pushes (:mod:`biped_envs.randomization`, :mod:`biped_envs.pushes`);
    empty: the nominal world. The evaluations stay in the nominal task."""
    curriculum_timesteps: int = 0
    """PPO fine-tuning steps over which ``train_world``'s spread about the nominal grows linearly from
    none to its full ranges (:class:`train.learning.WorldCurriculum`; 0: the full world from the start).
    The datasets and DAgger run in the full world."""
    imitate_in_train_world: bool = True
    """The expert's dataset and the DAgger rollouts in ``train_world`` (True) or in the nominal task
    (False: only PPO meets the varied world; the expert, falling early there, leaves short datasets)."""
    teacher: str = "planner"
    """Who labels the datasets and DAgger's states: ``planner`` — the planner's expert
    (:func:`biped_envs.make_expert`); ``waiting_clock`` — that expert with a clock that waits for the
    robot (:class:`biped_envs.timing.WaitingClock`; a timing env, ``timing_scale`` > 0). The evaluations'
    and the panel's expert stays the planner's."""
    seed: int = 0
    """Seeds the datasets, the networks, PPO and the evaluation."""
    dataset_episodes: int = 8
    """Expert episodes in the dataset (each from a random phase of the reference)."""
    dataset_steps: int = 600
    """Control steps per dataset episode (at most)."""
    dart_sigma: float = 0.01
    """DART noise: std of the Gaussian added to the executed expert action (action units); the label
    stays the expert's noise-free action, so the student sees recoveries."""
    bc_epochs: int = 60
    """Passes over the (aggregated) dataset per behaviour-cloning fit."""
    bc_batch_size: int = 256
    bc_learning_rate: float = 1e-3
    """Adam step of the behaviour-cloning fit."""
    dagger_rounds: int = 2
    """DAgger rounds after the first fit: the student drives, the planner's expert relabels the visited
    states, the fit is repeated on everything (0: plain BC)."""
    dagger_steps: int = 1500
    """Student control steps collected per DAgger round."""
    net_arch: tuple = (128, 128)
    """Hidden layers of the actor and of the critic (SB3 ActorCriticPolicy, tanh)."""
    ppo_timesteps: int = 300_000
    """PPO environment steps, fine-tuning and from scratch alike (the same budget)."""
    ppo_n_envs: int = 2
    """Parallel envs for PPO: single envs in subprocesses (SubprocVecEnv, spawn), or with ``ppo_batched``
    the robots of one native vector env."""
    ppo_batched: bool = False
    """PPO on the native vector env (:mod:`biped_envs.vector_env`): ``ppo_n_envs`` robots stepped together
    in one process by MuJoCo's batch (``env_kwargs`` must give ``engine = "mujoco"``), and the expert's
    datasets and DAgger's rollouts on it too (their episodes side by side, the expert relabelling them in
    one call: :func:`train.data.collect_batched`); every policy is then also evaluated zero-shot on
    PyBullet, the mission's engine. False: ``ppo_n_envs`` single envs in subprocesses."""
    ppo_n_steps: int = 1024
    """Rollout length per env per PPO update."""
    ppo_batch_size: int = 256
    ppo_epochs: int = 5
    ppo_learning_rate: float = 2e-5
    """Adam step of the fine-tuning (from scratch: 3e-4)."""
    ppo_clip_range: float = 0.1
    ppo_target_kl: float = 0.02
    ppo_log_std: float | tuple = -5.0
    """log std of the policy's Gaussian when fine-tuning starts (one number, or one per action entry:
    an exploration sized per joint) (BC's own is far smaller; exploration
    needs some, the cloned gait tolerates little: at -3, std 0.05, the training episodes fell within
    80 steps and the fine-tuned policy lost its gait; at -5, std 0.007 — the DART noise the expert
    walks under — they run to the time limit)."""
    ppo_anchor_kl: float | tuple = 0.0
    """Weight beta [1/nat] of the fine-tuning's penalty beta KL(pi || pi_cloned), the KL to the cloned
    policy (BC + DAgger) at the policy's own std (:mod:`train.anchor`): the reward is nearly flat about
    the expert, so unanchored PPO drifts off it; 0: no penalty. One number, or one per action entry (0
    leaves an entry free: the timing entry, whose clone is 0 and whose use is the point)."""
    critic_warmup_timesteps: int = 20_000
    """Fine-tuning first trains only the critic for this many steps (actor frozen), so that the first
    policy updates use a value function fitted to the cloned policy instead of a random one."""
    critic_warmup_learning_rate: float = 3e-4
    """Adam step during the critic warm-up (the fine-tuning's own is too small to fit a fresh critic)."""
    scratch_env_kwargs: dict = field(default_factory=lambda: {"pd_center": "nominal"})
    """Task keywords of PPO from scratch on top of ``env_kwargs``: its ``pd`` action centred on the
    nominal pose (q_nominal + pd_scale a), the legged-locomotion convention — the middle of the joint
    ranges, where a fresh policy's actions start, is a crouch no robot stands in (biped_envs.control)."""
    scratch_control: str | None = None
    """PPO from scratch's control mode (None: ``control``): ``pd`` where the students' ``control`` hands
    the policy a reference to correct (residual), which a run from scratch must not have — its action
    then sets joint targets about the nominal pose (``scratch_env_kwargs``)."""
    scratch_timesteps: int | None = None
    """PPO from scratch's budget [env steps] (None: ``ppo_timesteps``, the fine-tuning's, the fair
    comparison; 0: the stage skipped, for fine-tuning experiments)."""
    scratch_ppo: dict = field(default_factory=lambda: dict(SCRATCH_PPO))
    """PPO hyperparameters of the run from scratch over the fine-tuning's (``ppo_*``): keywords of
    :func:`train.learning.new_model` — ``learning_rate``, ``clip_range``, ``target_kl`` ("off": no early stop),
    ``n_epochs``, ``gamma``, ``gae_lambda``, ``log_std_init`` (the Gaussian's initial log std); the
    entries given replace :data:`SCRATCH_PPO`'s, the others keep them. The tuned ones of ``python -m
    train.tune`` go here (its ``best.toml``)."""
    progress_bar: bool = False
    """SB3's progress bar (tqdm, rich) on the PPO stages, beside the progress lines."""
    tensorboard: bool = True
    """TensorBoard event files under ``<run>/tensorboard``: SB3's PPO scalars with the per-term rewards,
    the imitation fits' losses, the evaluations (``tensorboard --logdir <run>/tensorboard``)."""
    eval_episodes: int = 3
    """Evaluation episodes per policy (deterministic actions, random reference phases)."""
    eval_steps: int = 1200
    """Control steps per evaluation episode (1200 x 10 ms: about 20 half steps)."""

    def __post_init__(self):
        object.__setattr__(self, "scratch_ppo", {**SCRATCH_PPO, **dict(self.scratch_ppo)})
        object.__setattr__(self, "ppo_log_std", _numbers("ppo_log_std", self.ppo_log_std))
        check_ppo_overrides("scratch_ppo", self.scratch_ppo)
        if self.scratch_control is not None and self.scratch_control not in CONTROL_MODES:
            raise ValueError(f"scratch_control must be None or one of {CONTROL_MODES}, got {self.scratch_control!r}")
        if self.teacher not in TEACHERS:
            raise ValueError(f"teacher must be one of {TEACHERS}, got {self.teacher!r}")
        if self.teacher == "waiting_clock" and not self.env_kwargs.get("timing_scale"):
            raise ValueError("teacher 'waiting_clock' sets the timing entry: give env_kwargs a timing_scale > 0")
        object.__setattr__(self, "ppo_anchor_kl", _numbers("ppo_anchor_kl", self.ppo_anchor_kl, low=0.0))
        for name, value, low in (("curriculum_timesteps", self.curriculum_timesteps, 0),
                                 ("scratch_timesteps", self.scratch_timesteps, 0),
                                 ("ppo_timesteps", self.ppo_timesteps, 1)):
            if value is None and name == "scratch_timesteps":
                continue
            if not isinstance(value, int) or isinstance(value, bool) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
        # the env keywords of every env the run makes (the task and the training world; PPO from scratch's
        # when it runs), checked by the env's own validation now, not at a stage's gym.make minutes in
        from biped_envs.config import EnvConfig

        envs = {"env_kwargs and train_world": ({**self.env_kwargs, **self.train_world}, self.control)}
        if self.scratch_budget:
            envs["scratch_env_kwargs (PPO from scratch)"] = ({**self.env_kwargs, **self.scratch_env_kwargs,
                                                              **self.train_world}, self.scratch_control or self.control)
        if not isinstance(self.ppo_batched, bool):
            raise ValueError(f"ppo_batched must be true or false, got {self.ppo_batched!r}")
        if self.ppo_batched and self.teacher != "planner":
            raise ValueError(f"ppo_batched collects the datasets on the vector env, whose teacher is the planner's "
                             f"expert: teacher must be 'planner', got {self.teacher!r}")
        for where, (keywords, control) in envs.items():
            try:
                env = EnvConfig.from_kwargs(robot=self.robot, **{**keywords, "control": control,
                                                                 "planner": self.planner})
            except ValueError as error:
                raise ValueError(f"the env keywords of {where}: {error}") from None
            if self.ppo_batched:
                from biped_envs.vector_env import unbatched_keywords

                if env.sim.engine != "mujoco":
                    raise ValueError(f"ppo_batched runs PPO on MuJoCo's batch: the env keywords of {where} must give "
                                     f"engine = 'mujoco', got engine={env.sim.engine!r}")
                unbatched = unbatched_keywords(env)
                if unbatched:
                    raise ValueError(f"ppo_batched: the vector env does not batch these keywords of {where} yet: "
                                     + "; ".join(unbatched))
        if self.curriculum_timesteps:
            from .world import scaled_world

            scaled_world(self.train_world, 1.0)  # every keyword has a curriculum, checked before any training

    @property
    def anchored(self) -> bool:
        """Whether fine-tuning runs under the anchor (some entry of ``ppo_anchor_kl`` > 0)."""
        weights = self.ppo_anchor_kl if isinstance(self.ppo_anchor_kl, tuple) else (self.ppo_anchor_kl,)
        return any(w > 0 for w in weights)

    @property
    def env_id(self) -> str:
        return ENV_IDS[self.robot]

    @property
    def task_kwargs(self) -> dict:
        """The nominal task's gym.make keywords (planner, control, ``env_kwargs``): the env the
        evaluations and the robustness panel judge a policy of this config in."""
        return {"planner": self.planner, "control": self.control, **self.env_kwargs}

    @property
    def scratch_budget(self) -> int:
        """PPO from scratch's env steps: ``scratch_timesteps``, or the fine-tuning's ``ppo_timesteps``."""
        return self.ppo_timesteps if self.scratch_timesteps is None else self.scratch_timesteps

    def scratch(self) -> "TrainConfig":
        """The config of PPO from scratch: its control mode (``scratch_control``) and task keywords
        (``scratch_env_kwargs``, over ``env_kwargs``)."""
        return replace(self, control=self.scratch_control or self.control,
                       env_kwargs={**self.env_kwargs, **self.scratch_env_kwargs}, scratch_env_kwargs={},
                       scratch_control=None)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["net_arch"] = list(self.net_arch)
        return d

    @classmethod
    def from_dict(cls, d: dict, base: "TrainConfig | None" = None) -> "TrainConfig":
        """The config of :meth:`to_dict`'s ``d`` (a run's or a checkpoint's saved JSON), its fields over
        ``base``'s (default: the defaults)."""
        values = dict(d)
        if "net_arch" in values:
            values["net_arch"] = tuple(values["net_arch"])
        return replace(base or cls(), **values)


ENGINES = ("pybullet", "mujoco")


def with_engine(config, engine: str | None = None, batched: int | None = None):
    """``config`` with every stage's envs on ``engine`` (None: its own) and PPO on the native vector env
    of ``batched`` robots (None: as configured; ``ppo_batched``, ``ppo_n_envs``); ValueError naming a bad
    value (the batch is MuJoCo's: ``batched`` needs the engine ``mujoco``)."""
    if engine is not None:
        if engine not in ENGINES:
            raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
        config = replace(config, env_kwargs={**config.env_kwargs, "engine": engine})
    if batched is not None:
        if isinstance(batched, bool) or not isinstance(batched, int) or batched < 1:
            raise ValueError(f"batched must be a number of robots >= 1, got {batched!r}")
        config = replace(config, ppo_batched=True, ppo_n_envs=batched)
    return config


def engine_suffix(engine: str | None = None, batched: int | None = None) -> str:
    """The part of a run's name that says :func:`with_engine`'s arguments ("" for neither)."""
    return ("" if engine is None else f"_{engine}") + ("" if batched is None else f"_batched{batched}")


QUICK = {"dataset_episodes": 2, "dataset_steps": 200, "bc_epochs": 10, "dagger_rounds": 1, "dagger_steps": 200,
         "ppo_timesteps": 2048, "ppo_n_steps": 512, "critic_warmup_timesteps": 1024, "eval_episodes": 1,
         "eval_steps": 200, "net_arch": (64, 64)}
"""Overrides of ``--quick``: a smoke test of every stage in well under two minutes."""


def load_config(robot: str, quick: bool = False, variant: str = "nominal", **overrides) -> TrainConfig:
    """The robot's configuration file, then its ``[variants.<variant>]`` table (``nominal``: none needed),
    then ``QUICK`` (if asked), then ``overrides``."""
    if robot not in ENV_IDS:
        raise ValueError(f"robot must be one of {sorted(ENV_IDS)}, got {robot!r}")
    path = CONFIG_DIR / f"{robot}.toml"
    values = tomllib.loads(path.read_text()) if path.exists() else {}
    variants = values.pop("variants", {})
    if variant != "nominal" and variant not in variants:
        raise ValueError(f"variant must be 'nominal' or one of {sorted(variants)} ({path}), got {variant!r}")
    values.update(variants.get(variant, {}), variant=variant)
    names = {f.name for f in fields(TrainConfig)}
    unknown = set(values) - names
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {sorted(unknown)}; the fields are {sorted(names)}")
    if "net_arch" in values:
        values["net_arch"] = tuple(values["net_arch"])
    config = replace(TrainConfig(robot=robot), **values)
    if quick:
        config = replace(config, **QUICK)
    unknown = set(overrides) - names
    if unknown:
        raise ValueError(f"unknown override(s) {sorted(unknown)}; the fields are {sorted(names)}")
    return replace(config, **overrides)
