"""Argument checks shared by the floor-1 algorithms: clear ValueErrors, never NaN downstream."""
from __future__ import annotations

import numpy as np

from .robots import ROBOT_NAMES, Robot, get_robot


def check_array(value, name: str, last_dim: int | None = None) -> np.ndarray:
    """Float array of ``value`` (complex kept complex: the complex-step derivatives of
    :mod:`reference.optimal.derivatives` run the same code); raises ValueError naming ``name`` on a bad
    shape or non-finite entry."""
    try:
        a = np.asarray(value, dtype=complex if np.iscomplexobj(value) else float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric array, got {value!r}") from exc
    if last_dim is not None and (a.ndim == 0 or a.shape[-1] != last_dim):
        raise ValueError(f"{name} must have shape (..., {last_dim}), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"{name} must be finite; {name}[{', '.join(map(str, bad))}] = {a[tuple(bad)]}")
    return a


def check_configuration(robot, q, name: str = "q") -> np.ndarray:
    """A joint-space array of shape (..., robot.n_joints)."""
    return check_array(q, name, robot.n_joints)


def resolve_robot(robot):
    """A :class:`~reference.robots.Robot` from a Robot or a robot name; ValueError otherwise."""
    if isinstance(robot, Robot):
        return robot
    if isinstance(robot, str):
        return get_robot(robot)
    raise ValueError(f"robot must be a Robot or one of {ROBOT_NAMES}, got {robot!r}")
