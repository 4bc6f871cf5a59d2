"""Robot descriptions: one frozen parameter dataclass per robot, assembled into a :class:`Robot`.

>>> from reference.robots import get_robot
>>> robot = get_robot("spejbl")
>>> robot.joint_names[:3]
('r_ankle_roll', 'r_ankle_pitch', 'r_knee')
"""
from __future__ import annotations

from functools import lru_cache

from .model import GRAVITY, JOINT_ROLES, LEFT_LEG, RIGHT_LEG, Joint, Link, MassElement, Robot, Shape

ROBOT_NAMES = ("spejbl", "planar7", "dany_walker")
"""Names accepted by :func:`get_robot`."""


def get_robot(name: str) -> Robot:
    """The robot called ``name`` (one of :data:`ROBOT_NAMES`), built from its default parameters."""
    if not isinstance(name, str) or name not in ROBOT_NAMES:
        raise ValueError(f"robot name must be one of {ROBOT_NAMES}, got {name!r}")
    return _build(name)


@lru_cache(maxsize=None)
def _build(name: str) -> Robot:
    if name == "spejbl":
        from .spejbl import build
    elif name == "planar7":
        from .planar7 import build
    elif name == "dany_walker":
        from .dany_walker import build
    else:  # pragma: no cover - guarded by get_robot
        raise ValueError(name)
    return build()


__all__ = ["GRAVITY", "JOINT_ROLES", "LEFT_LEG", "RIGHT_LEG", "Joint", "Link", "MassElement", "Robot", "Shape",
           "ROBOT_NAMES", "get_robot"]
