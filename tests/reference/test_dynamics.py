"""Newton–Euler, floating model, ZMP and impact checked against laws and formulas computed independently."""
import numpy as np
import pytest
from scipy.linalg import expm

from reference.dynamics import (
    friction_ratio,
    impact,
    inverse_dynamics,
    link_motion,
    mass_matrix,
    multibody_zmp,
    support_margin,
    swing_foot_jacobian,
    zmp,
)
from reference.dynamics.newton_euler import PLANAR_WRENCH, _inverse_dynamics_flat
from reference.kinematics import center_of_mass, forward_kinematics, swing_foot_pose
from reference.robots import get_robot
from tests.conftest import random_configurations

# 6th-order central stencils (step h): f'(0) and f''(0)
D1 = np.array([-1 / 60, 3 / 20, -3 / 4, 0.0, 3 / 4, -3 / 20, 1 / 60])
D2 = np.array([1 / 90, -3 / 20, 3 / 2, -49 / 18, 3 / 2, -3 / 20, 1 / 90])
OFFSETS = np.arange(-3, 4)


def random_state(robot, count, seed, speed=2.0, accel=5.0, margin=0.0):
    rng = np.random.default_rng(seed)
    q = random_configurations(robot, count, seed=seed, margin=margin)
    return q, rng.uniform(-speed, speed, q.shape), rng.uniform(-accel, accel, q.shape)


def trajectory(q, qd, qdd, h):
    """q(t) = q + qd t + qdd t^2 / 2 at the stencil times, shape (7, ..., n)."""
    t = (OFFSETS * h).reshape((-1,) + (1,) * q.ndim)
    return q + qd * t + 0.5 * qdd * t ** 2


def angular_momentum_about_origin(robot, q_of_t, h):
    """L_O at the stencil centre from finite differences of forward kinematics alone."""
    masses = np.array([link.mass for link in robot.links])
    inertias = np.stack([link.inertia for link in robot.links])
    frames = forward_kinematics(robot, q_of_t)  # (7, B, N, 4, 4)
    R = frames[..., :3, :3]
    coms = np.einsum("s...jab,jb->s...ja", R, np.stack([l.com for l in robot.links])) + frames[..., :3, 3]
    v = np.tensordot(D1, coms, axes=(0, 0)) / h
    Rdot = np.tensordot(D1, R, axes=(0, 0)) / h
    W = Rdot @ np.swapaxes(R[3], -1, -2)  # skew(omega)
    omega = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)
    I0 = R[3] @ inertias @ np.swapaxes(R[3], -1, -2)
    L = np.einsum("j,...ja->...a", masses, np.cross(coms[3], v))
    L = L + np.einsum("...jab,...jb->...ja", I0, omega).sum(axis=-2)
    return L


# ---------------------------------------------------------------- Newton–Euler against Newton and Euler
def test_ground_force_is_total_mass_times_com_acceleration_minus_gravity(robot):
    q, qd, qdd = random_state(robot, 30, seed=1)
    h = 1e-3
    com = center_of_mass(robot, trajectory(q, qd, qdd, h))  # (7, B, 3)
    a_com = np.tensordot(D2, com, axes=(0, 0)) / h ** 2
    expected = robot.total_mass * (a_com - robot.gravity_in_base)
    _, wrench = _inverse_dynamics_flat(robot, q, qd, qdd)
    assert np.abs(wrench[:, :3] - expected).max() <= 1e-6


def test_ground_moment_is_rate_of_angular_momentum_plus_gravity_moment(robot):
    q, qd, qdd = random_state(robot, 30, seed=2)
    h, h_in = 2e-3, 1e-4
    outer = trajectory(q, qd, qdd, h)  # states at the outer stencil times
    L = []
    for k, t in enumerate(OFFSETS * h):
        qk = outer[k]
        qdk = qd + qdd * t
        L.append(angular_momentum_about_origin(robot, trajectory(qk, qdk, qdd, h_in), h_in))
    L_dot = np.tensordot(D1, np.stack(L), axes=(0, 0)) / h
    com = center_of_mass(robot, q)
    expected = L_dot - robot.total_mass * np.cross(com, robot.gravity_in_base)
    _, wrench = _inverse_dynamics_flat(robot, q, qd, qdd)
    assert np.abs(wrench[:, 3:] - expected).max() <= 1e-6


def test_planar_wrench_is_the_sagittal_part(robot):
    q, qd, qdd = random_state(robot, 5, seed=3)
    tau, wrench = inverse_dynamics(robot, q, qd, qdd)
    tau_full, wrench_full = _inverse_dynamics_flat(robot, q, qd, qdd)
    assert np.array_equal(tau, tau_full)
    if robot.planar:
        assert wrench.shape == (5, 3)
        assert np.array_equal(wrench, wrench_full[:, list(PLANAR_WRENCH)])
        # planar motion: the out-of-plane components the reduction drops are those of the lateral offsets
    else:
        assert wrench.shape == (5, 6)


def test_inverse_dynamics_is_batched_over_any_leading_shape(robot):
    q, qd, qdd = random_state(robot, 12, seed=4)
    tau, wrench = inverse_dynamics(robot, q.reshape(3, 4, -1), qd.reshape(3, 4, -1), qdd.reshape(3, 4, -1))
    tau1, wrench1 = inverse_dynamics(robot, q[5], qd[5], qdd[5])
    assert tau.shape == (3, 4, robot.n_joints) and tau1.shape == (robot.n_joints,)
    assert np.allclose(tau[1, 1], tau1, rtol=0, atol=1e-12) and np.allclose(wrench[1, 1], wrench1, rtol=0, atol=1e-12)
    # a single q broadcasts against a time grid of velocities
    tau_b, _ = inverse_dynamics(robot, q[0], qd, qdd)
    assert tau_b.shape == (12, robot.n_joints)


def test_static_torques_balance_gravity_by_virtual_work(robot):
    """Static torques are the gradient of potential energy: tau = dV/dq (a closed form vs the recursion)."""
    q = random_configurations(robot, 5, seed=5)
    tau, _ = inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q))
    g = -robot.gravity_in_base[0]
    h = 1e-6
    for i in range(robot.n_joints):
        dq = np.zeros(robot.n_joints)
        dq[i] = h
        dV = (robot.total_mass * g * (center_of_mass(robot, q + dq)[:, 0] - center_of_mass(robot, q - dq)[:, 0])
              / (2 * h))
        assert np.abs(tau[:, i] - dV).max() < 1e-7


# ---------------------------------------------------------------- floating model
def test_mass_matrix_is_symmetric_positive_definite(robot):
    q = random_configurations(robot, 20, seed=6)
    D = mass_matrix(robot, q)
    assert D.shape == (20, robot.n_joints + 6, robot.n_joints + 6)
    scale = np.abs(D).max()
    assert np.abs(D - np.swapaxes(D, -1, -2)).max() <= 1e-12 * scale
    assert np.linalg.eigvalsh(D).min() > 0
    # the base block is the rigid-body inertia of the whole robot about O0: mass on the diagonal
    assert np.allclose(D[:, :3, :3], robot.total_mass * np.eye(3), rtol=0, atol=1e-12 * scale)


def test_kinetic_energy_of_a_moving_base_matches_link_velocities(robot):
    """1/2 V^T D V equals the sum of the links' kinetic energies, from finite differences of the motion."""
    rng = np.random.default_rng(7)
    q = random_configurations(robot, 10, seed=7)
    V = rng.uniform(-1, 1, (10, robot.n_joints + 6))
    D = mass_matrix(robot, q)
    ke = 0.5 * np.einsum("bi,bij,bj->b", V, D, V)
    h = 1e-4
    masses = np.array([link.mass for link in robot.links])
    inertias = np.stack([link.inertia for link in robot.links])
    for b in range(10):
        poses = []
        for t in OFFSETS * h:
            W = np.zeros((4, 4))
            w0 = V[b, 3:6]
            W[:3, :3] = [[0, -w0[2], w0[1]], [w0[2], 0, -w0[0]], [-w0[1], w0[0], 0]]
            W[:3, 3] = V[b, :3]
            base = expm(W * t)  # the base moves with constant twist (V0 at O0, w0)
            poses.append(base @ forward_kinematics(robot, q[b] + V[b, 6:] * t))
        poses = np.stack(poses)
        R = poses[..., :3, :3]
        coms = np.einsum("sjab,jb->sja", R, np.stack([l.com for l in robot.links])) + poses[..., :3, 3]
        v = np.tensordot(D1, coms, axes=(0, 0)) / h
        Wl = np.tensordot(D1, R, axes=(0, 0)) / h @ np.swapaxes(R[3], -1, -2)
        omega = np.stack([Wl[..., 2, 1], Wl[..., 0, 2], Wl[..., 1, 0]], axis=-1)
        I0 = R[3] @ inertias @ np.swapaxes(R[3], -1, -2)
        expected = 0.5 * np.sum(masses * np.sum(v ** 2, -1)) + 0.5 * np.einsum("ja,jab,jb->", omega, I0, omega)
        assert ke[b] == pytest.approx(expected, rel=1e-8, abs=1e-12)


@pytest.mark.parametrize("frame", ["sole", "link"])
def test_swing_foot_jacobian_matches_finite_differences(robot, frame):
    q = random_configurations(robot, 5, seed=8)
    J = swing_foot_jacobian(robot, q, frame=frame)
    h = 1e-5
    n = robot.n_joints
    for b in range(5):
        for i in range(n):
            dq = np.zeros(n)
            dq[i] = h
            if frame == "sole":
                Tp, Tm = swing_foot_pose(robot, q[b] + dq), swing_foot_pose(robot, q[b] - dq)
                T = swing_foot_pose(robot, q[b])
            else:
                Tp, Tm = forward_kinematics(robot, q[b] + dq)[-1], forward_kinematics(robot, q[b] - dq)[-1]
                T = forward_kinematics(robot, q[b])[-1]
            v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            Wm = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T[:3, :3].T
            w = np.array([Wm[2, 1], Wm[0, 2], Wm[1, 0]])
            if frame == "link":
                v, w = T[:3, :3].T @ v, T[:3, :3].T @ w
            assert np.abs(J[b, :3, 6 + i] - v).max() < 1e-8
            assert np.abs(J[b, 3:, 6 + i] - w).max() < 1e-8
        # base columns: a rigid motion of the whole robot (eq 20): v = V0 + w0 x P, w = w0
        T = swing_foot_pose(robot, q[b]) if frame == "sole" else forward_kinematics(robot, q[b])[-1]
        rng = np.random.default_rng(b)
        V0, w0 = rng.normal(size=3), rng.normal(size=3)
        v, w = V0 + np.cross(w0, T[:3, 3]), w0
        if frame == "link":
            v, w = T[:3, :3].T @ v, T[:3, :3].T @ w
        twist = J[b, :, :6] @ np.concatenate([V0, w0])
        assert np.allclose(twist, np.concatenate([v, w]), atol=1e-12)


# ---------------------------------------------------------------- impact
def _double_support(robot, seed):
    from reference.kinematics import flat_foot_pose, solve_swing_leg
    from tests.reference.test_robots import crouched

    rng = np.random.default_rng(seed)
    q = crouched(robot)
    half = robot.n_joints // 2
    q[:half] += rng.uniform(-0.03, 0.03, half)
    F = swing_foot_pose(robot, q)
    step = 0.3 * robot.foot_length  # a half step: the swing foot ahead of the stance foot
    for forward in np.linspace(0.0, step, 4):  # continuation from feet side by side
        q = solve_swing_leg(robot, q, flat_foot_pose(F[1, 3], forward))
    return q


def _momenta(robot, q, V):
    """Linear momentum and angular momentum about the swing sole origin, from link velocities."""
    motion = link_motion(robot, q[None], V[None, 6:], np.zeros((1, robot.n_joints)), base_velocity=V[None, :6],
                         gravity=False)
    masses = np.array([link.mass for link in robot.links])
    inertias = np.stack([link.inertia for link in robot.links])
    p = np.einsum("j,ja->a", masses, motion.com_velocity[0])
    point = swing_foot_pose(robot, q)[:3, 3]
    I0 = motion.R[0] @ inertias @ np.swapaxes(motion.R[0], -1, -2)
    L = np.einsum("j,ja->a", masses, np.cross(motion.com[0] - point, motion.com_velocity[0]))
    L = L + np.einsum("jab,jb->a", I0, motion.omega[0])
    return p, L


def test_impact_stops_the_swing_foot_and_obeys_the_impulse_equations(robot):
    n = robot.n_joints
    rng = np.random.default_rng(9)
    for seed in range(5):
        q = _double_support(robot, seed)
        qd = rng.uniform(-2, 2, n)
        res = impact(robot, q, qd)
        J = swing_foot_jacobian(robot, q)
        D = mass_matrix(robot, q)
        V_minus = np.concatenate([np.zeros(6), qd])
        p0, L0 = _momenta(robot, q, V_minus)
        p1, L1 = _momenta(robot, q, res.velocity_plus)
        dp, dL = p1 - p0, L1 - L0
        if robot.planar:
            # the sagittal model: base (x, z, pitch) and foot (vx, vz, wy); the plane's constraint takes the rest
            keep = np.r_[[0, 2, 4], 6 + np.arange(n)]
            J, D = J[[0, 2, 4]][:, keep], D[np.ix_(keep, keep)]
            dV, impulse = res.delta_velocity[keep], res.impulse[[0, 2, 4]]
            V_plus = res.velocity_plus[keep]
            dp, dL, p_impulse, L_impulse = dp[[0, 2]], dL[[1]], impulse[:2], impulse[2:]
        else:
            dV, impulse, V_plus = res.delta_velocity, res.impulse, res.velocity_plus
            p_impulse, L_impulse = impulse[:3], impulse[3:]
        assert np.abs(J @ V_plus).max() <= 1e-9  # eq 16: the swing foot is at rest after impact
        # eq 15 with the ground's impulse on the robot: D dV = D_f (-I_Rf) = J^T impulse
        assert np.abs(D @ dV - J.T @ impulse).max() <= 1e-9 * max(1.0, np.abs(D).max())
        assert res.kinetic_energy_plus <= res.kinetic_energy_minus + 1e-12
        # momentum (from link velocities, not from D): the impulse changes the linear momentum and the
        # angular momentum about the contact point
        assert np.abs(dp - p_impulse).max() <= 1e-9 * max(1.0, np.abs(p0).max())
        assert np.abs(dL - L_impulse).max() <= 1e-9 * max(1.0, np.abs(L0).max())
        # leg exchange (eq 24)
        assert np.array_equal(res.qd_plus, robot.leg_exchange @ res.velocity_plus[6:])
        assert np.array_equal(res.q_plus, robot.leg_exchange @ q)


def test_impact_without_swing_foot_velocity_changes_nothing(robot):
    q = _double_support(robot, 3)
    J = swing_foot_jacobian(robot, q)[:, 6:]
    if robot.planar:
        J = J[[0, 2, 4]]
    null = np.linalg.svd(J)[2][J.shape[0]:]  # joint motions that leave the swing foot still
    qd = null.T @ np.random.default_rng(10).normal(size=null.shape[0])
    assert np.abs(J @ qd).max() < 1e-12
    res = impact(robot, q, qd)
    assert np.abs(res.delta_velocity).max() <= 1e-9
    assert np.abs(res.impulse).max() <= 1e-9
    assert bool(res.takeoff_valid) and bool(res.in_friction_cone)


def test_landing_foot_moving_down_gets_an_upward_impulse(robot):
    """The impulse opposes the foot's pre-impact twist (-v^T A^-1 v < 0 for the apparent inertia A^-1);
    a foot moving straight down is pushed up (eq 35: the diagonal of A^-1 is positive)."""
    q = _double_support(robot, 4)
    J = swing_foot_jacobian(robot, q)[:, 6:]
    rows = [0, 2, 4] if robot.planar else list(range(6))
    for forward in (0.0, 0.1):
        target = np.zeros(6)
        target[0], target[2] = -0.2, forward  # foot velocity: down 0.2 m/s, forward [m/s]
        qd = np.linalg.lstsq(J[rows], target[rows], rcond=None)[0]
        assert np.abs(J[rows] @ qd - target[rows]).max() < 1e-12
        res = impact(robot, q, qd)
        assert target @ res.impulse < 0
        if forward == 0.0:
            assert res.impulse[0] > 0
        assert res.kinetic_energy_plus < res.kinetic_energy_minus
        assert res.rear_sole_vertical_velocity.shape == (4,)
        # the flags are the stated inequalities on the reported numbers
        assert bool(res.takeoff_valid) == bool(np.all(res.rear_sole_vertical_velocity >= -1e-12))
        if res.impulse[0] > 0:
            ratio = np.hypot(res.impulse[1], res.impulse[2]) / res.impulse[0]
            assert res.impulse_friction_ratio == pytest.approx(ratio)
            assert bool(res.in_friction_cone) == bool(ratio <= robot.friction_coefficient + 1e-9)


def test_impact_is_batched(robot):
    q = np.stack([_double_support(robot, s) for s in range(3)])
    qd = np.random.default_rng(11).uniform(-1, 1, q.shape)
    res = impact(robot, q, qd)
    one = impact(robot, q[1], qd[1])
    assert res.qd_plus.shape == q.shape and res.takeoff_valid.shape == (3,)
    assert np.allclose(res.qd_plus[1], one.qd_plus, atol=1e-12)


# ---------------------------------------------------------------- ZMP
def _pressed_states(robot, count, seed):
    q, qd, qdd = random_state(robot, 4 * count, seed, speed=1.0, accel=2.0)
    _, wrench = _inverse_dynamics_flat(robot, q, qd, qdd)
    ok = wrench[:, 0] > 0.3 * robot.total_mass * 9.81
    assert ok.sum() >= count
    return q[ok][:count], qd[ok][:count], qdd[ok][:count]


def test_wrench_zmp_equals_multibody_zmp(robot):
    for dynamic in (False, True):
        q, qd, qdd = _pressed_states(robot, 50, seed=12)
        if not dynamic:
            qd, qdd = np.zeros_like(qd), np.zeros_like(qdd)
        _, wrench = inverse_dynamics(robot, q, qd, qdd)
        assert np.abs(zmp(robot, wrench) - multibody_zmp(robot, q, qd, qdd)).max() <= 1e-9


def test_wrench_zmp_equals_the_multibody_formula_from_finite_differences(robot):
    """Cuevas eqs 8-9 evaluated with CoM accelerations and angular-momentum rates taken from finite
    differences of forward kinematics alone (independent of the Newton-Euler recursion)."""
    q, qd, qdd = _pressed_states(robot, 10, seed=15)
    h = 1e-3
    masses = np.array([link.mass for link in robot.links])
    inertias = np.stack([link.inertia for link in robot.links])
    frames = forward_kinematics(robot, trajectory(q, qd, qdd, h))  # (7, B, N, 4, 4)
    R = frames[..., :3, :3]
    coms = np.einsum("s...jab,jb->s...ja", R, np.stack([l.com for l in robot.links])) + frames[..., :3, 3]
    acc = np.tensordot(D2, coms, axes=(0, 0)) / h ** 2
    # H_i = d/dt (I_i w_i) about each CoM, from a nested stencil on the rotation matrices
    def spin_momentum(k):
        Rk = forward_kinematics(robot, trajectory(trajectory(q, qd, qdd, h)[k], qd + qdd * OFFSETS[k] * h, qdd,
                                                  1e-4))[..., :3, :3]
        W = np.tensordot(D1, Rk, axes=(0, 0)) / 1e-4 @ np.swapaxes(Rk[3], -1, -2)
        omega = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)
        I0 = Rk[3] @ inertias @ np.swapaxes(Rk[3], -1, -2)
        return np.einsum("...jab,...jb->...ja", I0, omega)
    H = np.tensordot(D1, np.stack([spin_momentum(k) for k in range(7)]), axes=(0, 0)) / h
    c, g = coms[3], 9.81
    normal = np.sum(masses * (acc[..., 0] + g), axis=-1)
    z = (np.sum(masses * ((acc[..., 0] + g) * c[..., 2] - acc[..., 2] * c[..., 0]), -1) + H[..., 1].sum(-1)) / normal
    y = (np.sum(masses * ((acc[..., 0] + g) * c[..., 1] - acc[..., 1] * c[..., 0]), -1) - H[..., 2].sum(-1)) / normal
    _, wrench = inverse_dynamics(robot, q, qd, qdd)
    p = zmp(robot, wrench)
    assert np.abs(p[:, 2] - z).max() <= 1e-6
    if not robot.planar:
        assert np.abs(p[:, 1] - y).max() <= 1e-6


def test_standing_still_zmp_is_the_com_projection(robot):
    q = random_configurations(robot, 20, seed=13)
    _, wrench = inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q))
    p = zmp(robot, wrench)
    com = center_of_mass(robot, q)
    assert np.abs(p[:, 0]).max() == 0.0
    assert np.abs(p[:, 2] - com[:, 2]).max() <= 1e-12
    if not robot.planar:
        assert np.abs(p[:, 1] - com[:, 1]).max() <= 1e-12
    assert np.abs(friction_ratio(robot, wrench)).max() <= 1e-12  # no horizontal force at rest


def test_support_margin(robot):
    L, W = robot.foot_length, robot.foot_width
    centre = np.array([0.0, 0.0, -L / 2])
    expected_centre = L / 2 if robot.planar else min(W / 2, L / 2)
    assert support_margin(robot, centre) == pytest.approx(expected_centre)
    behind = np.array([0.0, 0.0, -L - 0.01])
    assert support_margin(robot, behind) == pytest.approx(-0.01)
    if not robot.planar:
        corner_out = np.array([0.0, W / 2 + 0.03, 0.04])
        assert support_margin(robot, corner_out) == pytest.approx(-0.05)
        assert support_margin(robot, np.array([0.0, W / 2 - 0.001, -L / 2])) == pytest.approx(0.001)


def test_friction_ratio_without_normal_force_is_infinite(robot):
    w = np.zeros(3 if robot.planar else 6)
    w[1] = 1.0
    assert friction_ratio(robot, w) == np.inf
    w[0] = 2.0
    assert friction_ratio(robot, w) == pytest.approx(0.5 if not robot.planar else 0.5)


# ---------------------------------------------------------------- errors
def test_bad_inputs_raise_value_errors_naming_the_argument(robot):
    n = robot.n_joints
    z = np.zeros(n)
    with pytest.raises(ValueError, match="qd must have shape"):
        inverse_dynamics(robot, z, np.zeros(n + 1), z)
    bad = z.copy()
    bad[1] = np.inf
    with pytest.raises(ValueError, match=r"qdd\[1\] = inf"):
        inverse_dynamics(robot, z, z, bad)
    bad[1] = np.nan
    with pytest.raises(ValueError, match=r"q\[1\] = nan"):
        inverse_dynamics(robot, bad, z, z)
    with pytest.raises(ValueError, match="do not broadcast"):
        inverse_dynamics(robot, np.zeros((3, n)), np.zeros((2, n)), z)
    with pytest.raises(ValueError, match="qd_minus"):
        impact(robot, z, bad)
    with pytest.raises(ValueError, match="wrench"):
        zmp(robot, np.zeros(5))
    with pytest.raises(ValueError, match="Fx must be positive"):
        zmp(robot, np.zeros(3 if robot.planar else 6))
    tiny = np.zeros(3 if robot.planar else 6)
    tiny[0] = 1e-13
    with pytest.raises(ValueError, match="Fx must be positive"):
        zmp(robot, tiny)
    pull = np.random.default_rng(16).normal(size=(20, n)) * 1e3
    q_bent = random_configurations(robot, 20, seed=16)
    lifting = inverse_dynamics(robot, q_bent, np.zeros((20, n)), pull)[1][:, 0] < 0
    assert np.any(lifting)
    k = int(np.argmax(lifting))
    with pytest.raises(ValueError, match="vertical ground force"):
        multibody_zmp(robot, q_bent[k], z, pull[k])  # accelerations that pull the foot off the ground
    with pytest.raises(ValueError, match="do not broadcast"):
        impact(robot, np.zeros((3, n)), np.zeros((2, n)))
    with pytest.raises(ValueError, match="friction_coefficient"):
        impact(robot, z, z, friction_coefficient="abc")
    with pytest.raises(ValueError, match="friction_coefficient"):
        impact(robot, z, z, friction_coefficient=-1.0)
    with pytest.raises(ValueError, match="frame"):
        swing_foot_jacobian(robot, z, frame="world")


def test_robot_given_by_name_or_unknown():
    q = np.zeros(12)
    tau_name, _ = inverse_dynamics("spejbl", q, q, q)
    tau_obj, _ = inverse_dynamics(get_robot("spejbl"), q, q, q)
    assert np.array_equal(tau_name, tau_obj)
    with pytest.raises(ValueError, match="'asimo'"):
        inverse_dynamics("asimo", q, q, q)
    with pytest.raises(ValueError, match="robot must be"):
        impact(42, q, q)
