"""Impulsive impact of the swing foot and leg exchange (Tlalolini et al. 2008, eqs 15–19 and 24).

The impact is inelastic with the whole sole of the swing foot landing flat; the rear (stance) foot
takes off, so the ground gives no impulse on it (the first case of §2.4). With V- = [0, 0, qd-]
(eq 17: the stance foot is at rest before the impact):

    D dV = -D_f I_Rf                                  (15)
    D_f^T V+ = 0                                       (16)
    I_Rf = (D_f^T D^-1 D_f)^-1 D_f^T V-                (18)
    V+ = V- - D^-1 D_f (D_f^T D^-1 D_f)^-1 D_f^T V-    (19)

then the legs exchange roles: q0 = E q, qd0 = E qd+ (eqs 23–24).

Here D_f is the transposed Jacobian of the swing foot's twist at the sole (origin of R_{n+1}, R0 axes;
see :func:`~reference.dynamics.floating.swing_foot_jacobian`), so the impulse is the ground's impulse
on the landing foot at its toe, with x0 vertical, read directly by eqs 33 and 35. The paper's I_Rf is
the impulse of the foot *on* the ground: ``impulse = -I_Rf``. V+ does not depend on this choice of
reference point. A planar robot uses the sagittal part of the model (base x, z, pitch; foot vx, vz, wy).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import check_array, check_configuration, resolve_robot
from .floating import mass_matrix, swing_foot_jacobian

TAKEOFF_TOLERANCE = 1e-12
"""[m/s] a rear-sole corner moving down by less than this still counts as taking off (rounding)."""

PLANAR_BASE = (0, 2, 4)
"""Base components kept for a planar robot: Vx, Vz, wy (x0 up, z0 forward, y0 lateral)."""


@dataclass(frozen=True, eq=False)
class ImpactResult:
    """Outcome of :func:`impact`; leading shape (...) of the inputs."""

    q_plus: np.ndarray
    """(..., n) configuration for the new stance leg, E q [rad]."""
    qd_plus: np.ndarray
    """(..., n) joint velocities after impact for the new stance leg, E qd+ (eq 24) [rad/s]."""
    velocity_plus: np.ndarray
    """(..., 6+n) V+ in the pre-impact coordinates: [V0+, w0+ of the rear foot (R0 axes), qd+]."""
    delta_velocity: np.ndarray
    """(..., 6+n) V+ - V-."""
    impulse: np.ndarray
    """(..., 6) ground impulse on the landing foot [N s, N m s]: force, then moment at the origin of
    R_{n+1}, R0 axes (= -I_Rf of eq 18)."""
    rear_sole_vertical_velocity: np.ndarray
    """(..., 4) vertical velocity [m/s] of the rear (old stance) sole corners just after impact."""
    takeoff_valid: np.ndarray
    """The rear foot leaves the ground: no rear-sole corner moves down (§2.4, first case)."""
    impulse_friction_ratio: np.ndarray
    """sqrt(Iy^2 + Iz^2) / Ix of the impulse force (eq 33); +inf if Ix <= 0."""
    in_friction_cone: np.ndarray
    """Ix >= 0 (eq 35) and the ratio <= mu (eq 33), with rounding tolerance."""
    kinetic_energy_minus: np.ndarray
    """[J] before impact."""
    kinetic_energy_plus: np.ndarray
    """[J] after impact."""


def impact(robot, q, qd_minus, friction_coefficient: float | None = None) -> ImpactResult:
    """Flat-foot impact of the swing foot with take-off of the rear foot, then leg exchange.

    Args:
        robot: a :class:`reference.robots.Robot`.
        q: (..., n) configuration at impact [rad]; a double-support configuration (swing sole flat on
            the ground) for the result to be physical — the map itself holds for any q.
        qd_minus: (..., n) joint velocities just before impact [rad/s].
        friction_coefficient: mu for eq 33; default the robot's.

    Returns:
        :class:`ImpactResult`.
    """
    robot = resolve_robot(robot)
    q = check_configuration(robot, q, "q")
    qd_minus = check_array(qd_minus, "qd_minus", robot.n_joints)
    try:
        mu = robot.friction_coefficient if friction_coefficient is None else float(friction_coefficient)
    except (TypeError, ValueError):
        mu = np.nan
    if not np.isfinite(mu) or mu < 0:
        raise ValueError(f"friction_coefficient must be a finite number >= 0, got {friction_coefficient!r}")
    try:
        shape = np.broadcast_shapes(q.shape, qd_minus.shape)
    except ValueError as exc:
        raise ValueError(f"q and qd_minus shapes do not broadcast: {q.shape}, {qd_minus.shape}") from exc
    q = np.broadcast_to(q, shape)
    qd_minus = np.broadcast_to(qd_minus, shape)

    V_minus, V_plus, dV, impulse, vertical, D = impact_velocities(robot, q, qd_minus)
    takeoff = np.all(vertical >= -TAKEOFF_TOLERANCE, axis=-1)

    force = impulse[..., :3]
    tangential = np.hypot(force[..., 1], force[..., 2])
    scale = TAKEOFF_TOLERANCE * (1.0 + np.abs(force).max(axis=-1))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(force[..., 0] > 0, tangential / np.where(force[..., 0] > 0, force[..., 0], 1.0), np.inf)
    in_cone = (force[..., 0] >= -scale) & (tangential <= mu * force[..., 0] + scale)

    E = np.asarray(robot.leg_exchange)
    ke_minus = 0.5 * np.einsum("...i,...ij,...j->...", V_minus, D, V_minus)
    ke_plus = 0.5 * np.einsum("...i,...ij,...j->...", V_plus, D, V_plus)
    return ImpactResult(q_plus=q @ E.T, qd_plus=V_plus[..., 6:] @ E.T, velocity_plus=V_plus, delta_velocity=dV,
                        impulse=impulse, rear_sole_vertical_velocity=vertical, takeoff_valid=takeoff,
                        impulse_friction_ratio=ratio, in_friction_cone=in_cone,
                        kinetic_energy_minus=ke_minus, kinetic_energy_plus=ke_plus)


def impact_velocities(robot, q, qd_minus):
    """The impact map itself (eqs 15-19) for checked q and qd_minus (..., n) whose shapes broadcast (D is
    computed once per configuration), real or complex (the complex-step derivatives of
    :mod:`reference.optimal.derivatives` run it): returns V-, V+, V+ - V- (..., 6+n), the ground impulse
    on the landing foot (..., 6), the rear-sole corners' vertical velocity after impact (..., 4) and the
    inertia matrix D (..., 6+n, 6+n) of q."""
    shape, n = np.broadcast_shapes(q.shape, qd_minus.shape), robot.n_joints
    dtype = np.result_type(q, qd_minus)
    D = mass_matrix(robot, q)
    J = swing_foot_jacobian(robot, q, frame="sole")
    V_minus = np.concatenate([np.zeros(shape[:-1] + (6,), dtype), np.broadcast_to(qd_minus, shape)],
                             axis=-1)  # eq 17

    if robot.planar:
        keep = np.r_[list(PLANAR_BASE), 6 + np.arange(n)]
        rows = list(PLANAR_BASE)
        Dk, Jk, Vk = D[..., keep[:, None], keep], J[..., rows, :][..., keep], V_minus[..., keep]
    else:
        keep, rows = np.arange(6 + n), list(range(6))
        Dk, Jk, Vk = D, J, V_minus

    Df = np.swapaxes(Jk, -1, -2)  # D_f = J^T
    Dinv_Df = np.linalg.solve(Dk, Df)
    A = Jk @ Dinv_Df  # D_f^T D^-1 D_f
    I_Rf = np.linalg.solve(A, (Jk @ Vk[..., None]))[..., 0]  # eq 18
    dV_k = -(Dinv_Df @ I_Rf[..., None])[..., 0]  # eqs 15, 19

    dV = np.zeros(shape[:-1] + (6 + n,), dtype)
    dV[..., keep] = dV_k
    V_plus = V_minus + dV
    impulse = np.zeros(shape[:-1] + (6,), dtype)
    impulse[..., rows] = -I_Rf

    # the rear foot (link 0, the old stance foot) after impact: velocity of its sole corners
    corners = np.asarray(robot.sole_corners())  # in R0, the rear foot's own frame
    v0, w0 = V_plus[..., :3], V_plus[..., 3:6]
    corner_velocity = v0[..., None, :] + np.cross(w0[..., None, :], corners)
    return V_minus, V_plus, dV, impulse, corner_velocity[..., 0], D
