"""Dany Walker, the 10-DOF servo biped of Cuevas, Zaldívar & Rojas (2004).

Ten aluminium links each carrying a J/R Conrad S-8051 BB servo (section 2), plus the pelvis frame
that carries the controller. Per leg, from the pelvis down: hip roll, hip pitch, knee pitch, ankle
pitch, ankle roll — the arrangement chosen from the paper's description of its Fig. 2 (the roll
joints give the lateral motion, the three pitch joints the sagittal motion the paper controls).
In the chain from the stance foot the order is reversed on the stance leg, as in Tlalolini's Table 1.

The paper gives the hip height (z_h = 20 cm, section 4) but no link data; the lengths, masses and
limits below are servo-scale choices, each with its reason in :class:`DanyWalkerParameters`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..spatial import homogeneous
from .model import Joint, MassElement, build_robot
from .parameters import param

SERVO = (0.12, 0.12, 0.14, 1.0)
ALU = (0.78, 0.80, 0.84, 1.0)
FOOT = (0.80, 0.20, 0.20, 1.0)
BOARD = (0.10, 0.50, 0.25, 1.0)


@dataclass(frozen=True)
class DanyWalkerParameters:
    """Every physical parameter of Dany Walker [SI units]."""

    ankle_height: float = param(0.03, "m", "choice: sole to the (intersecting) ankle pitch and roll axes, "
                                "one servo height")
    shin_length: float = param(0.09, "m", "choice: ankle pitch to knee; with the thigh, a straight-leg hip height of "
                               "0.21 m, so the paper's z_h = 0.20 m (section 4) walks with slightly bent knees")
    thigh_length: float = param(0.09, "m", "choice: knee to hip pitch, equal to the shin")
    hip_spacing: float = param(0.075, "m", "choice: hip-roll axes 7.5 cm apart, the 6 cm soles 1.5 cm apart")
    foot_length: float = param(0.10, "m", "choice: ZMP region (-x_a, x_b) of eq 11 = (-0.05, 0.05) m about the ankle")
    foot_width: float = param(0.06, "m", "choice")
    foot_thickness: float = param(0.004, "m", "choice: aluminium sole plate")
    servo_mass: float = param(0.045, "kg", "choice: standard-size hobby servo (S-8051 datasheet not available)")
    servo_size: tuple = param((0.040, 0.020, 0.038), "m", "choice: standard servo case")
    bracket_mass: float = param(0.015, "kg", "choice: low-density aluminium bracket of one link (section 2)")
    foot_plate_mass: float = param(0.025, "kg", "choice: 0.10 x 0.06 x 0.004 m of aluminium is 0.065 kg; a "
                                   "lightened plate")
    pelvis_mass: float = param(0.10, "kg", "choice: pelvis frame with the PIC controller board (section 2)")
    torque_limit: float = param(0.5, "N m", "choice: standard ball-bearing servo, ~5 kg cm stall at 6 V")
    velocity_limit: float = param(5.0, "rad/s", "choice: 0.19 s/60 deg no-load is 5.5 rad/s")
    ankle_roll_range: tuple = param((-0.5, 0.5), "rad", "choice")
    ankle_pitch_range: tuple = param((-1.0, 1.0), "rad", "choice")
    knee_range: tuple = param((-2.0, 0.1), "rad", "choice: flexion negative on the stance chain")
    hip_pitch_range: tuple = param((-1.5, 1.5), "rad", "choice: servo range")
    hip_roll_range: tuple = param((-0.5, 0.5), "rad", "choice")
    friction_coefficient: float = param(0.6, "1", "choice (not in the paper): aluminium sole on a floor")


EXCHANGE_SIGNS = (1, -1, -1, -1, 1, 1, -1, -1, -1, 1)
JOINT_NAMES = ("r_ankle_roll", "r_ankle_pitch", "r_knee", "r_hip_pitch", "r_hip_roll",
               "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll")
LINK_NAMES = ("r_foot", "r_ankle", "r_shin", "r_thigh", "r_hip", "pelvis",
              "l_hip", "l_thigh", "l_shin", "l_ankle", "l_foot")


def build(p: DanyWalkerParameters | None = None):
    p = p or DanyWalkerParameters()
    r1 = -p.foot_length / 2
    d1, d3, d4, w = p.ankle_height, p.shin_length, p.thigh_length, p.hip_spacing
    h = np.pi / 2

    def j(name, alpha, d, th, r, rng=(0.0, 0.0), role=""):
        # the right leg's joints carry their limits and their role; build_robot mirrors both
        return Joint(name, alpha, d, th, r, rng[0], rng[1], p.velocity_limit, p.torque_limit, role=role)

    joints = [j("r_ankle_roll", 0.0, d1, 0.0, r1, p.ankle_roll_range, "ankle_roll"),
              j("r_ankle_pitch", h, 0.0, 0.0, 0.0, p.ankle_pitch_range, "ankle_pitch"),
              j("r_knee", 0.0, d3, 0.0, 0.0, p.knee_range, "knee"),
              j("r_hip_pitch", 0.0, d4, 0.0, 0.0, p.hip_pitch_range, "hip_pitch"),
              j("r_hip_roll", -h, 0.0, -h, 0.0, p.hip_roll_range, "hip_roll"),
              j("l_hip_roll", 0.0, w, -h, 0.0),
              j("l_hip_pitch", -h, 0.0, 0.0, 0.0),
              j("l_knee", 0.0, d4, 0.0, 0.0),
              j("l_ankle_pitch", 0.0, d3, 0.0, 0.0),
              j("l_ankle_roll", h, 0.0, 0.0, 0.0)]
    swing_foot_frame = homogeneous(None, [d1, 0.0, -r1])

    za, sv, ms, mb = r1, p.servo_size, p.servo_mass, p.bracket_mass
    knee_x, hip_x = d1 + d3, d1 + d3 + d4
    t = p.foot_thickness
    right_elements = {
        0: [MassElement("sole", "box", p.foot_plate_mass, (t, p.foot_width, p.foot_length), (t / 2, 0.0, r1),
                        rgba=FOOT),
            MassElement("ankle_roll_servo", "box", ms, (sv[1], sv[0], sv[2]), (t + sv[1] / 2, 0.0, za), rgba=SERVO)],
        1: [MassElement("ankle_pitch_servo", "box", ms, (sv[1], sv[0], sv[2]), (d1, 0.0, za), rgba=SERVO),
            MassElement("ankle_bracket", "box", mb, (0.02, 0.05, 0.004), (d1 + 0.012, 0.0, za + 0.021), rgba=ALU)],
        2: [MassElement("knee_servo", "box", ms, (sv[2], sv[0], sv[1]), (knee_x - 0.02, 0.0, za), rgba=SERVO),
            MassElement("shin_bracket", "box", mb, (d3, 0.045, 0.004), (d1 + d3 / 2, 0.0, za - 0.012), rgba=ALU)],
        3: [MassElement("hip_pitch_servo", "box", ms, (sv[2], sv[0], sv[1]), (hip_x - 0.02, 0.0, za), rgba=SERVO),
            MassElement("thigh_bracket", "box", mb, (d4, 0.045, 0.004), (knee_x + d4 / 2, 0.0, za + 0.012), rgba=ALU)],
        4: [MassElement("hip_roll_servo", "box", ms, (sv[1], sv[2], sv[0]), (hip_x + 0.012, 0.0, za), rgba=SERVO),
            MassElement("hip_bracket", "box", mb, (0.004, 0.04, 0.04), (hip_x + 0.025, 0.0, za), rgba=ALU)],
    }
    torso_elements = [MassElement("pelvis", "box", p.pelvis_mass, (0.03, w + 0.04, 0.05),
                                  (hip_x + 0.042, -w / 2, za), rgba=BOARD)]
    return build_robot(
        name="dany_walker",
        source="Cuevas, Zaldívar & Rojas (2004), sections 2 and 4",
        parameters=p, joints_right=joints, exchange_signs=EXCHANGE_SIGNS, link_names=LINK_NAMES,
        right_elements=right_elements, torso_elements=torso_elements, torso_link=5,
        swing_foot_frame=swing_foot_frame, foot_length=p.foot_length, foot_width=p.foot_width, planar=False,
        friction_coefficient=p.friction_coefficient)
