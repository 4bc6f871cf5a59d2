"""Dynamics in the stance-foot frame (Tlalolini et al. 2008, §2.3–2.4), for every robot.

* :func:`inverse_dynamics` — recursive Newton–Euler: joint torques and the ground wrench, batched;
* :func:`zmp`, :func:`multibody_zmp`, :func:`support_margin`, :func:`friction_ratio` — contact;
* :func:`mass_matrix`, :func:`swing_foot_jacobian` — the floating model (Walker & Orin);
* :func:`impact` — flat-foot impact with take-off of the rear foot and leg exchange.
"""
from .contact import friction_ratio, multibody_zmp, signed_distance_to_polygon, sole_polygon, support_margin, zmp
from .floating import mass_matrix, swing_foot_jacobian
from .impact import ImpactResult, impact
from .newton_euler import PLANAR_WRENCH, generalized_forces, inverse_dynamics, link_motion

__all__ = ["inverse_dynamics", "zmp", "multibody_zmp", "support_margin", "friction_ratio", "signed_distance_to_polygon",
           "sole_polygon", "mass_matrix", "swing_foot_jacobian", "impact", "ImpactResult", "PLANAR_WRENCH",
           "generalized_forces", "link_motion"]
