"""The frames of the task-space gaits: the stance ground frame G and what the task needs of the standing
robot (its stance ankle, swing-foot tip, torso and leg joints), and the pattern generators' leg measures.

G: origin at the stance ankle projected on the ground, x forward, y left, z up (the papers' sagittal x,
z). The dynamics' stance frame R0 (x0 up, y0 to the right, z0 forward, origin at the stance toe) is G
turned and shifted.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..kinematics import forward_kinematics
from ..pose_tasks import hip_centre_pose
from ..spatial import rot_y

R0_FROM_G = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
"""G -> R0 axes: x_G (forward) = z0, y_G (left) = -y0, z_G (up) = x0."""


@dataclass(frozen=True)
class TaskFrames:
    """G in R0 and the standing robot (q = 0) seen from it."""

    R0_from_G: np.ndarray
    """(3, 3) rotation from G axes to R0 axes."""
    G_origin_in_R0: np.ndarray
    """(3,) the origin of G (the stance ankle's ground projection) in R0 [m]."""
    tip_from_ankle_in_G: np.ndarray
    """(3,) swing-foot tip minus swing ankle, G axes, the foot flat [m]."""
    R_torso0: np.ndarray
    """(3, 3) torso-link orientation in R0, standing."""
    R_tip0: np.ndarray
    """(3, 3) swing-foot tip frame orientation in R0, standing (flat)."""
    leg_points: tuple
    """((hip, knee, ankle) frame indices of the stance leg, of the swing leg)."""


def pitch_joint(robot, word: str, stance: bool = True) -> int:
    """Index of the stance (right, in the stance convention) or swing leg's ``word`` ("hip", "knee",
    "ankle") pitch joint — the one about the lateral axis, not a roll or yaw joint (by its role in the
    robot description)."""
    if word not in ("hip", "knee", "ankle"):
        raise ValueError(f"word must be 'hip', 'knee' or 'ankle', got {word!r}")
    return robot.joint_index("knee" if word == "knee" else f"{word}_pitch", 0 if stance else 1)


@lru_cache(maxsize=None)
def task_frames(robot) -> TaskFrames:
    """G and the standing robot of ``robot`` (cached per robot)."""
    F = forward_kinematics(robot, np.zeros(robot.n_joints))
    origin = F[1, :3, 3].copy()
    origin[0] = 0.0  # the stance ankle's ground projection
    tip0 = F[-1] @ robot.swing_foot_frame
    tip_from_ankle = R0_FROM_G.T @ (tip0[:3, 3] - F[-1, :3, 3])
    # joint j (0-based) turns about the z axis of frame j + 1
    stance = tuple(pitch_joint(robot, word, stance=True) + 1 for word in ("hip", "knee", "ankle"))
    swing = (pitch_joint(robot, "hip", stance=False) + 1, pitch_joint(robot, "knee", stance=False) + 1, robot.n_joints)
    return TaskFrames(R0_FROM_G, origin, tip_from_ankle, F[robot.torso_link, :3, :3].copy(), tip0[:3, :3].copy(),
                      (stance, swing))


def pitch_rotation_in_R0(phi):
    """Rotation by phi about G's left axis, in R0 axes: about -y0."""
    return rot_y(-np.asarray(phi, dtype=float))


@dataclass(frozen=True)
class LegGeometry:
    """What the pattern generators need of a robot's legs [m], from its standing pose."""

    ankle_height: float
    """The ankle joint above the sole."""
    width: float
    """Lateral distance between the ankles."""
    toe_to_ankle: float
    """l7a (Al-Shuka eq 1-29): the ankle behind the toe."""
    heel_to_ankle: float
    """l7b = l7 - l7a: the ankle in front of the heel."""
    leg_length: float
    """The straight-leg height of the hip centre above the ground."""


@lru_cache(maxsize=None)
def leg_geometry(robot) -> LegGeometry:
    """The leg measures of ``robot`` from its standing pose (cached per robot)."""
    F = forward_kinematics(robot, np.zeros(robot.n_joints))
    centre, _ = hip_centre_pose(robot, F[None])
    toe_to_ankle = float(-F[1, 2, 3])
    return LegGeometry(float(F[1, 0, 3]), float(abs(F[-1, 1, 3] - F[1, 1, 3])), toe_to_ankle,
                       float(robot.foot_length - toe_to_ankle), float(centre[0, 0]))


