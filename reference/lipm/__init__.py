"""The linear-pendulum pattern generators of Al-Shuka, Corves, Vanderborght & Zhu (2019): CoG motion
with a double-support phase (methods 1-3, section 1.1.1, :mod:`.cog`) and the flat-foot swing-ankle
trajectories of cases 1 and 2 (section 1.1.2, :mod:`.foot`). Cases 3 and 4, the walking patterns,
inverse kinematics and the ZMP compensation (sections 1.1.2-1.2.4) follow with the planner issue."""
from .planner import LipmGait, LipmSettings, default_settings, plan
from .cog import (CogTrajectory, cog_trajectory, double_support_duration, eq_1_16, friction_satisfied,
                  rho_for_double_support)

__all__ = ["LipmGait", "LipmSettings", "default_settings", "plan", "CogTrajectory", "cog_trajectory", "double_support_duration", "eq_1_16", "friction_satisfied",
           "rho_for_double_support"]
