"""The robustness panel: every controller measured on the same seeded trials of a varied world.

A controller is a factory ``make(env) -> predict(obs) -> action`` (a planner's expert:
:func:`expert_controller`; a saved policy: ``train.robustness``), so an expert and a policy run through
one code path. The panel measures:

* the **critical push** per direction: the largest velocity change dv [m/s] survived in >= 80 % of the
  trials, each seed pushed at 4 phases of the half step after two half steps from the cycle's start,
  bisected to 0.01 m/s (a push lasts 0.1 s; surviving is walking 4 half steps after it);
* **survival rate** against mass scale, friction scale, motor strength, action latency, slope and
  roughness (and, when asked, action noise): each seed walks 10 half steps from a random phase with
  that factor fixed;
* **while walking** the nominal world: the speed against the reference's, the ZMP margin (mean, min)
  and J_r measured.

Trials run in a process pool (each worker keeps its envs); results are deterministic for a seed.
"""
from __future__ import annotations

import functools
import math
import multiprocessing
import time
from dataclasses import asdict, dataclass, field

import gymnasium as gym
import numpy as np

from .pushes import DIRECTIONS

FACTORS = {
    "mass_scale": (0.6, 0.8, 1.0, 1.2, 1.4),
    "friction_scale": (0.2, 0.35, 0.5, 0.75, 1.0),
    "motor_strength": (0.4, 0.6, 0.8, 1.0),
    "action_latency": (0, 1, 2, 3, 4),
    "slope_pitch": (-0.15, -0.075, 0.0, 0.075, 0.15),
    "roughness": (0.0, 0.005, 0.01, 0.02),
}
"""Each factor's values [its unit: 1, 1, 1, control steps, rad, m]; the nominal is among them."""
EXTRA_FACTORS = {
    "action_noise": (0.0, 0.003, 0.01, 0.03, 0.1),
}
"""Factors a panel measures when asked (``PanelSettings.factors``, ``--factors``): action noise [action
units], the std of the Gaussian added to every action entry at every control step."""
NOMINAL = {"mass_scale": 1.0, "friction_scale": 1.0, "motor_strength": 1.0, "action_latency": 0,
           "slope_pitch": 0.0, "roughness": 0.0, "action_noise": 0.0}


def select_factors(names) -> dict:
    """{name: values} of the named factors (a comma-separated string or a sequence; None: every one of
    FACTORS), from FACTORS and EXTRA_FACTORS; ValueError naming the unknown ones and the known."""
    if names is None:
        return dict(FACTORS)
    names = names.split(",") if isinstance(names, str) else list(names)
    table = {**FACTORS, **EXTRA_FACTORS}
    unknown = [name for name in names if name not in table]
    if unknown or not names:
        raise ValueError(f"unknown factor(s) {unknown or names}; the factors are {sorted(table)}")
    return {name: table[name] for name in names}


@dataclass(frozen=True)
class PanelSettings:
    """How much of the panel to run."""

    seeds: int = 10
    """Trials per setting (each its own reset noise and, for the curves, phase)."""
    push_phases: tuple = (0.0, 0.25, 0.5, 0.75)
    """Phases of the half step the pushes start at."""
    push_after: int = 2
    """Half steps walked from the cycle's start before the push's half step."""
    push_duration: float = 0.1
    """[s]"""
    survive_after: int = 4
    """Half steps to walk after the push to survive it."""
    dv_max: float = 1.5
    """[m/s] the bisection's upper end."""
    resolution: float = 0.01
    """[m/s] the bisection stops when its bracket is this narrow."""
    threshold: float = 0.8
    """The share of trials a push must be survived in."""
    curve_half_steps: int = 10
    """Half steps a survival-curve trial walks."""
    factors: dict = field(default_factory=lambda: dict(FACTORS))
    """The factors and their values (keys of FACTORS or EXTRA_FACTORS)."""
    pushes: bool = True
    """Measure the critical pushes (False: the survival curves only)."""

    push_scan: tuple = ()
    """Push sizes dv [m/s] at which each direction's survival is also measured (the critical push's
    bisection assumes survival falls with dv; a scan shows whether it does)."""

    @classmethod
    def from_dict(cls, values: dict) -> "PanelSettings":
        """The settings of a JSON dict (a sweep spec's ``panel``, a saved panel's ``settings``): its lists
        as tuples, each factor's values too; a key that is no field is refused, naming it."""
        unknown = sorted(set(values) - set(cls.__dataclass_fields__))
        if unknown:
            raise ValueError(f"panel settings have no field {', '.join(map(repr, unknown))}")
        return cls(**{k: ({f: tuple(v) for f, v in val.items()} if k == "factors" else
                          tuple(val) if isinstance(val, list) else val) for k, val in values.items()})

    def __post_init__(self):
        if self.factors:
            select_factors(tuple(self.factors))  # ValueError naming the unknown ones
        scan = np.asarray(self.push_scan, dtype=float)
        if scan.ndim != 1 or not np.all(np.isfinite(scan)) or np.any(scan < 0):
            raise ValueError(f"push_scan must be push sizes dv >= 0 [m/s], got {self.push_scan!r}")
        phases = np.asarray(self.push_phases, dtype=float)
        if phases.ndim != 1 or phases.size == 0 or not np.all((phases >= 0) & (phases < 1)):
            raise ValueError(f"push_phases must be phases of the half step in [0, 1), got {self.push_phases!r}")
        half_steps = self.curve_half_steps
        if isinstance(half_steps, bool) or not isinstance(half_steps, (int, np.integer)) or half_steps < 1:
            raise ValueError(f"curve_half_steps must be a whole number of half steps >= 1, got {half_steps!r}")


def factor_kwargs(name: str, value) -> dict:
    """The env keywords that fix a factor at ``value``."""
    if name in ("mass_scale", "friction_scale", "motor_strength"):
        return {} if value == 1.0 else {name: (float(value), float(value))}
    if name == "action_latency":
        return {"action_latency": int(value), "action_latency_min": int(value)} if value else {}
    return {name: float(value)} if value else {}


# ---------------------------------------------------------------------------- controllers
def expert_controller(env):
    """The planner's expert of ``env`` (:func:`biped_envs.make_expert`) as ``predict(obs) -> action``."""
    from . import make_expert

    expert = make_expert(env)
    return lambda obs: expert.predict(obs, deterministic=True)[0]


def zero_controller(env):
    """The zero action: in residual control, the env's PD on the reference (and its feed-forward when
    ``feedforward``)."""
    shape = env.action_space.shape
    return lambda obs: np.zeros(shape, dtype=np.float32)


# ---------------------------------------------------------------------------- trials
@dataclass(frozen=True)
class Trial:
    kind: str
    """"push" or "curve"."""
    key: tuple
    """What the trial belongs to: ("push", direction, dv) or ("curve", factor, value)."""
    env_kwargs: tuple
    """The env's keywords beyond the panel's base ones, as sorted (name, value) pairs."""
    seed: int
    push: tuple | None = None
    """(time [s], dv [m/s], heading [rad], duration [s]) of a push."""
    half_steps: float = 10.0
    """How long the trial walks [half steps]."""


_ENVS: dict = {}
"""A worker's envs and controllers, per (env id, keywords, controller)."""


def factory_key(factory) -> tuple:
    """A key equal for equal controller factories across pickling: a partial's function, arguments and
    keywords, a function's module and name. (A pool unpickles a partial anew for every task: keyed by
    the object, each trial of a policy made a new env and loaded the checkpoint again, 30 MB a trial.)"""
    if isinstance(factory, functools.partial):
        return ("partial", factory_key(factory.func), factory.args, tuple(sorted(factory.keywords.items())))
    return (getattr(factory, "__module__", None), getattr(factory, "__qualname__", None) or repr(factory))


def _env_and_controller(env_id, kwargs, factory):
    key = (env_id, kwargs, factory_key(factory))
    if key not in _ENVS:
        env = gym.make(env_id, max_episode_steps=10 ** 7, **dict(kwargs))
        _ENVS[key] = (env, factory(env))
    return _ENVS[key]


def run_trial(env_id: str, base_kwargs: tuple, factory, trial: Trial) -> dict:
    """One trial: survived (no fall), half steps walked, and the walking figures."""
    env, predict = _env_and_controller(env_id, tuple(sorted(base_kwargs + trial.env_kwargs)), factory)
    u = env.unwrapped
    options = None
    if trial.push is not None:
        t, dv, heading, duration = trial.push
        options = {"push": {"time": t, "dv": dv, "direction": heading, "duration": duration}}
    obs, _ = env.reset(seed=trial.seed, options=options)
    steps = int(math.ceil(trial.half_steps * u.gait.half_period / u.dt))
    x0, margins, square, planned = u.frame.hip[0], [], 0.0, 0.0
    terminated = False
    for k in range(steps):
        obs, _, terminated, _, info = env.step(predict(obs))
        margins.append(info["zmp_margin"])
        square += info["torque_square_integral"]
        # the reference's own distance [m]: a library env's speed follows its commands, one gait's is its own
        planned += (info["command"]["reference_speed"] if "command" in info else u.gait.speed) * u.dt
        if terminated:
            break
    walked = (k + 1) * u.dt
    distance = float(u.frame.hip[0] - x0)
    margins = np.array(margins, dtype=float)
    return {"key": trial.key, "seed": trial.seed, "survived": not terminated,
            "half_steps": walked / u.gait.half_period,
            "speed_ratio": distance / planned,
            "margin_mean": float(np.nanmean(margins)) if np.isfinite(margins).any() else math.nan,
            "margin_min": float(np.nanmin(margins)) if np.isfinite(margins).any() else math.nan,
            "J_r": square / distance if distance > 1e-3 else math.nan}


def _run_trial_args(args):
    return run_trial(*args)


class Panel:
    """Runs a panel for one env id (and base keywords) and one controller factory.

    Args:
        env_id, base_kwargs: the env (``gym.make`` keywords, e.g. planner and control).
        factory: picklable ``make(env) -> predict`` (a module-level function or a partial of one).
        settings: :class:`PanelSettings`. workers: processes (1: in this process). log: progress.
    """

    def __init__(self, env_id: str, base_kwargs: dict, factory, settings: PanelSettings = PanelSettings(),
                 workers: int = 2, log=print):
        self.env_id, self.base = env_id, tuple(sorted(base_kwargs.items()))
        self.factory, self.settings, self.workers, self.log = factory, settings, int(workers), log
        probe = gym.make(env_id, **base_kwargs).unwrapped
        self.half_period, self.planar = probe.gait.half_period, probe.robot.planar
        probe.close()
        self._pool = None
        self.trials_run = 0
        self._push_survival = {}

    def _map(self, trials):
        args = [(self.env_id, self.base, self.factory, t) for t in trials]
        self.trials_run += len(trials)
        if self.workers <= 1:
            return [run_trial(*a) for a in args]
        if self._pool is None:
            self._pool = multiprocessing.get_context("spawn").Pool(self.workers)
        return self._pool.map(_run_trial_args, args, chunksize=1)

    def close(self):
        if self._pool is not None:
            self._pool.close()
            self._pool.join()
            self._pool = None

    # ------------------------------------------------------------------ the measures
    def directions(self) -> tuple:
        return ("forward", "backward") if self.planar else ("forward", "backward", "left", "right")

    def push_survival(self, direction: str, dv: float) -> float:
        """The share of (seed, phase) trials that survive a push of dv [m/s] in ``direction`` (measured once
        per (direction, dv): the trials are seeded; dv = 0, the unpushed walk from the cycle's start, once
        for every direction)."""
        key = (direction if dv else None, float(dv))
        if key not in self._push_survival:
            self._push_survival[key] = self._measure_push_survival(direction, dv)
        return self._push_survival[key]

    def _measure_push_survival(self, direction: str, dv: float) -> float:
        s = self.settings
        trials = [Trial("push", ("push", direction, dv), (), seed,
                        ((s.push_after + phase) * self.half_period, dv, DIRECTIONS[direction], s.push_duration),
                        s.push_after + phase + s.survive_after)
                  for seed in range(s.seeds) for phase in s.push_phases]
        base = (("reference_state_init", False),)
        trials = [Trial(t.kind, t.key, base, t.seed, t.push, t.half_steps) for t in trials]
        return float(np.mean([r["survived"] for r in self._map(trials)]))

    def critical_push(self, direction: str) -> dict:
        """The largest dv [m/s] survived in >= threshold of the trials, by bisection."""
        s = self.settings
        lo, hi = 0.0, s.dv_max
        unpushed = self.push_survival(direction, 0.0)
        if unpushed < s.threshold:
            return {"direction": direction, "critical_dv": 0.0, "note": "falls without a push",
                    "survival_unpushed": unpushed}
        if self.push_survival(direction, hi) >= s.threshold:
            return {"direction": direction, "critical_dv": hi, "note": f">= {hi} (the bracket's end)",
                    "survival_unpushed": unpushed}
        while hi - lo > s.resolution:
            mid = round(0.5 * (lo + hi), 4)
            if self.push_survival(direction, mid) >= s.threshold:
                lo = mid
            else:
                hi = mid
        return {"direction": direction, "critical_dv": lo, "note": "", "survival_unpushed": unpushed}

    def scan(self, direction: str) -> list:
        """[{"dv", "survival"}] at each of the settings' ``push_scan`` sizes in ``direction``."""
        return [{"dv": float(dv), "survival": self.push_survival(direction, float(dv))}
                for dv in self.settings.push_scan]

    def curve(self, name: str) -> list:
        """Survival rate (and walking figures) at each of the factor's values."""
        s = self.settings
        trials = [Trial("curve", ("curve", name, value), tuple(sorted(factor_kwargs(name, value).items())), seed,
                        None, s.curve_half_steps)
                  for value in s.factors[name] for seed in range(s.seeds)]
        results = self._map(trials)
        out = []
        for value in s.factors[name]:
            rows = [r for r in results if r["key"] == ("curve", name, value)]
            walking = [r for r in rows if r["survived"]]
            out.append({"factor": name, "value": value, "survival": float(np.mean([r["survived"] for r in rows])),
                        **{k: float(np.nanmean([r[k] for r in walking])) if walking else math.nan
                           for k in ("speed_ratio", "margin_mean", "J_r")},
                        "margin_min": float(np.nanmin([r["margin_min"] for r in walking])) if walking else math.nan})
        return out

    def run(self) -> dict:
        start = time.perf_counter()
        pushes = []
        for direction in self.directions() if self.settings.pushes else ():
            pushes.append(self.critical_push(direction))
            self.log(f"  critical push {direction}: {pushes[-1]['critical_dv']:.2f} m/s {pushes[-1]['note']} "
                     f"({time.perf_counter() - start:.0f} s, {self.trials_run} trials)", flush=True)
        scans = {}
        for direction in self.directions() if self.settings.push_scan else ():
            scans[direction] = self.scan(direction)
            rates = ", ".join(f"{p['dv']:g}: {p['survival']:.0%}" for p in scans[direction])
            self.log(f"  push survival {direction} by dv [m/s]: {rates} ({time.perf_counter() - start:.0f} s)",
                     flush=True)
        curves = {}
        for name in self.settings.factors:
            curves[name] = self.curve(name)
            rates = ", ".join(f"{c['value']}: {c['survival']:.0%}" for c in curves[name])
            self.log(f"  survival vs {name}: {rates} ({time.perf_counter() - start:.0f} s)", flush=True)
        self.close()
        return {"env_id": self.env_id, "base": dict(self.base), "settings": asdict(self.settings),
                "pushes": pushes, "push_scan": scans, "curves": curves, "trials": self.trials_run,
                "seconds": time.perf_counter() - start}


# ---------------------------------------------------------------------------- report
def nominal_point(result: dict) -> dict | None:
    """The panel's nominal world: the first survival-curve point at its factor's nominal value."""
    return next((c for curve in result["curves"].values() for c in curve if c["value"] == NOMINAL[c["factor"]]),
                None)


def markdown(result: dict, name: str) -> str:
    """The panel's table (critical pushes, survival per factor value, the nominal walk's figures)."""
    lines = [f"### {name}", ""]
    if result["pushes"]:
        lines += ["| critical push | " + " | ".join(p["direction"] for p in result["pushes"]) + " |",
                  "|---|" + "---|" * len(result["pushes"]),
                  "| dv [m/s] | " + " | ".join(f"{p['critical_dv']:.2f}" + (f" ({p['note']})" if p["note"] else "")
                                            for p in result["pushes"]) + " |"]
        if all("survival_unpushed" in p for p in result["pushes"]):
            lines.append("| survival unpushed (the push trials' start) | "
                         + " | ".join(f"{p['survival_unpushed']:.0%}" for p in result["pushes"]) + " |")
        lines.append("")
    for direction, points in result.get("push_scan", {}).items():
        cells = ", ".join(f"{p['dv']:g} m/s: {p['survival']:.0%}" for p in points)
        lines += [f"Push survival {direction}: {cells}", ""]
    lines += ["| factor | survival at each value |", "|---|---|"]
    for curve in result["curves"].values():
        cells = ", ".join(f"{c['value']}: {c['survival']:.0%}" for c in curve)
        lines.append(f"| {curve[0]['factor']} | {cells} |")
    n = nominal_point(result)
    if n is not None:
        lines += ["", f"Nominal world: survival {n['survival']:.0%}, speed / reference {n['speed_ratio']:.3f}, ZMP "
                  f"margin mean / min {1e3 * n['margin_mean']:.1f} / {1e3 * n['margin_min']:.1f} mm, J_r "
                  f"{n['J_r']:.4g} N^2 m s. {result['trials']} trials in {result['seconds']:.0f} s."]
    return "\n".join(lines)


def held_range(curve: list, threshold: float = 0.8) -> tuple | None:
    """The factor's values around the nominal one survived in >= threshold of the trials: (lowest,
    highest) of the unbroken run of such values through the nominal, or None if the nominal falls."""
    values = [c["value"] for c in curve]
    ok = [c["survival"] >= threshold for c in curve]
    i = values.index(NOMINAL[curve[0]["factor"]])
    if not ok[i]:
        return None
    lo = hi = i
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    while hi < len(values) - 1 and ok[hi + 1]:
        hi += 1
    return values[lo], values[hi]


def summary(results: dict, threshold: float = 0.8) -> str:
    """One row per controller {(robot, planner): panel result}: the nominal survival, the critical
    pushes, each factor's range held in >= threshold of the trials, and the nominal walk's figures."""
    factors = list(FACTORS)
    head = ["robot", "planner", "nominal survival", "critical push fwd / bwd / left / right [m/s]"]
    head += [f"{f} held" for f in factors] + ["speed / ref", "ZMP margin mean / min [mm]", "J_r [N²m s]",
                                              "trials / wall time"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (robot, planner), result in results.items():
        n = nominal_point(result)
        unpushed = any(p["note"] == "falls without a push" for p in result["pushes"])
        pushes = " / ".join(f"{p['critical_dv']:.2f}" for p in result["pushes"]) + (
            " (< 80 % walk unpushed from the cycle's start)" if unpushed else "")
        held = []
        for f in factors:
            r = held_range(result["curves"][f], threshold) if f in result["curves"] else None
            held.append("—" if r is None else (f"{r[0]}" if r[0] == r[1] else f"{r[0]}–{r[1]}"))
        walk = [f"{n['speed_ratio']:.3f}", f"{1e3 * n['margin_mean']:.0f} / {1e3 * n['margin_min']:.1f}",
                f"{n['J_r']:.3g}"] if n["survival"] > 0 else ["—"] * 3
        lines.append("| " + " | ".join([robot, planner, f"{n['survival']:.0%}", pushes, *held, *walk,
                                        f"{result['trials']} / {result['seconds'] / 60:.1f} min"]) + " |")
    return "\n".join(lines)


def plot(results: dict, path) -> None:
    """Survival curves (one panel per factor, one line per controller), the critical pushes and, where
    measured, the survival by push size."""
    from reference.plotting import pyplot, save_figure

    plt = pyplot()
    factors = list(next(iter(results.values()))["curves"])
    scanned = any(result.get("push_scan") for result in results.values())
    n = len(factors) + 1 + scanned
    fig, axes = plt.subplots(1, n, figsize=(3.0 * n, 3.2), squeeze=False)
    axes = axes[0]
    pushes_ax = axes[len(factors)]
    for name, result in results.items():
        for ax, factor in zip(axes, factors):
            curve = result["curves"][factor]
            ax.plot([c["value"] for c in curve], [c["survival"] for c in curve], "o-", label=name)
            ax.set(xlabel=factor, ylim=(-0.05, 1.05))
        pushes_ax.plot([p["direction"] for p in result["pushes"]], [p["critical_dv"] for p in result["pushes"]],
                       "o-", label=name)
        for direction, points in result.get("push_scan", {}).items():
            axes[-1].plot([q["dv"] for q in points], [q["survival"] for q in points], "o-", label=f"{name} {direction}")
    if scanned:
        axes[-1].set(xlabel="push dv [m/s]", ylabel="survival", ylim=(-0.05, 1.05))
        axes[-1].legend(fontsize=7)
    axes[0].set_ylabel("survival")
    pushes_ax.set(ylabel="critical push dv [m/s]")
    axes[0].legend(fontsize=7)
    save_figure(fig, path)
