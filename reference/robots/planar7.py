"""planar7: the human-size 7-link planar biped of Al-Shuka, Corves, Vanderborght & Zhu (2019).

Links: stance foot, shank, thigh, torso (HAT: head, arms and trunk), swing thigh, shank and foot;
6 actuated joints (ankle, knee, hip of each leg), all about the lateral axis. Thigh and shank have the
same length Q (section 1.2.3, eq 1-44); the foot has its ankle l7a behind the toe and l7b in front of
the heel (eqs 1-29 to 1-32). The paper gives no body data; masses, centres of mass and radii of
gyration come from Winter's anthropometric table (D. A. Winter, *Biomechanics and Motor Control of
Human Movement*, Table 4.1) for a 70 kg, 1.75 m adult; see :class:`Planar7Parameters`.

The two legs are 0.18 m apart laterally, for a readable picture; the motion is planar, and a lateral
offset changes none of the sagittal equations (Fx, Fz, My).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..spatial import homogeneous, rot_x
from .model import Joint, MassElement, build_robot
from .parameters import param

SKIN = (0.85, 0.70, 0.55, 1.0)
LEG = (0.30, 0.45, 0.70, 1.0)
FOOT = (0.25, 0.25, 0.28, 1.0)

BODY_MASS = 70.0
BODY_HEIGHT = 1.75


@dataclass(frozen=True)
class Planar7Parameters:
    """Every physical parameter of planar7 [SI units]."""

    segment_length: float = param(0.43, "m", "Q, thigh = shank (Al-Shuka eq 1-44); Winter 0.245 H / 0.246 H of a "
                                  "1.75 m adult. Straight-leg hip height 0.928 m, so with the ankle height and a "
                                  "0.5 m step the knee is singular at H = 0.903 m: H = 0.88 m is 2.3 cm from the "
                                  "limit, the compensated 0.86 m 4.3 cm")
    ankle_height: float = param(0.068, "m", "Winter: 0.039 H")
    toe_to_ankle: float = param(0.206, "m", "l7a, ankle to toe tip (Al-Shuka eq 1-29: the rear foot turns about "
                                "its toe at distance l7a from the ankle); foot length 0.152 H = 0.266 m")
    heel_to_ankle: float = param(0.060, "m", "l7b = l7 - l7a, ankle to heel (eq 1-32)")
    foot_width: float = param(0.10, "m", "Winter: 0.055 H = 0.096 m, rounded")
    leg_spacing: float = param(0.18, "m", "choice: lateral distance between the legs' planes (hip joint centres)")
    hat_length: float = param(0.504, "m", "Winter: greater trochanter to glenohumeral joint, 0.818 H - 0.530 H")
    foot_mass: float = param(0.0145 * BODY_MASS, "kg", "Winter: 0.0145 M")
    shank_mass: float = param(0.0465 * BODY_MASS, "kg", "Winter: 0.0465 M")
    thigh_mass: float = param(0.100 * BODY_MASS, "kg", "Winter: 0.100 M")
    hat_mass: float = param(0.678 * BODY_MASS, "kg", "Winter: 0.678 M")
    thigh_com_from_hip: float = param(0.433, "1 (fraction)", "Winter: 0.433 of the length from the proximal joint")
    shank_com_from_knee: float = param(0.433, "1 (fraction)", "Winter: 0.433 from the proximal joint")
    hat_com_from_hip: float = param(0.626, "1 (fraction)", "Winter: 0.626 from the proximal joint")
    thigh_gyration: float = param(0.323, "1 (fraction)", "Winter: radius of gyration about the CoM / length")
    shank_gyration: float = param(0.302, "1 (fraction)", "Winter")
    hat_gyration: float = param(0.496, "1 (fraction)", "Winter")
    foot_gyration: float = param(0.475, "1 (fraction)", "Winter (of the ankle-to-toe length)")
    ankle_range: tuple = param((-0.8, 0.8), "rad", "choice: +-46 deg; positive tilts the shank forward")
    knee_range: tuple = param((-2.3, 0.0), "rad", "choice: flexion is negative on the stance chain, no hyperextension")
    hip_range: tuple = param((-0.6, 2.0), "rad", "choice: extension 34 deg, flexion 115 deg (stance chain)")
    ankle_torque: float = param(150.0, "N m", "choice: human-size actuator, above the ~1.5 N m/kg peak ankle "
                                "moment of gait")
    knee_torque: float = param(150.0, "N m", "choice")
    hip_torque: float = param(200.0, "N m", "choice")
    velocity_limit: float = param(10.0, "rad/s", "choice: above human walking joint speeds (< 6 rad/s)")
    friction_coefficient: float = param(0.5, "1", "section 1.3: mu = 0.5")


EXCHANGE_SIGNS = (-1, -1, -1, -1, -1, -1)
JOINT_NAMES = ("r_ankle", "r_knee", "r_hip", "l_hip", "l_knee", "l_ankle")
LINK_NAMES = ("r_foot", "r_shank", "r_thigh", "torso", "l_thigh", "l_shank", "l_foot")


def _segment_moments(mass, gyration, length, axial_radius, axis=0):
    """Principal moments: Winter's radius of gyration for the transverse axes, a cylinder for the axial one."""
    transverse = mass * (gyration * length) ** 2
    m = [transverse] * 3
    m[axis] = 0.5 * mass * axial_radius ** 2
    return tuple(m)


def build(p: Planar7Parameters | None = None):
    p = p or Planar7Parameters()
    Q, ha, l7a, w = p.segment_length, p.ankle_height, p.toe_to_ankle, p.leg_spacing
    h = np.pi / 2

    def j(name, alpha, d, th, r, rng, effort, b=0.0, role=""):
        return Joint(name, alpha, d, th, r, rng[0], rng[1], p.velocity_limit, effort, 0.0, b, role)

    joints = [
        # Joint 1 uses the Khalil–Kleinfinger tree parameter b to reach the ankle from the toe.
        j("r_ankle", h, ha, 0.0, 0.0, p.ankle_range, p.ankle_torque, b=-l7a, role="ankle_pitch"),
        j("r_knee", 0.0, Q, 0.0, 0.0, p.knee_range, p.knee_torque, role="knee"),
        j("r_hip", 0.0, Q, 0.0, 0.0, p.hip_range, p.hip_torque, role="hip_pitch"),
        j("l_hip", 0.0, 0.0, np.pi, w, (0, 0), p.hip_torque),
        j("l_knee", 0.0, Q, 0.0, 0.0, (0, 0), p.knee_torque),
        j("l_ankle", 0.0, Q, 0.0, 0.0, (0, 0), p.ankle_torque),
    ]
    # Link 6 frame: x down the shank, z left, y backward. R7: x down, y left, z forward, at the toe tip.
    swing_foot_frame = homogeneous(rot_x(h), [ha, -l7a, 0.0])

    za = -l7a
    knee_x, hip_x = ha + Q, ha + 2 * Q
    L_foot = l7a + p.heel_to_ankle
    foot_moments = _segment_moments(p.foot_mass, p.foot_gyration, l7a, 0.03, axis=2)
    right_elements = {
        0: [MassElement("foot", "box", p.foot_mass, (ha, p.foot_width, L_foot), (ha / 2, 0.0, -L_foot / 2 + 0.0),
                        rgba=FOOT, moments=foot_moments)],
        1: [MassElement("shank", "cylinder", p.shank_mass, (0.05, Q), (knee_x - p.shank_com_from_knee * Q, 0.0, za),
                        axis=0, rgba=LEG,
                        moments=_segment_moments(p.shank_mass, p.shank_gyration, Q, 0.05))],
        2: [MassElement("thigh", "cylinder", p.thigh_mass, (0.075, Q), (hip_x - p.thigh_com_from_hip * Q, 0.0, za),
                        axis=0, rgba=LEG,
                        moments=_segment_moments(p.thigh_mass, p.thigh_gyration, Q, 0.075))],
    }
    hat_com_x = hip_x + p.hat_com_from_hip * p.hat_length
    torso_elements = [MassElement("hat", "box", p.hat_mass, (p.hat_length, w + 0.16, 0.22), (hat_com_x, -w / 2, za),
                                  rgba=SKIN, moments=_segment_moments(p.hat_mass, p.hat_gyration, p.hat_length, 0.15))]
    return build_robot(
        name="planar7",
        source="Al-Shuka, Corves, Vanderborght & Zhu (2019), sections 1.1-1.2; Winter's anthropometric Table 4.1",
        parameters=p, joints_right=joints, exchange_signs=EXCHANGE_SIGNS, link_names=LINK_NAMES,
        right_elements=right_elements, torso_elements=torso_elements, torso_link=3,
        swing_foot_frame=swing_foot_frame, foot_length=L_foot, foot_width=p.foot_width, planar=True,
        friction_coefficient=p.friction_coefficient)
