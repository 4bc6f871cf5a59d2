"""Task-space gaits: hip, torso and swing-foot trajectories turned into joint motion by inverse kinematics.

The pattern generators (:mod:`reference.lipm`, :mod:`reference.cubic`) plan the hip centre and the swing
ankle in Cartesian space; this package solves the inverse kinematics of every robot (Al-Shuka et al.
2019, Remark 1-8; Cuevas et al. 2004, section 3.4) and wraps the joint motion as a
:class:`~reference.gait.ReferenceGait`:

* :mod:`.frames` — the stance ground frame G and the standing robot seen from it; the legs' measures;
* :mod:`.targets` — the task motion of a half step (:class:`Targets`) and the poses it asks in R0;
* :mod:`.ik` — the inverse kinematics with exact joint rates and accelerations; the knee's reach;
* :mod:`.hermite` — the C2 quintic Hermite interpolation of the joint-motion table;
* :mod:`.load_split` — the double-support split of the ground reaction between the feet;
* :mod:`.gait` — :class:`TaskSpaceGait`, the reference gait the planners subclass.
"""
from .frames import LegGeometry, leg_geometry, pitch_joint
from .gait import TaskSpaceGait, robot_from_meta, robot_meta
from .ik import knee_cosine, solve_inverse_kinematics
from .targets import Targets, flat_foot_swing

__all__ = ["LegGeometry", "leg_geometry", "pitch_joint", "TaskSpaceGait", "robot_from_meta", "robot_meta",
           "knee_cosine", "solve_inverse_kinematics", "Targets", "flat_foot_swing"]
