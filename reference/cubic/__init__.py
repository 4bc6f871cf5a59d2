"""The cubic-polynomial hip and foot trajectory planner of Cuevas, Zaldívar & Rojas (2004), section 3:
the trajectories of eqs 15-24 (:mod:`.trajectories`), the gait by inverse kinematics with the motor roles
of section 3.4 (:mod:`.planner`), the ZMP criterion of eq 11, the ankle-torque bounds of eqs 12-14 and
the period search of section 3.2 item 3 (:mod:`.stability`), and the figures of figs 13-18
(``python -m reference.cubic.figures``)."""
from .planner import (
                      CM,
                      DEFAULTS,
                      PAPER_TABLE,
                      CubicGait,
                      CubicSettings,
                      default_settings,
                      leg_length,
                      paper_settings,
                      plan,
                      scaled_in_time,
)
from .stability import (
                      AnkleTorqueCheck,
                      PeriodCandidate,
                      PeriodSearch,
                      ZmpCheck,
                      ankle_torque_bounds,
                      ankle_torque_check,
                      ankle_torque_eq_12,
                      period_search,
                      support_interval,
                      zmp_criterion,
                      zmp_in_ground,
)
from .trajectories import Piecewise, hermite_quintic, hip_forward, hip_height, swing_forward, swing_height

__all__ = ["CM", "DEFAULTS", "PAPER_TABLE", "CubicGait", "CubicSettings", "default_settings", "leg_length",
           "paper_settings", "plan", "scaled_in_time", "AnkleTorqueCheck", "PeriodCandidate", "PeriodSearch",
           "ZmpCheck", "ankle_torque_bounds", "ankle_torque_check", "ankle_torque_eq_12", "period_search",
           "support_interval", "zmp_criterion", "zmp_in_ground", "Piecewise", "hermite_quintic", "hip_forward",
           "hip_height", "swing_forward", "swing_height"]
