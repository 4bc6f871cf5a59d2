"""Reference gaits for the environments: the planners' output, shipped with the package.

Solving the optimal gait takes 3-30 s per robot, too long for every ``gym.make``: the default gaits
are solved once by ``python -m biped_envs.assets --gaits`` and committed under ``assets/gaits``.
Loading one re-evaluates it from its parameters and checks its cost and its robot description, and
the tests re-check every constraint; a stale or foreign file is refused, never used.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from reference.gait import ReferenceGait
from reference.robots import ROBOT_NAMES

GAIT_DIR = Path(__file__).resolve().parent / "assets" / "gaits"
PLANNERS = ("optimal", "lipm", "cubic")
"""Planners whose gaits the environments can take by name. The optimal gaits are shipped solved; the
LIPM and cubic pattern generators are closed-form and planned at ``gym.make`` (20-40 ms)."""


def gait_path(robot_name: str, planner: str) -> Path:
    return GAIT_DIR / f"{robot_name}_{planner}.npz"


@lru_cache(maxsize=None)
def reference_gait(robot_name: str, planner: str = "optimal") -> ReferenceGait:
    """The shipped reference gait of ``planner`` for robot ``robot_name``."""
    if robot_name not in ROBOT_NAMES:
        raise ValueError(f"robot must be one of {ROBOT_NAMES}, got {robot_name!r}")
    if planner not in PLANNERS:
        raise ValueError(f"planner must be one of {PLANNERS} or a ReferenceGait, got {planner!r}")
    if planner == "lipm":
        from reference.lipm import plan
        return plan(robot_name)
    if planner == "cubic":
        from reference.cubic import plan
        return plan(robot_name)
    from reference.optimal import OptimalGait

    path = gait_path(robot_name, planner)
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `python -m biped_envs.assets --gaits`")
    return OptimalGait.load(path)


def library_path(robot_name: str) -> Path:
    return GAIT_DIR / f"{robot_name}_library.npz"


@lru_cache(maxsize=None)
def reference_library(robot_name: str):
    """The shipped gait library of robot ``robot_name`` (``python -m reference.optimal.library``), loaded
    and re-checked once per process (1-3 s): the speed-command envs' (``planner="library"``)."""
    if robot_name not in ROBOT_NAMES:
        raise ValueError(f"robot must be one of {ROBOT_NAMES}, got {robot_name!r}")
    from reference.optimal.library import GaitLibrary

    path = library_path(robot_name)
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `python -m reference.optimal.library --robot {robot_name}` "
                                f"and copy its library.npz there (see the README)")
    return GaitLibrary.load(path)


def write_gaits(directory: Path | None = None) -> list[Path]:
    """Solve and write the default gait of every robot (``python -m biped_envs.assets --gaits``)."""
    from reference.optimal import optimize_gait

    directory = Path(directory) if directory is not None else GAIT_DIR
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in ROBOT_NAMES:
        gait = optimize_gait(name)
        path = directory / f"{name}_optimal.npz"
        gait.save(path)
        paths.append(path)
    return paths


@lru_cache(maxsize=None)
def solved_gait(robot_name: str, planner: str, step_duration: float | None, speed: float | None) -> ReferenceGait:
    """A gait solved on demand for other planner parameters (Ts [s], speed [m/s]); cached per process.
    The optimal planner takes 3-30 s."""
    if planner in ("lipm", "cubic"):
        raise ValueError(f"step_duration and speed are optimal-planner parameters; for {planner!r} pass a gait "
                         f"planned with reference.{planner}.plan(robot, ...) as the planner")
    if planner != "optimal":
        raise ValueError(f"planner must be one of {PLANNERS} or a ReferenceGait, got {planner!r}")
    from reference.optimal import SolverSettings, optimize_gait

    start = reference_gait(robot_name, planner)
    same_duration = step_duration is None or step_duration == start.settings.step_duration
    return optimize_gait(robot_name, step_duration, speed, initial=start if same_duration else None,
                         solver=SolverSettings(verbose=False))
