"""A library of optimal cyclic gaits over a grid of imposed speeds (Tlalolini et al. 2008, §6 and Fig. 8).

    python -m reference.optimal.library --robot spejbl [--speeds 10] [--address auto] [--out runs/...]

For one robot and one single-support duration Ts, each grid speed v is the optimal half step of §4 with
the speed imposed (d / Ts = v, an equality), solved by continuation: from the free optimum outwards,
each speed warm-started from its solved neighbour. The default grid runs from the slowest to the
fastest feasible speed, both bracketed first the same way (J_r is highest at low speeds; at high ones
the joint rates and the CoP bind). A grid speed without a feasible gait stays in the library, reported by
name with its violated constraints — never dropped.

The solves are independent tasks of a *runner* (:class:`SerialRunner`, or
:class:`~reference.optimal.parallel.RayRunner`: a local Ray on the machine's cores or a cluster): the two
continuation chains (below and above the free optimum) run in parallel. ``reference`` itself never
needs Ray (it is imported only by the Ray runner).

A library is one ``.npz`` file (:meth:`GaitLibrary.save`): every gait's parameters, the robot's
parameters, the grid, the problem and solver settings, each solve's report and each infeasible speed's
violations; :meth:`GaitLibrary.load` rebuilds every gait and re-checks it (cyclic, J_r as saved, every
constraint on the dense grid).
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import InfeasibleGaitError
from ..validation import resolve_robot
from . import DEFAULT_STEP_DURATION, optimize_gait
from .gait import OptimalGait, _jsonable, read_file
from .problem import ProblemSettings
from .solver import SolveReport, SolverSettings
from .transition import Transition, impact_gap, optimize_transition

LIBRARY_VERSION = 1
"""Version of the file :meth:`GaitLibrary.save` writes."""

CYCLIC_TOLERANCE = 1e-8
"""[rad, rad/s] a library gait's end state, through the impact and the leg exchange, is its initial state
to within this (eqs 23-24)."""


@dataclass
class GridPoint:
    """The outcome of one solve at an imposed speed."""

    speed: float
    """Imposed speed [m/s]."""
    gait: OptimalGait | None = field(default=None, repr=False)
    """The optimal gait, or None where no feasible gait was found."""
    violations: list = field(default_factory=list)
    """Where infeasible: [(constraint group, worst normalised margin, detail)]; or [("error", 0, message)]
    for a solve that raised something else."""
    seconds: float = 0.0
    """Wall time of the solve [s]."""

    @property
    def feasible(self) -> bool:
        return self.gait is not None

    @property
    def cost(self) -> float:
        """J_r [N^2 m s] (NaN where infeasible)."""
        return self.gait.cost if self.gait is not None else float("nan")


def _reported(solve):
    """(the result or None, its violations, seconds) of ``solve()``, as a task: an infeasible solve keeps
    its violated constraints, one that raises anything else ("error", 0, its message) — reported, never
    lost, and the other tasks go on."""
    t0 = time.perf_counter()
    try:
        result = solve()
    except InfeasibleGaitError as err:
        return None, [(n, float(w), d) for n, w, d in err.violations], time.perf_counter() - t0
    except Exception as err:
        return None, [("error", 0.0, f"{type(err).__name__}: {err}")], time.perf_counter() - t0
    return result, [], time.perf_counter() - t0


def solve_speed(robot_name: str, step_duration: float, speed: float, initial, solver: SolverSettings,
                problem_options: dict, restarts: int = 2) -> GridPoint:
    """One grid solve, as a task (see :func:`_reported`)."""
    return GridPoint(float(speed), *_reported(lambda: optimize_gait(
        robot_name, step_duration, speed=float(speed), initial=initial, solver=solver, restarts=restarts,
        **problem_options)))


def continuation_chain(robot_name: str, step_duration: float, speeds, initial, solver: SolverSettings,
                       problem_options: dict, restarts: int = 2, warm_starts=()) -> list:
    """Solve ``speeds`` in order, each warm-started from the nearest speed solved so far — in this chain or
    among ``warm_starts`` [(speed, P)] — or from ``initial`` (P; None: the problem's guess) when there is
    none, with ``restarts`` SQP restarts each."""
    out, known = [], [(float(v), np.asarray(P)) for v, P in warm_starts]
    for v in speeds:
        start = min(known, key=lambda k: abs(k[0] - v))[1] if known else initial
        point = solve_speed(robot_name, step_duration, v, start, solver, problem_options, restarts)
        out.append(point)
        if point.feasible:
            known.append((float(v), point.gait.parameters))
    return out


@dataclass
class TransitionPoint:
    """The outcome of one transition solve between two grid speeds."""

    start_speed: float
    end_speed: float
    """[m/s] the gaits it joins, from and to."""
    transition: object = field(default=None, repr=False)
    """The :class:`~reference.optimal.transition.Transition`, or None where none was found."""
    violations: list = field(default_factory=list)
    seconds: float = 0.0

    @property
    def feasible(self) -> bool:
        return self.transition is not None


def solve_transition(start: OptimalGait, end: OptimalGait, solver: SolverSettings) -> TransitionPoint:
    """One transition solve, as a task (see :func:`_reported`)."""
    return TransitionPoint(float(start.settings.speed), float(end.settings.speed),
                           *_reported(lambda: optimize_transition(start, end, solver)))


def _free_optimum(robot_name, step_duration, initial, solver, problem_options) -> OptimalGait:
    return optimize_gait(robot_name, step_duration, solver=solver, initial=initial, **problem_options)


class SerialRunner:
    """Runs tasks one after another in this process (the reference for any parallel runner)."""

    def map(self, fn, argument_lists):
        return [fn(*args) for args in argument_lists]


def _bracket(robot_name, step_duration, v_start, P_start, factor, limit, resolution, solver, options):
    """From a feasible (v_start, P_start), continue the speed by ``factor`` per solve towards ``limit``;
    where a solve fails, go on from the last feasible speed with the square root of the factor, until it
    is within ``resolution`` (relative) of 1. Returns every point solved (the caller keeps the feasible
    ones as warm starts) and the extreme feasible speed reached."""
    points, v, P = [], v_start, P_start
    while abs(factor - 1.0) > resolution:
        trial = v * factor
        if (factor > 1 and trial >= limit) or (factor < 1 and trial <= limit):
            trial = limit
        point = solve_speed(robot_name, step_duration, trial, P, solver, options, restarts=1)
        points.append(point)
        if point.feasible:
            v, P = trial, point.gait.parameters
            if trial == limit:
                break
        else:
            factor = factor ** 0.5
    return points, v


class GaitLibrary:
    """Optimal cyclic gaits of one robot at one Ts over a grid of imposed speeds.

    Attributes:
        robot, step_duration (Ts [s]), settings (the ProblemSettings shared by every speed, ``speed``
        aside), solver (SolverSettings), points (the GridPoints in grid order).
    """

    def __init__(self, robot, settings: ProblemSettings, solver: SolverSettings, points, transitions=()):
        self.robot = resolve_robot(robot)
        self.settings = replace(settings, speed=None)
        self.step_duration = settings.step_duration
        self.solver = solver
        self.points = sorted(points, key=lambda p: p.speed)
        self.transitions = {(t.start_speed, t.end_speed): t for t in transitions}
        """{(from speed, to speed) [m/s]: TransitionPoint} between neighbouring feasible grid speeds."""

    # ------------------------------------------------------------------ contents
    @property
    def speeds(self) -> np.ndarray:
        """The grid [m/s], ascending."""
        return np.array([p.speed for p in self.points])

    @property
    def feasible(self) -> list:
        """The grid points with a gait, ascending speed."""
        return [p for p in self.points if p.feasible]

    @property
    def infeasible(self) -> dict:
        """{speed [m/s]: its violations} for the grid speeds without a gait."""
        return {p.speed: p.violations for p in self.points if not p.feasible}

    @property
    def gaits(self) -> list:
        """The feasible gaits, ascending speed."""
        return [p.gait for p in self.feasible]

    def neighbour_pairs(self) -> list:
        """(from, to) speed pairs of neighbouring feasible gaits, both directions, ascending."""
        v = [p.speed for p in self.feasible]
        return [pair for a, b in zip(v[:-1], v[1:]) for pair in ((a, b), (b, a))]

    def joined(self) -> range:
        """The indices into :attr:`feasible` of the widest run of neighbouring speeds joined by feasible
        transitions both ways: the speeds a ladder can move between freely (the first such run of the
        widest, ascending)."""
        v = [p.speed for p in self.feasible]
        if not v:
            return range(0)
        both = [all(pair in self.transitions and self.transitions[pair].feasible for pair in ((a, b), (b, a)))
                for a, b in zip(v[:-1], v[1:])]
        best, start = range(0, 1), 0
        for i, ok in enumerate(both + [False]):
            if not ok:
                if i + 1 - start > len(best):
                    best = range(start, i + 1)
                start = i + 1
        return best

    def transition(self, start_speed: float, end_speed: float):
        """The Transition from the grid speed ``start_speed`` to its neighbour ``end_speed`` [m/s]."""
        point = self.transitions.get((start_speed, end_speed))
        if point is None or not point.feasible:
            why = "not solved" if point is None else "infeasible: " + ", ".join(v[0] for v in point.violations)
            raise ValueError(f"no transition from {start_speed} to {end_speed} m/s in the {self.robot.name} "
                             f"library ({why}); its pairs: {self.neighbour_pairs()}")
        return point.transition

    def nearest(self, speed: float) -> OptimalGait:
        """The feasible gait whose imposed speed is nearest ``speed`` [m/s]."""
        if not np.isfinite(speed):
            raise ValueError(f"speed must be a finite number of m/s, got {speed!r}")
        points = self.feasible
        if not points:
            raise ValueError(f"the {self.robot.name} library has no feasible gait")
        return min(points, key=lambda p: abs(p.speed - speed)).gait

    def cyclic_residual(self, gait: OptimalGait) -> float:
        """max |end state through the impact and the leg exchange - initial state| [rad, rad/s]: the
        spline's own end (q, qd at Ts-) mapped by eqs 23-24, against q0, qd0."""
        return impact_gap(gait, gait)

    def check(self) -> list:
        """Every gait's and transition's failures of the library's promises: cyclic (a transition: joining
        its gaits) to :data:`CYCLIC_TOLERANCE`, and every constraint within the solver's check tolerance
        on the dense grid. Returns [(speed or (from, to) speeds, what)]."""
        entries = [(p.speed, "", p.gait, self.cyclic_residual(p.gait)) for p in self.feasible]
        entries += [(key, "transition ", t.transition, t.transition.landing_residual())
                    for key, t in self.transitions.items() if t.feasible]
        out = []
        for key, what, piece, residual in entries:
            if residual > CYCLIC_TOLERANCE:
                out.append((key, f"{what}does not join its cycle: residual {residual:.3g}"))
            bad = {k: m for k, m in piece.constraint_margins.items() if m < -self.solver.check_tolerance}
            if bad:
                out.append((key, f"{what}violates {bad} on the dense grid"))
        return out

    def __repr__(self) -> str:
        bad = sum(not t.feasible for t in self.transitions.values())
        return (f"GaitLibrary({self.robot.name}, Ts = {self.step_duration} s, {len(self.points)} speeds "
                f"{self.speeds.min():.3f}..{self.speeds.max():.3f} m/s, {len(self.infeasible)} infeasible; "
                f"{len(self.transitions)} transitions, {bad} infeasible)")

    # ------------------------------------------------------------------ persistence
    def save(self, path) -> None:
        """One ``.npz``: the feasible gaits' parameters (rows in grid order) and the metadata."""
        meta = {"version": LIBRARY_VERSION, "kind": "gait_library", "robot": self.robot.name,
                "robot_parameters": _jsonable(asdict(self.robot.parameters)),
                "problem_settings": asdict(self.settings), "solver_settings": asdict(self.solver),
                "grid": [p.speed for p in self.points],
                "points": [{"speed": p.speed, "feasible": p.feasible, "seconds": p.seconds,
                            "cost": p.cost if p.feasible else None,
                            "report": asdict(p.gait.report) if p.feasible and p.gait.report else None,
                            "violations": [list(v) for v in p.violations]} for p in self.points],
                "transitions": [{"from": t.start_speed, "to": t.end_speed, "feasible": t.feasible,
                                 "seconds": t.seconds, "cost": t.transition.cost if t.feasible else None,
                                 "report": asdict(t.transition.report) if t.feasible and t.transition.report else None,
                                 "violations": [list(v) for v in t.violations]} for t in self.transitions.values()]}
        parameters = np.array([p.gait.parameters for p in self.feasible]) if self.feasible else np.zeros((0, 0))
        feasible = [t for t in self.transitions.values() if t.feasible]
        transition_parameters = np.array([t.transition.parameters for t in feasible]) if feasible else np.zeros((0, 0))
        with open(Path(path), "wb") as fh:
            np.savez(fh, parameters=parameters, transition_parameters=transition_parameters,
                     meta=np.array(json.dumps(_jsonable(meta))))

    @classmethod
    def load(cls, path) -> "GaitLibrary":
        """Read a library written by :meth:`save`, rebuild every gait and re-check it (raises ValueError
        naming the speed where a gait is not cyclic, has another J_r than saved, or violates a constraint)."""
        meta, arrays, robot, base, solver = read_file(path, "gait_library", LIBRARY_VERSION, "gait-library")
        parameters = arrays["parameters"]
        transition_parameters = arrays.get("transition_parameters", np.zeros((0, 0)))
        points, row = [], 0
        for entry in meta["points"]:
            if entry["feasible"]:
                report = SolveReport(**entry["report"]) if entry["report"] else None
                gait = OptimalGait(robot, replace(base, speed=entry["speed"]), parameters[row], solver, report)
                row += 1
                if not np.isclose(gait.cost, entry["cost"], rtol=1e-9, atol=0.0):
                    raise ValueError(f"{path}: at {entry['speed']} m/s J_r recomputed as {gait.cost!r}, saved "
                                     f"{entry['cost']!r}")
                points.append(GridPoint(entry["speed"], gait, [], entry["seconds"]))
            else:
                points.append(GridPoint(entry["speed"], None, [tuple(v) for v in entry["violations"]],
                                        entry["seconds"]))
        gaits = {p.speed: p.gait for p in points if p.feasible}
        transitions, row = [], 0
        for entry in meta.get("transitions", []):
            a, b = entry["from"], entry["to"]
            if entry["feasible"]:
                report = SolveReport(**entry["report"]) if entry["report"] else None
                transition = Transition(gaits[a], gaits[b], transition_parameters[row], report)
                row += 1
                if not np.isclose(transition.cost, entry["cost"], rtol=1e-9, atol=0.0):
                    raise ValueError(f"{path}: the transition {a} -> {b} m/s has J_r {transition.cost!r}, saved "
                                     f"{entry['cost']!r}")
                transitions.append(TransitionPoint(a, b, transition, [], entry["seconds"]))
            else:
                transitions.append(TransitionPoint(a, b, None, [tuple(v) for v in entry["violations"]],
                                                   entry["seconds"]))
        library = cls(robot, base, solver, points, transitions)
        failures = library.check()
        if failures:
            raise ValueError(f"{path}: the re-check failed: {failures}")
        return library


def build_library(robot, step_duration: float | None = None, speeds=None, count: int = 10,
                  solver: SolverSettings | None = None, runner=None, resolution: float = 0.02, initial=None,
                  transitions: bool = True, verbose: bool = True, **problem_options) -> GaitLibrary:
    """Solve the optimal gaits of ``robot`` over a speed grid by continuation.

    Args:
        robot: a Robot or a robot name.
        step_duration: Ts [s]; None takes :data:`DEFAULT_STEP_DURATION`.
        speeds: the grid [m/s]; None: ``count`` speeds evenly from the slowest to the fastest feasible
            one, each reached by continuation from the free optimum (steps of 15 % up, 30 % down,
            shortened where a solve fails, to ``resolution`` relative).
        count: grid size when ``speeds`` is None (>= 8).
        solver: SQP settings (default: quiet, exact derivatives).
        runner: runs the solves (``map(fn, argument_lists)``): :class:`SerialRunner` (default) or
            :class:`~reference.optimal.parallel.RayRunner`.
        initial: the free optimum's starting point (an OptimalGait or P; default the problem's guess).
        transitions: also solve the optimal transitions between neighbouring feasible speeds, both ways.
        **problem_options: other ProblemSettings fields, shared by every speed.
    """
    robot = resolve_robot(robot)
    Ts = DEFAULT_STEP_DURATION[robot.name] if step_duration is None else float(step_duration)
    solver = solver or SolverSettings(verbose=False)
    runner = runner or SerialRunner()
    if speeds is None and count < 8:
        raise ValueError(f"count must be >= 8 (the grid of the issue), got {count}")
    say = print if verbose else (lambda *a, **k: None)
    t0 = time.perf_counter()
    initial = initial.parameters if isinstance(initial, OptimalGait) else initial
    # every solve is a runner task, the free optimum too: the same threads, the same bits
    free = runner.map(_free_optimum, [(robot.name, Ts, initial, solver, problem_options)])[0]
    say(f"{robot.name}: free optimum v = {free.speed:.4f} m/s, J_r = {free.cost:.5g} "
        f"({time.perf_counter() - t0:.1f} s)", flush=True)
    solved = [GridPoint(free.speed, free)]
    if speeds is None:
        floor = 1.05 * free.settings.min_step_length / Ts  # the shortest forward half step
        up, down = runner.map(_bracket, [
            (robot.name, Ts, free.speed, free.parameters, 1.15, 10.0 * free.speed, resolution, solver, problem_options),
            (robot.name, Ts, free.speed, free.parameters, 1 / 1.3, floor, resolution, solver, problem_options)])
        (up_points, v_max), (down_points, v_min) = up, down
        solved += [p for p in up_points + down_points if p.feasible]
        speeds = np.linspace(v_min, v_max, count)
        say(f"  feasible speeds {v_min:.4f} .. {v_max:.4f} m/s ({time.perf_counter() - t0:.1f} s)", flush=True)
    speeds = np.sort(np.asarray(speeds, dtype=float))
    if speeds.ndim != 1 or len(speeds) == 0 or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0):
        raise ValueError(f"speeds must be positive finite numbers of m/s, got {speeds!r}")
    # a grid speed already solved (the bracketed extremes) is kept as it is, not solved again
    known = {p.speed: p for p in solved if p.feasible and p.gait.settings.speed is not None}
    reused = [known[v] for v in speeds if v in known]
    speeds = np.array([v for v in speeds if v not in known])
    # two continuation chains outward from the free optimum, each speed started from the nearest speed
    # solved so far (the bracketing's solves included)
    below, above = speeds[speeds <= free.speed][::-1], speeds[speeds > free.speed]
    warm = [(p.speed, p.gait.parameters) for p in solved]
    tasks = [(robot.name, Ts, chain, None, solver, problem_options, 2, warm) for chain in (below, above) if len(chain)]
    points = reused + [p for chain in runner.map(continuation_chain, tasks) for p in chain]
    for p in sorted(points, key=lambda p: p.speed):
        say(f"  v = {p.speed:.4f} m/s: " + (f"J_r = {p.cost:.5g} ({p.seconds:.1f} s)" if p.feasible else
                                            "infeasible: " + ", ".join(v[0] for v in p.violations)), flush=True)
    settings = replace(free.settings, speed=None)
    library = GaitLibrary(robot, settings, solver, points)
    if transitions:
        pairs = library.neighbour_pairs()
        gaits = {p.speed: p.gait for p in library.feasible}
        say(f"  {len(pairs)} transitions between neighbouring speeds:", flush=True)
        results = runner.map(solve_transition, [(gaits[a], gaits[b], solver) for a, b in pairs])
        for t in results:
            say(f"  {t.start_speed:.4f} -> {t.end_speed:.4f} m/s: " + (
                f"J_r = {t.transition.cost:.5g} ({t.seconds:.1f} s)" if t.feasible else
                "infeasible: " + ", ".join(v[0] for v in t.violations)), flush=True)
        library = GaitLibrary(robot, settings, solver, points, results)
    say(f"  {library!r} in {time.perf_counter() - t0:.1f} s", flush=True)
    return library


# ---------------------------------------------------------------------- command line
def cost_against_speed_figure(library: GaitLibrary, path) -> None:
    """J_r against the imposed speed over the grid, infeasible speeds marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    feasible = library.feasible
    ax.plot([p.speed for p in feasible], [p.cost for p in feasible], "o-", label="optimal gait")
    bad = list(library.infeasible)
    if bad:
        ax.plot(bad, np.full(len(bad), min((p.cost for p in feasible), default=1.0)), "rx", label="infeasible")
    ax.set_xlabel("imposed speed v [m/s]")
    ax.set_ylabel("J_r [N² m s]")
    ax.set_title(f"{library.robot.name}: optimal gaits, Ts = {library.step_duration} s")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    import argparse

    from ..robots import ROBOT_NAMES

    parser = argparse.ArgumentParser(prog="python -m reference.optimal.library",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="spejbl", choices=ROBOT_NAMES)
    parser.add_argument("--step-duration", type=float, default=None, help="Ts [s] (default: the robot's)")
    parser.add_argument("--speeds", type=int, default=10, help="grid size (>= 8), slowest to fastest feasible")
    parser.add_argument("--address", default=None,
                        help="join this Ray cluster ('auto', 'ray://host:port'); default: a local Ray")
    parser.add_argument("--workers", type=int, default=None,
                        help="CPUs of the local Ray (default: all); 1 runs serially without Ray")
    parser.add_argument("--out", type=Path, default=None, help="directory (default runs/library_<robot>)")
    parser.add_argument("--initial", type=Path, default=None,
                        help="an optimal-gait file (OptimalGait.save) to start the free optimum from (default: "
                             "the problem's guess; the problem has several local optima)")
    args = parser.parse_args(argv)
    if args.speeds < 8:
        parser.error(f"--speeds must be >= 8, got {args.speeds}")
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    out = args.out or Path("runs") / f"library_{args.robot}"
    out.mkdir(parents=True, exist_ok=True)
    if args.workers == 1 and args.address is None:
        runner = SerialRunner()
    else:
        from .parallel import RayRunner

        runner = RayRunner(address=args.address, num_cpus=args.workers)
    t0 = time.perf_counter()
    initial = OptimalGait.load(args.initial) if args.initial is not None else None
    if initial is not None and initial.robot.name != args.robot:
        parser.error(f"--initial is a gait of {initial.robot.name}, not of {args.robot}")
    library = build_library(args.robot, args.step_duration, count=args.speeds, runner=runner, initial=initial)
    seconds = time.perf_counter() - t0
    library.save(out / "library.npz")
    cost_against_speed_figure(library, out / "cost_vs_speed.png")
    lines = [f"# Gait library: {args.robot}, Ts = {library.step_duration} s", "",
             f"Built in {seconds:.0f} s ({type(runner).__name__}). `python -m reference.optimal.library "
             f"--robot {args.robot}" + (f" --initial {args.initial}" if args.initial else "")
             + f" --out {out}` regenerates it.", "",
             "| v [m/s] | feasible | J_r [N² m s] | d [m] | solve [s] | violated |", "|---|---|---|---|---|---|"]
    for p in library.points:
        lines.append(f"| {p.speed:.4f} | {p.feasible} | {p.cost:.5g} | "
                     f"{p.gait.step_length if p.feasible else float('nan'):.4f} | {p.seconds:.1f} | "
                     + ", ".join(v[0] for v in p.violations) + " |")
    if library.transitions:
        lines += ["", "Transitions (from one gait's initial state to its neighbour's pre-impact state):", "",
                  "| from v [m/s] | to v [m/s] | feasible | J_r [N² m s] | solve [s] | violated |",
                  "|---|---|---|---|---|---|"]
        for (a, b), t in sorted(library.transitions.items()):
            lines.append(f"| {a:.4f} | {b:.4f} | {t.feasible} | "
                         f"{t.transition.cost if t.feasible else float('nan'):.5g} | {t.seconds:.1f} | "
                         + ", ".join(v[0] for v in t.violations) + " |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out / 'library.npz'}, {out / 'cost_vs_speed.png'}, {out / 'summary.md'}")


if __name__ == "__main__":  # run under the module's own name, so that Ray pickles its tasks by reference
    from reference.optimal.library import main as _main

    _main()
