"""Ground-contact quantities: ZMP / centre of pressure, support-polygon margin, friction ratio.

The sole of the stance foot is the plane x0 = 0 of R0 (Tlalolini §2.3); ZMP points are returned as
3-vectors ``zmp_in_base`` = (0, y, z) in R0. For a planar robot the wrench is (Fx, Fz, My) and the ZMP
has no lateral coordinate: y is returned as 0.
"""
from __future__ import annotations

import numpy as np

from ..chain import chain_arrays
from ..validation import check_array, resolve_robot
from .newton_euler import _prepare, link_motion, link_wrenches


def _full_wrench(robot, wrench):
    if robot.planar:
        w = check_array(wrench, "wrench", 3)
        full = np.zeros(w.shape[:-1] + (6,))
        full[..., [0, 2, 4]] = w
        return full
    return check_array(wrench, "wrench", 6)


MIN_NORMAL_FORCE = 1e-6
"""A ZMP needs a normal force of at least this fraction of the robot's weight (else it is undefined)."""


def _check_normal_force(robot, fx, name):
    limit = MIN_NORMAL_FORCE * robot.total_mass * 9.81
    bad = np.atleast_1d(fx <= limit)
    if np.any(bad):
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"{name}: the normal force Fx must be positive (> {limit:.3g} N) for a ZMP, got "
                         f"Fx = {float(np.atleast_1d(fx)[index]):.6g} N at index {index}")


def zmp(robot, wrench) -> np.ndarray:
    """ZMP (centre of pressure) in the sole from the ground wrench at O0 (Tlalolini eqs 11–12).

    z_ZMP = m_y / f_x (eq 12). For y the paper prints y_ZMP = m_z / f_x (eq 11); the moment at O0 of a
    force f applied at (0, y, z) has m_z = -y f_x, so the sign here is y_ZMP = -m_z / f_x — the sign that
    agrees with the multibody formula (see :func:`multibody_zmp` and the tests).

    Args:
        wrench: (..., 6) (Fx, Fy, Fz, Mx, My, Mz) [N, N m], or (..., 3) (Fx, Fz, My) for a planar robot.

    Returns:
        (..., 3) ``zmp_in_base`` [m]: (0, y, z) in R0.

    Raises:
        ValueError: if the normal force Fx is not positive (the foot is not pressed on the ground and
            the ZMP is undefined).
    """
    robot = resolve_robot(robot)
    w = _full_wrench(robot, wrench)
    fx = w[..., 0]
    _check_normal_force(robot, fx, "wrench")
    out = np.zeros(w.shape[:-1] + (3,))
    out[..., 2] = w[..., 4] / fx
    if not robot.planar:
        out[..., 1] = -w[..., 5] / fx
    return out


def multibody_zmp(robot, q, qd, qdd) -> np.ndarray:
    """ZMP as a sum over links (Cuevas et al. 2004, eqs 8–9), in R0 with x0 vertical: (..., 3) [m].

    z_ZMP = [sum m_i (a_ix + g) c_iz - sum m_i a_iz c_ix + sum H_iy] / sum m_i (a_ix + g)
    y_ZMP = [sum m_i (a_ix + g) c_iy - sum m_i a_iy c_ix - sum H_iz] / sum m_i (a_ix + g)

    with c_i, a_i the centre of mass and its acceleration of link i and H_i = J_i wd_i + w_i x J_i w_i
    the rate of its angular momentum about its centre of mass. Cuevas writes the rotational term as
    I_iy theta_dd_iy, which is this H_iy for a link turning about a principal axis; the gyroscopic part
    is kept here so that the formula is exact in 3D. Axes: Cuevas' z is vertical and x forward; here x0
    is vertical, z0 forward and y0 = -(Cuevas' y). That turns his minus sign on the I theta_dd term of
    eq 8 into a plus on H_y. For eq 9 the moment balance gives y_ZMP = (... - sum H_z) here, i.e.
    + sum I_ix theta_dd_ix in Cuevas' axes: eq 9 as printed carries the wrong sign on its rotational
    term (it copies eq 8's); the tests confirm this sign against the wrench ZMP.
    """
    robot = resolve_robot(robot)
    batch, (qf, qdf, qddf) = _prepare(robot, q, qd, qdd)
    ch = chain_arrays(robot)
    motion = link_motion(robot, qf, qdf, qddf, gravity=False)
    g = -robot.gravity_in_base[0]
    m = ch.mass[None, :]
    c, a = motion.com, motion.com_acceleration
    _, H = link_wrenches(robot, motion)  # N_j of eq 8: the rate of each link's angular momentum about its CoM
    normal = np.sum(m * (a[..., 0] + g), axis=1)
    _check_normal_force(robot, normal, "q, qd, qdd (the vertical ground force they need)")
    z = (np.sum(m * (a[..., 0] + g) * c[..., 2], axis=1) - np.sum(m * a[..., 2] * c[..., 0], axis=1)
         + np.sum(H[..., 1], axis=1)) / normal
    y = (np.sum(m * (a[..., 0] + g) * c[..., 1], axis=1) - np.sum(m * a[..., 1] * c[..., 0], axis=1)
         - np.sum(H[..., 2], axis=1)) / normal
    out = np.zeros((qf.shape[0], 3))
    out[:, 2] = z
    if not robot.planar:
        out[:, 1] = y
    return out.reshape(batch + (3,))


def signed_distance_to_polygon(points, polygon) -> np.ndarray:
    """Signed distance [m] of 2-D points (..., 2) to the edge of a convex polygon (k, 2) given
    counter-clockwise: positive inside (distance to the nearest edge), negative outside (distance to
    the polygon)."""
    p = np.asarray(points, dtype=float)
    poly = np.asarray(polygon, dtype=float)
    a = poly
    b = np.roll(poly, -1, axis=0)
    edge = b - a  # (k, 2)
    length = np.linalg.norm(edge, axis=1)
    normal_in = np.stack([-edge[:, 1], edge[:, 0]], axis=1) / length[:, None]  # left of each edge
    rel = p[..., None, :] - a  # (..., k, 2)
    side = np.einsum("...ki,ki->...k", rel, normal_in)  # signed distance to each edge line
    inside = np.all(side >= 0, axis=-1)
    # outside: distance to the nearest segment
    t = np.clip(np.einsum("...ki,ki->...k", rel, edge) / length ** 2, 0.0, 1.0)
    nearest = a + t[..., None] * edge
    seg_dist = np.linalg.norm(p[..., None, :] - nearest, axis=-1).min(axis=-1)
    return np.where(inside, side.min(axis=-1), -seg_dist)


def sole_polygon(robot) -> np.ndarray:
    """The stance sole as a counter-clockwise polygon (4, 2) in the (y, z) plane of R0 [m]."""
    corners = robot.sole_corners()[:, 1:]
    # sole_corners runs toe-right, heel-right, heel-left, toe-left; make it counter-clockwise in (y, z)
    area = 0.5 * np.sum(corners[:, 0] * np.roll(corners[:, 1], -1) - np.roll(corners[:, 0], -1) * corners[:, 1])
    return corners if area > 0 else corners[::-1].copy()


def support_margin(robot, zmp_in_base) -> np.ndarray:
    """Signed distance of the ZMP to the edge of the stance sole [m], positive inside (eqs 36–37).

    For a 3D robot the sole is the rectangle |y| <= W/2, -L <= z <= 0; for a planar robot the segment
    -L <= z <= 0.
    """
    robot = resolve_robot(robot)
    p = check_array(zmp_in_base, "zmp_in_base", 3)
    if robot.planar:
        z = p[..., 2]
        return np.minimum(-z, z + robot.foot_length)
    return signed_distance_to_polygon(p[..., 1:], sole_polygon(robot))


def friction_ratio(robot, wrench) -> np.ndarray:
    """sqrt(Fy^2 + Fz^2) / Fx of eq 32 (|Fz| / Fx for a planar robot); the stance foot does not slip
    while this is <= mu. +inf where Fx <= 0 (no normal force: no friction available)."""
    robot = resolve_robot(robot)
    w = _full_wrench(robot, wrench)
    tangential = np.hypot(w[..., 1], w[..., 2])
    fx = w[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(fx > 0, tangential / np.where(fx > 0, fx, 1.0), np.inf)
    return ratio
