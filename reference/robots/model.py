"""Generic description of a serial biped: links, joints, feet, leg exchange — the data the rest uses.

A robot here is the open chain of Tlalolini et al. (2008, section 2.2): link 0 is the stance (right)
foot and the base, link n the swing (left) foot, joint j (1-based) connects link j-1 to link j and is
described by the Khalil–Kleinfinger parameters of Table 1 (see :mod:`reference.spatial`).

Frames (the same for every robot of the project, after the paper's R0):

* ``R0`` — fixed to the tip (toe) of the stance foot at sole level, laterally under the ankle;
  x0 vertical (up), y0 lateral (pointing away from the swing foot, i.e. to the right), z0 forward
  along the foot. The sole of the stance foot is the rectangle x = 0, -L <= z <= 0, |y| <= W/2.
* ``R_{n+1}`` — the same point on the swing foot: x down, y lateral outward (left), z forward. It is
  R0's twin on the other foot (R13 of the paper); the sole is the same rectangle in this frame.

Link masses and shapes are given once, for the right side, in the zero configuration (straight
standing) and in R0 coordinates; the left side is their mirror image. So the two legs are mirror
images by construction, and the inertial data in each link frame is computed, not typed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..spatial import box_inertia, cylinder_inertia, homogeneous, inverse_transform, kk_transform, rot_x, rot_y
from .mjcf import robot_to_mjcf
from .urdf import robot_to_urdf

GRAVITY = 9.81
"""Gravitational acceleration [m/s^2] used by every robot."""

JOINT_ROLES = ("ankle_roll", "ankle_pitch", "knee", "hip_pitch", "hip_roll", "hip_yaw")
"""What a joint does in its leg. Pitch joints turn about the lateral axis (a planar robot has only
those); the planners and the envs find joints by role, never by name."""
REQUIRED_ROLES = ("ankle_pitch", "knee", "hip_pitch")
RIGHT_LEG, LEFT_LEG = 0, 1


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Joint:
    """A revolute joint: Khalil–Kleinfinger geometry (Tlalolini et al. 2008, Table 1) and limits.

    The joint angle q is measured about z_j; the paper's theta_j equals ``q + theta_offset``.
    """

    name: str
    alpha: float
    """Twist about x_{j-1} [rad]."""
    d: float
    """Distance along x_{j-1} [m]."""
    theta_offset: float
    """Constant added to the joint angle (the -pi/2 of joints 5 and 8 of Table 1) [rad]."""
    r: float
    """Distance along z_j [m]."""
    lower: float
    """Lower position limit [rad]."""
    upper: float
    """Upper position limit [rad]."""
    velocity: float
    """Speed limit |q_dot| [rad/s]."""
    effort: float
    """Torque limit |Gamma| [N m]."""
    gamma: float = 0.0
    """Tree parameter: rotation about z_{j-1} before alpha [rad] (0 in Table 1)."""
    b: float = 0.0
    """Tree parameter: distance along z_{j-1} before alpha [m] (0 in Table 1)."""
    role: str = ""
    """One of :data:`JOINT_ROLES`; authored for the right leg, mirrored onto the left by
    :func:`build_robot`."""

    def transform(self, q):
        """T_{j-1, j}(q), shape q.shape + (4, 4)."""
        return kk_transform(self.alpha, self.d, np.asarray(q, dtype=float) + self.theta_offset, self.r,
                            self.gamma, self.b)


@dataclass(frozen=True)
class MassElement:
    """A solid piece of a link in the zero configuration, in R0 coordinates (the authoring frame).

    ``shape`` is ``"box"`` (``size`` = edge lengths along x0, y0, z0 [m]) or ``"cylinder"``
    (``size`` = (radius, length) [m], its axis along R0 axis number ``axis``).
    """

    name: str
    shape: str
    mass: float
    """[kg]"""
    size: tuple
    center: tuple
    """Centre of the piece in R0, zero configuration [m]."""
    axis: int = 0
    rgba: tuple = (0.6, 0.6, 0.65, 1.0)
    moments: tuple | None = None
    """Principal moments about the centre along x0, y0, z0 [kg m^2] when given by a table
    (anthropometric data); None computes them from the solid shape."""

    def principal_moments(self) -> np.ndarray:
        if self.moments is not None:
            return np.asarray(self.moments, dtype=float)
        if self.shape == "box":
            return box_inertia(self.mass, self.size)
        if self.shape == "cylinder":
            return cylinder_inertia(self.mass, self.size[0], self.size[1], self.axis)
        raise ValueError(f"MassElement {self.name!r}: unknown shape {self.shape!r}")

    def mirrored(self, y_mirror: float) -> "MassElement":
        """Mirror image in the sagittal plane y = ``y_mirror`` [m] of R0."""
        x, y, z = self.center
        return MassElement(self.name, self.shape, self.mass, self.size, (x, 2 * y_mirror - y, z),
                           self.axis, self.rgba, self.moments)


@dataclass(frozen=True, eq=False)
class Shape:
    """A visual and collision primitive in its link frame (as written to the URDF)."""

    kind: str
    size: tuple
    pose: np.ndarray
    """T_link_shape (4, 4); a URDF cylinder lies along the shape's z."""
    rgba: tuple


@dataclass(frozen=True, eq=False)
class Link:
    """Inertial data of one rigid link in its own (Khalil–Kleinfinger) frame."""

    name: str
    mass: float
    """[kg]"""
    com: np.ndarray
    """Centre of mass in the link frame (3,) [m]."""
    principal_moments: np.ndarray
    """Principal moments of inertia about the centre of mass (3,) [kg m^2]."""
    principal_axes: np.ndarray
    """Rotation (3, 3) from the principal frame to the link frame (det = +1)."""
    shapes: tuple = ()

    @property
    def inertia(self) -> np.ndarray:
        """Inertia tensor about the centre of mass in link axes (3, 3) [kg m^2]."""
        R = self.principal_axes
        return R @ np.diag(self.principal_moments) @ R.T


@dataclass(frozen=True, eq=False)
class Robot:
    """One biped: the single source of truth for planners, dynamics, URDF and environments.

    Use :func:`reference.robots.get_robot` to obtain one. Fields are read-only arrays.
    """

    name: str
    source: str
    """The paper (and section) this robot comes from."""
    parameters: Any
    """The robot's frozen parameter dataclass (each field: value, unit, source)."""
    joints: tuple
    links: tuple
    swing_foot_frame: np.ndarray
    """T_{n, n+1}: the swing-foot tip frame R_{n+1} in the frame of the last link (4, 4)."""
    foot_length: float
    """Sole length L along z of the foot frame [m]."""
    foot_width: float
    """Sole width W along y of the foot frame [m]."""
    leg_exchange: np.ndarray
    """E (n, n) of Tlalolini eq 23: q with the left foot in stance = E q with the right in stance."""
    torso_link: int
    """Index of the link that carries the torso (and is its own mirror image)."""
    planar: bool
    """True for a robot that moves in the sagittal plane only (all joint axes lateral)."""
    friction_coefficient: float
    """Coulomb friction coefficient mu between the soles and the ground (Tlalolini eqs 32-33)."""
    world_from_base: np.ndarray = field(default_factory=lambda: _frozen(
        [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]]))
    """Rotation (3, 3) from R0 to a z-up world with x forward: x0 -> +Z, y0 -> -Y, z0 -> +X."""

    # ----------------------------------------------------------------- sizes and names
    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def n_links(self) -> int:
        return len(self.links)

    @property
    def joint_names(self) -> tuple:
        """Actuated joint names in chain order: the order of q in planners, dynamics, URDF and envs."""
        return tuple(j.name for j in self.joints)

    @property
    def link_names(self) -> tuple:
        return tuple(link.name for link in self.links)

    @property
    def total_mass(self) -> float:
        """[kg]"""
        return float(sum(link.mass for link in self.links))

    # ----------------------------------------------------------------- limits
    @property
    def lower_limits(self) -> np.ndarray:
        """[rad] (n,)"""
        return _frozen([j.lower for j in self.joints])

    @property
    def upper_limits(self) -> np.ndarray:
        """[rad] (n,)"""
        return _frozen([j.upper for j in self.joints])

    @property
    def velocity_limits(self) -> np.ndarray:
        """[rad/s] (n,)"""
        return _frozen([j.velocity for j in self.joints])

    @property
    def torque_limits(self) -> np.ndarray:
        """[N m] (n,)"""
        return _frozen([j.effort for j in self.joints])

    @property
    def gravity_in_base(self) -> np.ndarray:
        """Gravity vector g in R0 [m/s^2]: -9.81 along x0."""
        return _frozen([-GRAVITY, 0.0, 0.0])

    # ----------------------------------------------------------------- feet
    def sole_corners(self) -> np.ndarray:
        """The four sole corners (4, 3) [m] in the foot's tip frame (R0, or R_{n+1} on the swing foot),
        counter-clockwise seen from above the stance sole: toe-right, heel-right, heel-left, toe-left."""
        L, W = self.foot_length, self.foot_width
        return _frozen([[0.0, W / 2, 0.0], [0.0, W / 2, -L], [0.0, -W / 2, -L], [0.0, -W / 2, 0.0]])

    # ----------------------------------------------------------------- legs
    def leg_joints(self, leg: int) -> tuple:
        """Indices of the joints of the right (0) or left (1) leg, in chain order: the right leg's run up
        from the stance foot (ankle first), the left leg's down to the swing foot (hip first)."""
        half = self.n_joints // 2
        if leg not in (RIGHT_LEG, LEFT_LEG):
            raise ValueError(f"leg must be {RIGHT_LEG} (right) or {LEFT_LEG} (left), got {leg!r}")
        return tuple(range(half)) if leg == RIGHT_LEG else tuple(range(half, self.n_joints))

    def joint_index(self, role: str, leg: int = RIGHT_LEG) -> int:
        """Index of the joint of ``role`` (:data:`JOINT_ROLES`) in ``leg``; ValueError if it has none."""
        for i in self.leg_joints(leg):
            if self.joints[i].role == role:
                return i
        raise ValueError(f"robot {self.name} has no {role!r} joint in its {('right', 'left')[leg]} leg "
                         f"(its roles: {[self.joints[i].role for i in self.leg_joints(leg)]})")

    def has_role(self, role: str) -> bool:
        return any(j.role == role for j in self.joints)

    def ankle_joints(self, leg: int) -> tuple:
        """The ankle joints (roll and pitch, as the robot has them) of ``leg``: the joints between the foot
        and the knee."""
        return tuple(i for i in self.leg_joints(leg) if self.joints[i].role.startswith("ankle_"))

    def mirror_link(self, j: int) -> int:
        """The link that is link j's mirror image (link 0 <-> link n)."""
        return self.n_links - 1 - j

    # ----------------------------------------------------------------- models
    def urdf(self, planar_rig: bool = False) -> str:
        """The URDF XML text generated from this description (the file PyBullet loads); ``planar_rig``
        adds the sagittal-plane rig of :func:`reference.robots.urdf.robot_to_urdf`."""
        return robot_to_urdf(self, planar_rig)

    def mjcf(self, planar_rig: bool = False) -> str:
        """The MJCF XML text generated from this description (the model MuJoCo loads); ``planar_rig``
        gives the root the sagittal-plane joints of :func:`reference.robots.mjcf.robot_to_mjcf`."""
        return robot_to_mjcf(self, planar_rig)

    def zero_configuration(self) -> np.ndarray:
        return np.zeros(self.n_joints)

    def __repr__(self) -> str:
        return (f"Robot({self.name!r}, {self.n_joints} joints, {self.n_links} links, "
                f"{self.total_mass:.3f} kg)")


# --------------------------------------------------------------------------- building
def chain_transforms_zero(joints) -> np.ndarray:
    """T_{0, j}(q = 0) for j = 0..n, shape (n+1, 4, 4): the zero configuration the link data is authored
    in (the data layer builds itself from its own joints; :func:`reference.kinematics.forward_kinematics`
    is the batched map for any q)."""
    frames = [np.eye(4)]
    for joint in joints:
        frames.append(frames[-1] @ joint.transform(0.0))
    return np.stack(frames)


def _leg_exchange_matrix(signs) -> np.ndarray:
    """Anti-diagonal E with E[i, n-1-i] = signs[i] (paired signs equal, so E E = I)."""
    n = len(signs)
    E = np.zeros((n, n))
    for i, s in enumerate(signs):
        E[i, n - 1 - i] = s
    return E


def _combine(elements):
    """Mass [kg], CoM (3,) and inertia about the CoM (3, 3), all in R0, of a list of MassElements."""
    mass = sum(e.mass for e in elements)
    com = sum(e.mass * np.asarray(e.center, dtype=float) for e in elements) / mass
    inertia = np.zeros((3, 3))
    for e in elements:
        rho = np.asarray(e.center, dtype=float) - com
        inertia += np.diag(e.principal_moments()) + e.mass * (rho @ rho * np.eye(3) - np.outer(rho, rho))
    return mass, com, inertia


def _shape_of(element: MassElement, T_link_R0: np.ndarray) -> Shape:
    if element.shape == "box":
        local = homogeneous(None, element.center)
        size = tuple(float(s) for s in element.size)
    else:
        # A URDF cylinder lies along its own z: turn z onto the element's R0 axis.
        turn = {0: rot_y(np.pi / 2), 1: rot_x(-np.pi / 2), 2: np.eye(3)}[element.axis]
        local = homogeneous(turn, element.center)
        size = (float(element.size[0]), float(element.size[1]))
    return Shape(element.shape, size, _frozen(T_link_R0 @ local), tuple(element.rgba))


def build_robot(*, name, source, parameters, joints_right, exchange_signs, link_names, right_elements,
                torso_elements, torso_link, swing_foot_frame, foot_length, foot_width, planar,
                friction_coefficient) -> Robot:
    """Assemble a Robot from the right half of its description.

    Args:
        joints_right: the n joints in chain order; the limits of the left-leg joints (second half) are
            replaced by the mirror of their partners' limits through E, so only the first half's limits
            are authored.
        exchange_signs: the n signs of E's anti-diagonal (Tlalolini eq 23).
        link_names: n+1 names, chain order.
        right_elements: {link index: [MassElement]} for the links before ``torso_link`` (zero
            configuration, R0 coordinates); the links after it get the mirror images.
        torso_elements: MassElements of the torso link (must be symmetric about the sagittal plane).
        swing_foot_frame: T_{n, n+1} (4, 4).
    """
    n = len(joints_right)
    signs = np.asarray(exchange_signs, dtype=float)
    if len(signs) != n or np.any(signs != signs[::-1]) or np.any(np.abs(signs) != 1):
        raise ValueError(f"exchange_signs must be n={n} values of +-1 with s[i] = s[n-1-i]; got {exchange_signs}")
    E = _leg_exchange_matrix(signs)

    # Left-leg limits are the mirror of the right leg's: q_left = s q_right.
    joints = list(joints_right)
    for i in range(n // 2):
        k, s, src = n - 1 - i, signs[i], joints_right[i]
        lo, hi = (float(v) + 0.0 for v in sorted((s * src.lower, s * src.upper)))
        jk = joints[k]
        if jk.role not in ("", src.role):
            raise ValueError(f"joint {jk.name} has role {jk.role!r}, its mirror {src.name} {src.role!r}")
        joints[k] = Joint(jk.name, jk.alpha, jk.d, jk.theta_offset, jk.r, lo, hi, src.velocity,
                          src.effort, jk.gamma, jk.b, src.role)
    roles = [j.role for j in joints[:n // 2]]
    if any(r not in JOINT_ROLES for r in roles) or len(set(roles)) != len(roles) \
            or any(r not in roles for r in REQUIRED_ROLES):
        raise ValueError(f"the right leg's joint roles must be distinct entries of {JOINT_ROLES} including "
                         f"{REQUIRED_ROLES}, got {roles}")

    frames0 = chain_transforms_zero(joints)  # T_{0, j}(0), j = 0..n
    T_end = frames0[-1] @ swing_foot_frame
    y_mirror = 0.5 * T_end[1, 3]  # the sagittal plane halfway between the feet at q = 0

    elements = {j: list(v) for j, v in right_elements.items()}
    for j, els in right_elements.items():
        if j >= torso_link:
            raise ValueError(f"right_elements: link {j} is not before the torso link {torso_link}")
        elements[n - j] = [e.mirrored(y_mirror) for e in els]
    elements[torso_link] = list(torso_elements)

    links = []
    for j in range(n + 1):
        if not elements.get(j):
            raise ValueError(f"link {j} ({link_names[j]}) has no mass element")
        mass, com_R0, inertia_R0 = _combine(elements[j])
        T_link_R0 = inverse_transform(frames0[j])
        R = T_link_R0[:3, :3]
        com_link = R @ com_R0 + T_link_R0[:3, 3]
        inertia_link = R @ inertia_R0 @ R.T
        moments, axes = np.linalg.eigh(inertia_link)
        if np.linalg.det(axes) < 0:
            axes[:, 0] = -axes[:, 0]
        snapped = np.round(axes)
        if np.abs(axes - snapped).max() < 1e-9 and np.allclose(np.abs(snapped).sum(axis=0), 1.0):
            # principal axes along the link axes (a signed permutation): keep them exact, so that the
            # inertia is exactly diagonal in the link frame and the URDF angles exact multiples of pi/2
            axes = snapped
            moments = np.diag(axes.T @ inertia_link @ axes).copy()
        shapes = tuple(_shape_of(e, T_link_R0) for e in elements[j])
        links.append(Link(link_names[j], float(mass), _frozen(com_link), _frozen(moments), _frozen(axes),
                          shapes))

    return Robot(name=name, source=source, parameters=parameters, joints=tuple(joints), links=tuple(links),
                 swing_foot_frame=_frozen(swing_foot_frame), foot_length=float(foot_length),
                 foot_width=float(foot_width), leg_exchange=_frozen(E), torso_link=torso_link,
                 planar=planar, friction_coefficient=float(friction_coefficient))
