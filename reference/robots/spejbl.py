"""SPEJBL, the 13-link 3D biped of Tlalolini, Aoustin & Chevallereau (2008).

Kinematic chain: Table 1 of the paper (Khalil–Kleinfinger modified Denavit–Hartenberg), from the
stance (right) foot, link 0, to the swing (left) foot, link 12. Joints 1–6: right ankle roll, ankle
pitch, knee, hip pitch, hip roll, hip yaw; joints 7–12 the same of the left leg in reverse order.
The torso is rigid on the pelvis, link 6, between the two hip-yaw joints.

Masses and lengths: Table 2. The paper gives no inertias, no offsets r1, d1, r4, d7 and no limits;
the values chosen here, and why, are in :class:`SpejblParameters`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..spatial import homogeneous, rot_z
from .model import Joint, MassElement, build_robot
from .parameters import param

HALF_PI = np.pi / 2
SERVO_RGBA = (0.15, 0.15, 0.18, 1.0)
ALU_RGBA = (0.75, 0.76, 0.80, 1.0)
FOOT_RGBA = (0.85, 0.45, 0.15, 1.0)
TORSO_RGBA = (0.20, 0.40, 0.75, 1.0)


@dataclass(frozen=True)
class SpejblParameters:
    """Every physical parameter of SPEJBL [SI units]; Table 2 of Tlalolini et al. (2008) where it has one."""

    torso_mass: float = param(0.39, "kg", "Table 2 (torso)")
    torso_length: float = param(0.14, "m", "Table 2 (torso)")
    torso_width: float = param(0.16, "m", "choice: a little wider than the hip spacing d7")
    torso_depth: float = param(0.06, "m", "choice: a servo-controller box")
    hip_mass: float = param(0.26, "kg", "Table 2 (hip joints, per leg); split equally over its 3 servos: "
                            "yaw servo on the pelvis ('linked to torso'), roll servo on link 5, pitch servo on link 4")
    thigh_mass: float = param(0.12, "kg", "Table 2")
    thigh_length: float = param(0.12, "m", "Table 2; d4 of Table 1 (hip pitch to knee axis)")
    shin_mass: float = param(0.05, "kg", "Table 2")
    shin_length: float = param(0.12, "m", "Table 2; d3 of Table 1 (knee to ankle pitch axis)")
    ankle_mass: float = param(0.13, "kg", "Table 2 (ankle joints, per leg); half on the foot (roll servo), "
                              "half on link 1 (pitch servo)")
    ankle_height: float = param(0.042, "m", "Table 2 (ankle joints length); d1 of Table 1: sole to the "
                                "intersecting ankle roll and pitch axes")
    foot_mass: float = param(0.30, "kg", "Table 2")
    foot_length: float = param(0.18, "m", "Table 2 and section 6 (L_p)")
    foot_width: float = param(0.11, "m", "Table 2 and section 6 (l_p)")
    foot_thickness: float = param(0.006, "m", "choice: a 0.18 x 0.11 m aluminium plate of 0.30 kg is ~6 mm thick")
    toe_to_ankle: float = param(0.09, "m", "choice (paper: not given): ankle above the middle of the sole, "
                                "as on symmetric servo-robot feet; r1 = -toe_to_ankle (R0 at the toe, z0 forward)")
    knee_offset: float = param(0.0, "m", "choice (paper: r4 not given): hip pitch, knee and ankle pitch in one "
                               "sagittal plane, the usual servo-bracket leg; r10 = r4")
    hip_spacing: float = param(0.13, "m", "choice (paper: d7 not given): the two hip-yaw axes 0.13 m apart, "
                               "so the 0.11 m wide soles stand 2 cm apart")
    servo_size: tuple = param((0.04, 0.02, 0.03), "m", "choice: standard hobby-servo block (along the axis, "
                              "thin side, long side)")
    torque_limit: float = param(2.0, "N m", "choice: a 20 kg cm digital hobby servo at 7.4 V (stall ~1.96 N m)")
    velocity_limit: float = param(5.0, "rad/s", "choice: two thirds of such a servo's no-load 0.14 s/60 deg "
                                  "(7.5 rad/s), where it still delivers useful torque; the paper reports "
                                  "the joint-velocity limits bound the gait at 0.36 m/s")
    ankle_roll_range: tuple = param((-0.6, 0.6), "rad", "choice: servo bracket clearance")
    ankle_pitch_range: tuple = param((-1.2, 1.2), "rad", "choice: servo bracket clearance")
    knee_range: tuple = param((-2.2, 0.1), "rad", "choice: flexion is negative on the stance chain; 0.1 rad past "
                              "straight allowed")
    hip_pitch_range: tuple = param((-1.5, 1.5), "rad", "choice")
    hip_roll_range: tuple = param((-0.6, 0.6), "rad", "choice")
    hip_yaw_range: tuple = param((-0.8, 0.8), "rad", "choice")
    friction_coefficient: float = param(0.7, "1", "section 6: the chosen friction coefficient is 0.7")


# E of eq 23: q_{13-i} = s_i q_i. Derived from Table 1 by the mirror property (tests/reference/test_robots.py):
# the sagittal-plane joints change sign (a reversed chain turns each about an axis the other way),
# roll and yaw joints keep it (the mirror reverses them once more).
EXCHANGE_SIGNS = (1, -1, -1, -1, 1, 1, 1, 1, -1, -1, -1, 1)

JOINT_NAMES = ("r_ankle_roll", "r_ankle_pitch", "r_knee", "r_hip_pitch", "r_hip_roll", "r_hip_yaw",
               "l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll")
LINK_NAMES = ("r_foot", "r_ankle", "r_shin", "r_thigh", "r_hip_pitch_roll", "r_hip_roll_yaw", "torso",
              "l_hip_yaw_roll", "l_hip_roll_pitch", "l_thigh", "l_shin", "l_ankle", "l_foot")


def build(p: SpejblParameters | None = None):
    p = p or SpejblParameters()
    r1, d1, d3, d4, r4, d7 = (-p.toe_to_ankle, p.ankle_height, p.shin_length, p.thigh_length, p.knee_offset,
                              p.hip_spacing)
    h = HALF_PI

    def lim(rng, role):
        return dict(lower=rng[0], upper=rng[1], velocity=p.velocity_limit, effort=p.torque_limit, role=role)

    # Table 1: (alpha, d, theta offset, r) of joints 1..12, then R13 from link 12; the right leg's
    # joints with their range and role (the left leg's are mirrored by build_robot)
    right = [("r_ankle_roll", 0.0, d1, 0.0, r1, p.ankle_roll_range, "ankle_roll"),
             ("r_ankle_pitch", h, 0.0, 0.0, 0.0, p.ankle_pitch_range, "ankle_pitch"),
             ("r_knee", 0.0, d3, 0.0, 0.0, p.knee_range, "knee"),
             ("r_hip_pitch", 0.0, d4, 0.0, r4, p.hip_pitch_range, "hip_pitch"),
             ("r_hip_roll", -h, 0.0, -h, 0.0, p.hip_roll_range, "hip_roll"),
             ("r_hip_yaw", -h, 0.0, 0.0, 0.0, p.hip_yaw_range, "hip_yaw")]
    left = [("l_hip_yaw", 0.0, d7, 0.0, 0.0),
            ("l_hip_roll", h, 0.0, -h, 0.0),
            ("l_hip_pitch", -h, 0.0, 0.0, 0.0),
            ("l_knee", 0.0, d4, 0.0, r4),       # d10 = d4, r10 = r4
            ("l_ankle_pitch", 0.0, d3, 0.0, 0.0),  # d11 = d3
            ("l_ankle_roll", h, 0.0, 0.0, 0.0)]
    joints = [Joint(n, a, d, th, r, **lim(rng, role)) for n, a, d, th, r, rng, role in right]
    # Left limits are filled in by build_robot from the right ones through E.
    joints += [Joint(n, a, d, th, r, 0.0, 0.0, p.velocity_limit, p.torque_limit) for n, a, d, th, r in left]
    # R13 from link 12: r13 = -r1, d13 = d1 (Table 1).
    swing_foot_frame = homogeneous(None, [d1, 0.0, 0.0]) @ homogeneous(rot_z(0.0), [0.0, 0.0, -r1])

    # Mass elements, zero configuration, R0 coordinates (x up, y right, z forward); ankle at z = r1.
    z_a = r1
    hip_x = d1 + d3 + d4
    y_hip = -r4  # r4 runs along z4 = -y0: the hip joints sit r4 inboard of the knee
    sv = p.servo_size
    m_servo_hip = p.hip_mass / 3.0
    right_elements = {
        0: [MassElement("foot_plate", "box", p.foot_mass, (p.foot_thickness, p.foot_width, p.foot_length),
                        (p.foot_thickness / 2, 0.0, -p.foot_length / 2), rgba=FOOT_RGBA),
            MassElement("ankle_roll_servo", "box", p.ankle_mass / 2, (sv[2], sv[1], sv[0]),
                        (p.foot_thickness + sv[2] / 2, 0.0, z_a), rgba=SERVO_RGBA)],
        1: [MassElement("ankle_pitch_servo", "box", p.ankle_mass / 2, (sv[2], sv[0], sv[1]),
                        (d1, 0.0, z_a), rgba=SERVO_RGBA)],
        2: [MassElement("shin", "box", p.shin_mass, (d3, 0.03, 0.02), (d1 + d3 / 2, 0.0, z_a), rgba=ALU_RGBA)],
        3: [MassElement("thigh", "box", p.thigh_mass, (d4, 0.04, 0.03), (d1 + d3 + d4 / 2, -r4 / 2, z_a),
                        rgba=ALU_RGBA)],
        4: [MassElement("hip_pitch_servo", "box", m_servo_hip, (sv[2], sv[0], sv[1]), (hip_x, y_hip, z_a),
                        rgba=SERVO_RGBA)],
        5: [MassElement("hip_roll_servo", "box", m_servo_hip, (sv[1], sv[2], sv[0]),
                        (hip_x + 0.025, y_hip, z_a), rgba=SERVO_RGBA)],
    }
    y_mid = y_hip - d7 / 2
    pelvis_x = hip_x + 0.05
    torso_elements = [
        MassElement("r_hip_yaw_servo", "box", m_servo_hip, (sv[0], sv[1], sv[2]), (pelvis_x, y_hip, z_a),
                    rgba=SERVO_RGBA),
        MassElement("l_hip_yaw_servo", "box", m_servo_hip, (sv[0], sv[1], sv[2]), (pelvis_x, y_hip - d7, z_a),
                    rgba=SERVO_RGBA),
        MassElement("torso", "box", p.torso_mass, (p.torso_length, p.torso_width, p.torso_depth),
                    (pelvis_x + sv[0] / 2 + p.torso_length / 2, y_mid, z_a), rgba=TORSO_RGBA),
    ]
    return build_robot(
        name="spejbl",
        source="Tlalolini, Aoustin & Chevallereau (2008), sections 2.1-2.2, Tables 1-2",
        parameters=p, joints_right=joints, exchange_signs=EXCHANGE_SIGNS, link_names=LINK_NAMES,
        right_elements=right_elements, torso_elements=torso_elements, torso_link=6,
        swing_foot_frame=swing_foot_frame, foot_length=p.foot_length, foot_width=p.foot_width, planar=False,
        friction_coefficient=p.friction_coefficient)
