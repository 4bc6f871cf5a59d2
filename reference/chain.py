"""Constant per-robot arrays for the vectorised recursions (the *model* part, cached per robot)."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .robots.urdf import joint_origin


@dataclass(frozen=True, eq=False)
class ChainArrays:
    """T_{j-1, j}(q) = [P_j Rz(q_j), t_j]; link inertial data in link frames."""

    P: np.ndarray
    """(n, 3, 3) constant rotation of each joint frame at q_j = 0 relative to its antecedent."""
    t: np.ndarray
    """(n, 3) origin of frame j in frame j-1 [m]."""
    mass: np.ndarray
    """(N,) link masses [kg], N = n + 1."""
    com: np.ndarray
    """(N, 3) centres of mass in link frames [m]."""
    inertia: np.ndarray
    """(N, 3, 3) inertia tensors about the CoM in link frames [kg m^2]."""
    swing_tip: np.ndarray
    """(4, 4) T_{n, n+1}."""
    gravity: np.ndarray
    """(3,) g in R0 [m/s^2]."""
    inertia_is_diagonal: bool
    """Every link's inertia tensor is diagonal in its link frame (lets the recursion skip zeros)."""


@lru_cache(maxsize=None)
def _chain_arrays_cached(robot_id: int, robot) -> ChainArrays:
    origins = np.stack([joint_origin(j) for j in robot.joints])
    inertia = np.stack([link.inertia for link in robot.links])
    off_diagonal = inertia - inertia * np.eye(3)
    arrays = ChainArrays(
        P=origins[:, :3, :3].copy(), t=origins[:, :3, 3].copy(),
        mass=np.array([link.mass for link in robot.links]),
        com=np.stack([link.com for link in robot.links]),
        inertia=inertia,
        swing_tip=np.asarray(robot.swing_foot_frame, dtype=float),
        gravity=np.asarray(robot.gravity_in_base, dtype=float),
        inertia_is_diagonal=bool(np.all(off_diagonal == 0.0)))
    for a in (arrays.P, arrays.t, arrays.mass, arrays.com, arrays.inertia):
        a.setflags(write=False)
    return arrays


def chain_arrays(robot) -> ChainArrays:
    return _chain_arrays_cached(id(robot), robot)
