"""Task-space gaits (reference.task_space): the inverse kinematics against forward kinematics, exact joint
rates against finite differences, cyclicity, the double-support force split against the floating-base
Jacobian, and a turning stance foot's dynamics against momentum rates differentiated numerically."""
import numpy as np
import pytest

from reference.chain import chain_arrays
from reference.dynamics.floating import swing_foot_jacobian
from reference.kinematics import forward_kinematics
from reference.lipm import plan
from reference.pose_tasks import hip_centre_pose
from reference.task_space.frames import R0_FROM_G, task_frames

ROBOTS = ("planar7", "spejbl", "dany_walker")


@pytest.fixture(scope="module", params=ROBOTS)
def gait(request):
    return plan(request.param)


def _in_G(robot, points_R0):
    geo = task_frames(robot)
    return (points_R0 - geo.G_origin_in_R0) @ R0_FROM_G


def test_inverse_kinematics_puts_hip_and_swing_ankle_on_their_targets(gait):
    robot = gait.robot
    t_step = np.linspace(0.0, gait.half_period, 157)
    q, _, _ = gait.half_step(t_step)
    frames = forward_kinematics(robot, q)
    centre, R_torso = hip_centre_pose(robot, frames)
    targets = gait.targets(t_step)
    hip_err = np.abs(_in_G(robot, centre) - targets.hip[0])
    ankle_err = np.abs(_in_G(robot, frames[:, -1, :3, 3]) - targets.ankle[0])
    if robot.planar:  # the planar robot's lateral positions are fixed by its build
        hip_err, ankle_err = hip_err[:, [0, 2]], ankle_err[:, [0, 2]]
    assert hip_err.max() < 1e-8 and ankle_err.max() < 1e-8
    # the torso stays upright: its link orientation is the standing pose's
    R0 = forward_kinematics(robot, np.zeros(robot.n_joints))[robot.torso_link, :3, :3]
    assert np.abs(R_torso - R0).max() < 1e-8
    # the swing sole is flat (pattern 1)
    tip = frames[:, -1] @ robot.swing_foot_frame
    assert np.abs(tip[:, 0, 0] + 1.0).max() < 1e-8  # its x axis points down


def test_joint_rates_and_accelerations_are_the_derivatives_of_the_positions(gait):
    t_step = np.linspace(0.013, gait.half_period - 0.013, 61)
    h = 1e-5
    q_p, qd_p, _ = gait.half_step(t_step + h)
    q_m, qd_m, _ = gait.half_step(t_step - h)
    _, qd, qdd = gait.half_step(t_step)
    scale = max(np.abs(qd).max(), 1.0)
    assert np.abs((q_p - q_m) / (2 * h) - qd).max() < 1e-6 * scale
    assert np.abs((qd_p - qd_m) / (2 * h) - qdd).max() < 1e-4 * max(np.abs(qdd).max(), 1.0)
    # the knots themselves: rates from J^-1 xd, not from the interpolant (compare with IK at t_step +- h)
    knots = gait._knots[[5, 100, 300]]
    qk = gait._table[0][[5, 100, 300]]
    from reference.task_space import solve_inverse_kinematics
    qp, _, _ = solve_inverse_kinematics(gait.robot, gait.targets(knots + 1e-6), qk, tol=1e-13)
    qm, _, _ = solve_inverse_kinematics(gait.robot, gait.targets(knots - 1e-6), qk, tol=1e-13)
    assert np.abs((qp - qm) / 2e-6 - gait._table[1][[5, 100, 300]]).max() < 1e-5 * scale


def test_the_gait_is_cyclic_and_c2_across_the_leg_exchange(gait):
    E = np.asarray(gait.robot.leg_exchange)
    q0, qd0, qdd0 = (a[0] for a in gait._table)
    qT, qdT, qddT = (a[-1] for a in gait._table)
    assert np.abs(qT - E @ q0).max() < 1e-9
    assert np.abs(qdT - E @ qd0).max() < 1e-8
    assert np.abs(qddT - E @ qdd0).max() < 1e-6 * max(np.abs(qdd0).max(), 1.0)


def test_split_counts_half_steps_and_to_physical_exchanges_the_legs(gait):
    """split: t = k T + t_step with 0 <= t_step < T, a time within 1 ns below a switch belonging to the next
    half step; to_physical: E on the odd (left-stance) half steps only."""
    T, E = gait.half_period, np.asarray(gait.robot.leg_exchange)
    t = np.array([0.0, 0.3 * T, T - 1e-10, T, 2.5 * T, 7 * T - 2e-10, -0.25 * T])
    k, t_step = gait.split(t)
    assert k.tolist() == [0, 0, 1, 1, 2, 7, -1] and k.dtype == np.int64
    assert np.all((t_step >= 0.0) & (t_step < T))
    assert np.allclose(k * T + t_step, t, rtol=0.0, atol=1e-9)
    q = gait.half_step(t_step)[0]
    (physical,) = gait.to_physical(k % 2, q)
    assert np.array_equal(physical[k % 2 == 0], q[k % 2 == 0])
    assert np.array_equal(physical[k % 2 == 1], q[k % 2 == 1] @ E.T)
    assert np.array_equal(gait.sample(t)[0], physical)


def test_double_support_split_sums_to_the_total_and_matches_the_jacobian(gait):
    """Torques with the rear foot's planned reaction f_r at p_r equal the single-contact torques minus
    J_r^T [f_r; (p_r - tip) x f_r] (the swing foot's Jacobian, reference.dynamics.floating): the split is
    a consistent two-contact solution. The shares follow the linear ramp of Remark 1-10 where the
    CoPs allow and move between 1 and 0 across the double support."""
    robot = gait.robot
    t_step = np.linspace(0.0, gait.double_support_duration, 40, endpoint=False)
    q, qd, qdd = gait.half_step(t_step)
    from reference.dynamics import inverse_dynamics

    tau_single, wrench_single = inverse_dynamics(robot, q, qd, qdd)
    torques, wrench = gait.half_step_dynamics(t_step)
    f_rear, point = gait.rear_foot_reaction(t_step)
    J = swing_foot_jacobian(robot, q, frame="sole")[:, :, 6:]  # (K, 6, n): [v_tip; w] by qd
    tip = (forward_kinematics(robot, q)[:, -1] @ robot.swing_foot_frame)[:, :3, 3]
    w_tip = np.concatenate([f_rear, np.cross(point - tip, f_rear)], axis=1)
    expected = tau_single - np.einsum("kan,ka->kn", J, w_tip)
    assert np.abs(torques - expected).max() < 1e-9 * max(np.abs(tau_single).max(), 1.0)
    # the forces sum to the total
    total = wrench_single if wrench_single.shape[-1] == 6 else None
    if total is not None:
        assert np.abs(wrench[:, :3] + f_rear - total[:, :3]).max() < 1e-9 * np.abs(total[:, 0]).max()
    share = gait.rear_foot_share(t_step)
    assert share[0] == pytest.approx(1.0, abs=1e-9) and share[-1] < 0.2
    assert np.all(np.diff(share) <= 1e-12)
    # the rear force is that share of the total, on the ground (x0 = 0 for flat feet)
    weight = wrench[:, 0] + f_rear[:, 0]
    assert np.allclose(f_rear[:, 0], share * weight, atol=1e-9 * weight.max())
    assert np.abs(point[:, 0]).max() < 1e-12
    assert gait.rear_foot_share(np.array([gait.double_support_duration + 0.01]))[0] == 0.0


def _world_momentum(gait, t):
    """Total linear momentum P (3,) and angular momentum L about the world origin (3,) at time t from the
    world link poses (root_pose @ forward kinematics) and their finite-difference velocities."""
    robot = gait.robot
    ch = chain_arrays(robot)
    h = 1e-5

    def world(tt):
        q = gait.sample(np.array([tt]))[0][0]
        T = gait.root_pose(np.array([tt]))[0] @ np.linalg.inv(_root_in_R0(robot))
        return T @ forward_kinematics(robot, q) if gait.stance_leg(np.array(tt)) == 0 else None

    F0, Fp, Fm = world(t), world(t + h), world(t - h)
    P = np.zeros(3)
    L = np.zeros(3)
    for j in range(robot.n_links):
        c = lambda F: F[j, :3, :3] @ ch.com[j] + F[j, :3, 3]  # noqa: E731
        v = (c(Fp) - c(Fm)) / (2 * h)
        dR = (Fp[j, :3, :3] - Fm[j, :3, :3]) / (2 * h)
        W = dR @ F0[j, :3, :3].T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        R = F0[j, :3, :3]
        P += ch.mass[j] * v
        L += ch.mass[j] * np.cross(c(F0), v) + R @ ch.inertia[j] @ R.T @ w
    return P, L


def _root_in_R0(robot):
    return np.eye(4)  # the URDF root link is the right foot, whose frame is R0


def test_a_turning_stance_foot_keeps_its_heel_and_its_zmp_follows_the_momentum_rates():
    """Pattern 3 (case 3): the front foot turns flat about its heel after landing. Its heel stays put in
    the world, and the ZMP of the moving-base dynamics equals the one from the rates of the whole
    robot's momentum, differentiated numerically from world link poses (an independent computation)."""
    gait = plan("planar7", pattern=3, step_length=0.5, H=0.86, single_support=0.7, double_support=0.175)
    Td = gait.double_support_duration
    t = np.linspace(0.0, Td / 2, 9)
    heel = gait.root_pose(t) @ np.array([0.0, 0.0, -gait.robot.foot_length, 1.0])
    assert np.abs(heel - heel[-1]).max() < 1e-12
    assert gait.stance_pitch(np.array([0.0]))[0, 0] == pytest.approx(-gait.settings.heel_strike)
    m, g = chain_arrays(gait.robot).mass.sum(), 9.81
    for tt in (0.02, 0.05, Td / 2 - 0.01):
        h = 1e-4
        (Pp, Lp), (Pm, Lm) = _world_momentum(gait, tt + h), _world_momentum(gait, tt - h)
        Pd, Ld = (Pp - Pm) / (2 * h), (Lp - Lm) / (2 * h)
        # ground reaction F = Pd - m g, its moment about the origin M = Ld - c x m g (c: the CoM)
        q = gait.sample(np.array([tt]))[0][0]
        T = gait.root_pose(np.array([tt]))[0]
        F = T @ forward_kinematics(gait.robot, q)
        ch = chain_arrays(gait.robot)
        com = sum(ch.mass[j] * (F[j, :3, :3] @ ch.com[j] + F[j, :3, 3]) for j in range(gait.robot.n_links)) / m
        gvec = np.array([0.0, 0.0, -g])
        force = Pd - m * gvec
        moment = Ld - np.cross(com, m * gvec)
        zmp_world_x = -moment[1] / force[2]  # M_y = -x F_z on the ground (z = 0) when p = (x, y, 0)
        footprint = gait.footprint(0)
        geo = task_frames(gait.robot)
        expected = (footprint @ np.r_[geo.G_origin_in_R0, 1.0])[0] + gait.total_zmp(np.array([tt]))[0, 0]
        # the whole ground wrench of the moving-base recursion, in the world: force and moment
        from reference.dynamics.newton_euler import _inverse_dynamics_flat
        Ts_, vel, acc = gait._stance_frame(np.array([tt]))
        n = gait.robot.n_joints
        qq, qdq, qddq = (a.reshape(1, n) for a in gait.half_step(np.array([tt])))
        _, w = _inverse_dynamics_flat(gait.robot, qq, qdq, qddq, vel, acc, gravity=False)
        G_in_world = footprint @ np.linalg.inv(np.r_[np.c_[R0_FROM_G.T, -R0_FROM_G.T @ geo.G_origin_in_R0],
                                                      [[0, 0, 0, 1]]])
        R0_in_world = G_in_world @ Ts_[0]
        f_world = R0_in_world[:3, :3] @ w[0, :3]
        m_world = R0_in_world[:3, :3] @ w[0, 3:] + np.cross(R0_in_world[:3, 3], f_world)
        assert np.abs(f_world - force).max() < 1e-4 * np.abs(force).max()
        assert np.abs(m_world - moment).max() < 1e-4 * np.abs(force).max()
        assert zmp_world_x == pytest.approx(expected, abs=2e-4)


@pytest.mark.parametrize("pattern", [1, 2, 3])
def test_world_motion_is_continuous_across_half_steps_and_the_landing_heel_stays_put(pattern):
    """Placed in the world (root_pose), every link moves continuously through the leg exchange — the
    footprints of a foot landing on its heel are those of the flat foot it turns into — and the heel
    that struck the ground stays where it struck through the front foot's rotation."""
    gait = plan("planar7", pattern=pattern, step_length=0.4, H=0.86, single_support=0.5, double_support=0.125,
                check_limits=False)  # the kinematics of a brisk walk (its ankle torques exceed 150 N m)
    T = gait.half_period
    h = 1e-4
    for switch in (T, 2 * T, 3 * T):
        t = np.array([switch - 2 * h, switch - h, switch - 1e-9, switch + 1e-9, switch + h, switch + 2 * h])
        q = gait.sample(t)[0]
        world = (gait.root_pose(t, q)[:, None] @ forward_kinematics(gait.robot, q))[..., :3, 3]
        assert np.abs(world[2] - world[3]).max() < 1e-7  # positions
        # one-sided second-order velocities on either side agree (the motion is C1 in the world)
        before = (3 * world[2] - 4 * world[1] + world[0]) / (2 * h)
        after = (-3 * world[3] + 4 * world[4] - world[5]) / (2 * h)
        assert np.abs(before - after).max() < 2e-3 * max(np.abs(before).max(), 1.0)
    t = np.linspace(T, T + 0.5 * gait.double_support_duration, 30)
    q = gait.sample(t)[0]
    world = gait.root_pose(t, q)[:, None] @ forward_kinematics(gait.robot, q)
    # the left foot landed at T (the swing foot of the first half step)
    heel = (world[:, -1] @ gait.robot.swing_foot_frame) @ np.array([0.0, 0.0, -gait.robot.foot_length, 1.0])
    assert np.abs(heel[:, :3] - heel[-1, :3]).max() < 1e-9
    assert abs(heel[0, 2]) < 1e-9  # on the ground


@pytest.mark.parametrize("kwargs",
                         [dict(pattern=1), dict(pattern=2), dict(pattern=3), dict(pattern=2, step_length=0.2)],
                         ids=["pattern1", "pattern2", "pattern3", "pattern2-short-step"])
def test_double_support_cops_stay_on_their_contacts_where_the_zmp_allows(kwargs):
    """Each foot's planned CoP (the rear's point, the stance foot's from its own wrench) lies on that
    foot's contact with the ground — a sole, or the heel or toe edge of a turning foot —, the stance
    foot's a quarter inside, wherever the total ZMP is in the support polygon; outside it no split can
    do that, and the compensation check reports those instants."""
    from reference.lipm.compensation import zmp_check

    gait = plan("planar7", H=0.84, single_support=0.8, double_support=0.2, check_limits=False, **kwargs)
    t_step = np.linspace(0.0, gait.double_support_duration, 60, endpoint=False)
    check = zmp_check(gait, count=4000)
    T, _, _ = gait._stance_frame(t_step)
    wrench = gait.ground_wrench(t_step)
    f_rear, p_rear = gait.rear_foot_reaction(t_step)
    from reference.task_space.load_split import zmp_on_ground
    stance_cop = zmp_on_ground(T, wrench)
    rear_cop = np.einsum("kab,kb->ka", T[:, :3, :3], p_rear) + T[:, :3, 3]
    contacts = gait.contact_points(t_step)
    margin = np.interp(t_step, check.t_step, check.margin)
    share = gait.rear_foot_share(t_step)
    checked = 0
    for i in range(len(t_step)):
        if margin[i] < 0.01:  # the ZMP (nearly) outside the polygon: nothing to ask of the split
            continue
        stance_pts, rear_pts = _split_contacts(gait, T[i], contacts[i])
        lo, hi = stance_pts[:, 0].min(), stance_pts[:, 0].max()
        inset = 0.25 * (hi - lo)
        if share[i] < 1.0 - 1e-9:
            assert lo + inset - 1e-9 <= stance_cop[i, 0] <= hi - inset + 1e-9, (i, stance_cop[i], lo, hi)
        if share[i] > 1e-9:
            assert rear_pts[:, 0].min() - 1e-9 <= rear_cop[i, 0] <= rear_pts[:, 0].max() + 1e-9
        checked += 1
    assert checked >= 10


def _split_contacts(gait, T, points):
    """The contact points of the stance foot (those of its sole in G) and of the rear foot."""
    corners = np.c_[np.asarray(gait.robot.sole_corners(), dtype=float), np.ones(4)]
    stance = (T @ corners.T).T[:, :2]
    on_stance = np.array([np.min(np.linalg.norm(stance - p, axis=1)) < 1e-9 for p in points])
    return points[on_stance], points[~on_stance]


def test_limits_and_cyclicity_are_checked_when_planning():
    from reference.errors import InfeasibleGaitError

    with pytest.raises(InfeasibleGaitError, match="joint_limit") as info:
        plan("planar7", step_length=0.6, H=0.8, single_support=0.6)
    assert info.value.violations[0][0] == "joint_limit"
    gait = plan("planar7", step_length=0.6, H=0.8, single_support=0.6, check_limits=False)  # for analysis only
    assert gait.limit_violations()
    with pytest.raises(ValueError, match="pattern 3"):  # Dany Walker's legs cannot turn the feet
        plan("dany_walker", pattern=3, step_length=0.07)


@pytest.mark.parametrize("pattern", [2, 3])
def test_the_pivot_twists_keep_the_turning_edge_still_when_it_turns(pattern):
    """pivot_twists: the front foot's unit turn leaves its heel corners (the description's sole corners
    at the back) still and moves its toe corners along the sole's normal at the foot's length; the rear
    foot's leaves its toe corners still; each turns just when the paper's phase times say (pattern 2:
    both through the double support; pattern 3: the front foot in its first half, the rear in its second)."""
    gait = plan("planar7", pattern=pattern)
    Td = gait.double_support_duration
    t = np.linspace(0.0, gait.half_period, 401, endpoint=False)
    front, front_turns, rear, rear_turns = gait.pivot_twists(t)
    corners = np.asarray(gait.robot.sole_corners(), dtype=float)
    forward = corners[:, 2]
    heel, toe = corners[forward == forward.min()], corners[forward == forward.max()]
    length = forward.max() - forward.min()

    def velocity(twist, points):  # of body points, in R0 axes
        return twist[:, None, :3] + np.cross(twist[:, None, 3:], points[None])

    assert np.abs(velocity(front, heel)).max() < 1e-12
    assert np.allclose(np.linalg.norm(velocity(front, toe), axis=2), length, atol=1e-12)
    assert np.abs(velocity(rear, toe)).max() < 1e-12
    inside = (t > 1e-9) & (t < Td - 1e-9)
    if pattern == 2:
        assert np.all(front_turns[inside]) and np.all(rear_turns[inside])
    else:
        first, second = inside & (t < Td / 2 - 1e-9), inside & (t > Td / 2 + 1e-9)
        assert np.all(front_turns[first]) and not np.any(front_turns[second])
        assert np.all(rear_turns[second]) and not np.any(rear_turns[first])
    assert not np.any((front_turns | rear_turns)[t > Td + 1e-9])  # flat feet in the single support
    flat = plan("planar7", pattern=1).pivot_twists(t)
    assert not np.any(flat[1]) and not np.any(flat[3])
