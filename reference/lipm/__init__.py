"""The linear-pendulum pattern generators of Al-Shuka, Corves, Vanderborght & Zhu (2019): CoG motion
with a double-support phase (methods 1-3, section 1.1.1, :mod:`.cog`), the foot trajectories of cases 1-4
(section 1.1.2, :mod:`.foot`), the planner of walking patterns 1-3 with inverse kinematics and the knee
and ZMP constraints (sections 1.2.1-1.2.3, :mod:`.planner`: :func:`plan`), the ZMP compensation of Fig.
1-6 (:mod:`.compensation`) and the figures (``python -m reference.lipm.figures``)."""
from .cog import (
                  CogTrajectory,
                  cog_trajectory,
                  double_support_duration,
                  eq_1_16,
                  friction_satisfied,
                  rho_for_double_support,
)
from .planner import LipmGait, LipmSettings, default_settings, plan

__all__ = ["LipmGait", "LipmSettings", "default_settings", "plan", "CogTrajectory", "cog_trajectory",
           "double_support_duration", "eq_1_16", "friction_satisfied", "rho_for_double_support"]
