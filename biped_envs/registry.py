"""The per-robot table of the environments: one row per robot, read by the registration, the render
command, the expert report, the training configs, the benchmarks and the tests.

>>> from biped_envs.registry import ROBOT_ENVS
>>> ROBOT_ENVS["spejbl"].env_id
'biped_envs/SpejblWalk-v2'
"""
from __future__ import annotations

from dataclasses import dataclass

from reference.robots import ROBOT_NAMES


@dataclass(frozen=True)
class RobotEnv:
    """What the environments need to know of one robot beyond its description."""

    robot: str
    """Name of the robot description (:func:`reference.robots.get_robot`)."""
    env_id: str
    """The Gymnasium id registered for it (the current version)."""
    label: str
    """Name in tables and figure titles."""
    pd_frequency: float
    """PD bandwidth w [rad/s] registered with its env (see :class:`biped_envs.config.ControlConfig`)."""
    default_planner: str = "optimal"
    """The planner whose gait the env tracks unless told otherwise."""
    planners: tuple = ("optimal", "lipm", "cubic")
    """Planners whose experts walk it (the expert report runs each)."""
    max_episode_steps: int = 1000
    """Registered time limit [control steps]."""
    command_speeds: tuple | None = None
    """(low, high) [m/s]: the library speeds a speed-command env commands (keyword ``command_speeds``;
    None: all it can move between)."""
    why: str = ""
    """The reason for the robot's values (measured where it says so)."""


ROBOT_ENVS = {row.robot: row for row in (
    RobotEnv("spejbl", "biped_envs/SpejblWalk-v2", "SPEJBL", 40.0,
             why="the 3D robots need 40 rad/s to hold their yaw and roll (expert report, tests/biped_envs/"
                 "test_experts.py)"),
    RobotEnv("planar7", "biped_envs/Planar7Walk-v2", "planar7", 20.0, command_speeds=(0.0, 0.75),
             why="torque limits of 150-200 N m for 70 kg saturate above about 25 rad/s (measured: expert "
                 "report); its library's gaits above 0.75 m/s are not commanded: from the registered noisy "
                 "starts at random phases their experts fall in 2, 3, 4 and 10 of 10 seeds (0.816, 0.893, "
                 "0.970, 1.047 m/s; none of 10 at 0.353-0.739), and the fastest (its CoP 0.7 mm from the "
                 "toe) falls after 3.4 s even from a clean start"),
    RobotEnv("dany_walker", "biped_envs/DanyWalkerWalk-v2", "Dany Walker", 40.0, command_speeds=(0.0, 0.25),
             why="as SPEJBL: a 3D robot holding its yaw and roll; its library's 0.271 m/s gait and the "
                 "transitions to it keep the CoP 0.3-0.4 mm from the sole's edge, and from the registered "
                 "noisy starts the transition 0.271 -> 0.239 m/s falls in 3 of 10 seeds, so it is not "
                 "commanded (0.018-0.239 m/s: 20 of 20 random schedules of 40 half steps walk)"),
)}
"""Every robot with an env, in :data:`reference.robots.ROBOT_NAMES` order."""

ENV_IDS = {name: row.env_id for name, row in ROBOT_ENVS.items()}
"""robot name -> env id."""

LEGACY_VERSIONS = {"v1": {"friction_combination": "product", "keep_feet_on_ground": False, "airborne_gains": "stance",
                          "turning_foot_gains": "held"}}
"""Earlier env versions kept registered, with the keywords that reproduce their episodes bit for bit."""
LEGACY_ENV_IDS = {version: {name: row.env_id.rsplit("-", 1)[0] + f"-{version}" for name, row in ROBOT_ENVS.items()}
                  for version in LEGACY_VERSIONS}
"""version -> {robot name -> env id}."""

if tuple(ROBOT_ENVS) != ROBOT_NAMES:  # one row per robot description, in its order
    raise RuntimeError(f"ROBOT_ENVS {tuple(ROBOT_ENVS)} must list the robots {ROBOT_NAMES}")


def robot_env(robot: str) -> RobotEnv:
    """The row of ``robot`` (a robot name); ValueError naming the known ones otherwise."""
    if robot not in ROBOT_ENVS:
        raise ValueError(f"robot must be one of {tuple(ROBOT_ENVS)}, got {robot!r}")
    return ROBOT_ENVS[robot]


def register_all() -> None:
    """Register every robot's env id with Gymnasium (``import biped_envs`` does it)."""
    from gymnasium.envs.registration import register, registry

    for row in ROBOT_ENVS.values():
        versions = [(row.env_id, {})] + [(LEGACY_ENV_IDS[v][row.robot], kw) for v, kw in LEGACY_VERSIONS.items()]
        for env_id, kwargs in versions:
            if env_id not in registry:
                register(id=env_id, entry_point="biped_envs.walk_env:BipedWalkEnv",
                         vector_entry_point="biped_envs.vector_env:BipedWalkVectorEnv",
                         kwargs={"robot": row.robot, **kwargs},  # the PD bandwidth and the rest: EnvConfig's
                         max_episode_steps=row.max_episode_steps)
