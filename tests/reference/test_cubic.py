"""The cubic planner of Cuevas, Zaldívar & Rojas (2004): every condition of eqs 15-24 to 1e-9 (and the
printed misprints failing them), the paper's table as read, the gait's continuity over the walk, the
inverse kinematics against forward kinematics, the ZMP of eqs 8-11 against the wrench ZMP, eqs 12-14,
the period search, argument errors, persistence and the figures."""
from dataclasses import asdict, replace

import numpy as np
import pytest

from reference.cubic import (
    DEFAULTS,
    PAPER_TABLE,
    CubicGait,
    Piecewise,
    ankle_torque_bounds,
    ankle_torque_check,
    ankle_torque_eq_12,
    default_settings,
    hermite_quintic,
    hip_forward,
    hip_height,
    leg_length,
    paper_settings,
    period_search,
    plan,
    scaled_in_time,
    support_interval,
    swing_forward,
    swing_height,
    zmp_criterion,
    zmp_in_ground,
)
from reference.cubic.trajectories import smooth_via, step_hip_forward, step_hip_height
from reference.errors import InfeasibleGaitError
from reference.kinematics import forward_kinematics
from reference.pose_tasks import hip_centre_pose
from reference.task_space import leg_geometry

TOL = 1e-9
P = {k: v for k, (v, _) in PAPER_TABLE.items()}  # the table as printed: cm, s


@pytest.fixture(scope="module")
def dany():
    return plan("dany_walker")


@pytest.fixture(scope="module")
def paper_gait():
    """The section-4 table on the model, at z_h = 19 cm (20 cm is out of reach)."""
    return plan("dany_walker", **asdict(paper_settings(z_hs=0.19, z_he=0.19)))


def poly(c, s, order=0):
    return Piecewise((0.0, 1e9), (c,))(np.asarray(s, dtype=float), order)


# ---------------------------------------------------------------------------- eqs 15-24
@pytest.mark.parametrize("args", [(P["z_hs"], P["z_he"], P["v_zhs"], P["v_zhe"], P["T_s"]),
                                  (0.19, 0.185, 0.03, -0.05, 0.37)])
def test_eq_18_meets_eqs_15_and_16(args):
    z_hs, z_he, v_zhs, v_zhe, Ts = args
    c = hip_height(*args)
    assert len(c) == 4  # a cubic (eq 17)
    assert abs(poly(c, 0.0) - z_hs) <= TOL and abs(poly(c, Ts) - z_he) <= TOL
    assert abs(poly(c, 0.0, 1) - v_zhs) <= TOL and abs(poly(c, Ts, 1) - v_zhe) <= TOL


@pytest.mark.parametrize("args", [(P["x_hs"], P["x_h1"], P["x_he"], P["v_xhs"], P["v_xhe"], P["a_0"], P["T_1"], 2.0),
                                  (-0.013, 0.002, 0.015, 0.1, 0.12, -0.7, 0.17, 0.38)])
def test_eq_20_meets_the_seven_conditions_of_eq_19(args):
    x_hs, x_h1, x_he, v_xhs, v_xhe, a0, T1, Tp = args
    first, second, v_xh1 = hip_forward(*args)
    x = Piecewise((0.0, T1, Tp), (first, second))
    assert abs(x(0.0) - x_hs) <= TOL and abs(x(0.0, 1) - v_xhs) <= TOL and abs(x(0.0, 2) - a0) <= TOL
    assert abs(x.at(0, T1) - x_h1) <= TOL and abs(x.at(1, T1) - x_h1) <= TOL
    assert abs(x.at(0, T1, 1) - x.at(1, T1, 1)) <= TOL and abs(x.at(1, T1, 1) - v_xh1) <= TOL
    assert abs(x(Tp) - x_he) <= TOL and abs(x(Tp, 1) - v_xhe) <= TOL


def test_eq_20_as_printed_misses_x_he():
    """The printed t^2 coefficient lacks - v_xhe (T_p - T_1): x(T_p) is then x_he + v_xhe (T_p - T_1)."""
    first, second, v1 = hip_forward(P["x_hs"], P["x_h1"], P["x_he"], P["v_xhs"], P["v_xhe"], P["a_0"], P["T_1"], 2.0)
    D = 2.0 - P["T_1"]
    printed = list(second)
    printed[2] = (3 * (P["x_he"] - P["x_h1"]) - 2 * v1 * D) / D ** 2
    assert abs(poly(printed, D) - (P["x_he"] + P["v_xhe"] * D)) <= TOL
    assert abs(poly(printed, D) - P["x_he"]) > 0.1


@pytest.mark.parametrize("args", [(-5.0, 5.0, 2.0), (-0.05, 0.05, 0.4)])
def test_eq_23_meets_eq_21(args):
    x_fs, x_fe, Ts = args
    c = swing_forward(*args)
    assert abs(poly(c, 0.0) - x_fs) <= TOL and abs(poly(c, Ts) - x_fe) <= TOL
    assert abs(poly(c, 0.0, 1)) <= TOL and abs(poly(c, Ts, 1)) <= TOL


@pytest.mark.parametrize("args", [(0.0, P["z_fm"], 0.0, P["T_m"], P["T_s"]), (0.0, 0.01, 0.002, 0.15, 0.4)])
def test_eq_24_meets_eq_22_and_the_top_at_T_m(args):
    z_fs, z_fm, z_fe, Tm, Ts = args
    z = Piecewise((0.0, Tm, Ts), swing_height(*args))
    assert abs(z(0.0) - z_fs) <= TOL and abs(z(Ts) - z_fe) <= TOL
    assert abs(z.at(0, Tm) - z_fm) <= TOL and abs(z.at(1, Tm) - z_fm) <= TOL
    for s in (0.0, Ts):
        assert abs(z(s, 1)) <= TOL
    assert abs(z.at(0, Tm, 1)) <= TOL and abs(z.at(1, Tm, 1)) <= TOL


def test_eq_24_with_the_printed_T_m_squared_misses_z_fm():
    """The printed T_m^2 in the first segment's cubic term: right only for T_m = 1 s (the table's value)."""
    Tm, z_fm = 0.15, 0.01
    printed = (0.0, 0.0, 3 * z_fm / Tm ** 2, -2 * z_fm / Tm ** 2)
    assert abs(poly(printed, Tm) - z_fm) > 1e-3
    assert abs(poly(swing_height(0.0, z_fm, 0.0, Tm, 0.4)[0], Tm) - z_fm) <= TOL


def test_polynomials_match_finite_differences():
    x = step_hip_forward(-0.013, 0.0, 0.013, 0.1, 0.1, -0.68, 0.2, 0.4, 0.4, 0.18, 0.05)
    s = np.linspace(0.01, 0.57, 57) + 1e-4  # off the knots
    h = 1e-6
    assert np.allclose((x(s + h) - x(s - h)) / (2 * h), x(s, 1), atol=1e-7)
    assert np.allclose((x(s + h, 1) - x(s - h, 1)) / (2 * h), x(s, 2), atol=1e-5)


def test_hermite_quintic_and_smooth_via():
    c = hermite_quintic(1.0, -2.0, 3.0, 0.5, 0.7, -4.0, 0.3)
    for s, want in ((0.0, (1.0, -2.0, 3.0)), (0.3, (0.5, 0.7, -4.0))):
        for k in range(3):
            assert abs(poly(c, s, k) - want[k]) <= 1e-8
    args = (-0.013, 0.013, 0.1, 0.1, -0.68, 0.2, 0.4)
    x_h1 = smooth_via(*args)
    first, second, _ = hip_forward(args[0], x_h1, *args[1:])
    x = Piecewise((0.0, 0.2, 0.4), (first, second))
    assert abs(x.at(0, 0.2, 2) - x.at(1, 0.2, 2)) <= TOL
    first, second, _ = hip_forward(args[0], 0.0, *args[1:])  # another via point: only C1 at T_1 (eq 19)
    x = Piecewise((0.0, 0.2, 0.4), (first, second))
    assert abs(x.at(0, 0.2, 2) - x.at(1, 0.2, 2)) > 0.1


@pytest.mark.parametrize("x_h1", [0.0, None])
def test_the_step_is_cyclic_and_c2_at_the_phase_switches(x_h1):
    s = default_settings("dany_walker") if x_h1 is None else default_settings("dany_walker", x_h1=x_h1)
    Ts, Td, S = s.single_support, s.double_support, s.step_length
    x = step_hip_forward(s.x_hs, s.x_h1, s.x_he, s.v_xhs, s.v_xhe, s.a0, s.T1, s.Tp, Ts, Td, S)
    z = step_hip_height(s.z_hs, s.z_he, s.v_zhs, s.v_zhe, Ts, Td)
    T = Ts + Td
    for k in range(3):
        assert abs(x(T, k) - x(0.0, k) - (S if k == 0 else 0.0)) <= TOL  # next step's start, S ahead
        assert abs(z(T, k) - z(0.0, k)) <= TOL
        assert abs(x.at(1, s.Tp, k) - x.at(2, s.Tp, k)) <= TOL  # eq 20 -> the double-support closure
        assert abs(z.at(0, Ts, k) - z.at(1, Ts, k)) <= TOL


# ---------------------------------------------------------------------------- the paper's table
def test_paper_table_reading():
    s = paper_settings()
    assert s.step_length == pytest.approx(0.05) and s.z_hs == pytest.approx(0.20)
    assert s.single_support == 2.0 and s.double_support == 2.0 and s.Tp == 2.0  # T_p = 4 s read as T
    assert s.v_xhs == pytest.approx(0.001) and s.a0 == pytest.approx(-0.0002) and s.z_fm == pytest.approx(0.03)
    # v_xh1 follows from eq 19's continuity: 6.39 cm/s, not the table's 4.56
    v_xh1 = hip_forward(P["x_hs"], P["x_h1"], P["x_he"], P["v_xhs"], P["v_xhe"], P["a_0"], P["T_1"], 2.0)[2]
    assert v_xh1 == pytest.approx(6.3903, abs=1e-4) and abs(v_xh1 - P["v_xh1"]) > 1.5
    # with T_p = 4 s the hip overshoots x_he and walks back; with T_p = T_s it rises monotonically
    for Tp, monotone in ((2.0, True), (4.0, False)):
        first, second, _ = hip_forward(P["x_hs"], P["x_h1"], P["x_he"], P["v_xhs"], P["v_xhe"], P["a_0"], P["T_1"], Tp)
        x = Piecewise((0.0, P["T_1"], Tp), (first, second))
        t = np.linspace(0.0, Tp, 2001)
        assert (x(t, 1).min() > 0) == monotone
    assert x(t).max() > P["x_he"] + 0.9


def test_paper_table_is_out_of_reach_at_20_cm_and_plans_at_19(paper_gait):
    with pytest.raises(InfeasibleGaitError, match="cannot reach.*knee"):
        plan("dany_walker", **asdict(paper_settings()))
    c = zmp_criterion(paper_gait)
    assert c.inside and c.margin > 0.01  # eq 11 at the paper's T = 4 s
    assert paper_gait.half_period == pytest.approx(4.0)


# ---------------------------------------------------------------------------- the gait
def test_every_default_plans_on_the_control_grid():
    for name in DEFAULTS:
        g = plan(name)
        assert isinstance(g, CubicGait) and g.planner == "cubic"
        steps = g.half_period / 0.01
        assert abs(steps - round(steps)) <= 1e-9, (name, g.half_period)
        assert (g.sway is None) == g.robot.planar


def test_targets_follow_the_timeline(dany):
    s = dany.settings
    Td, T, S = s.double_support, dany.half_period, s.step_length
    lift = dany.targets(np.array([Td]))
    assert abs(lift.hip[0, 0, 0] - s.x_hs) <= TOL and abs(lift.hip[1, 0, 0] - s.v_xhs) <= TOL
    assert abs(lift.hip[2, 0, 0] - s.a0) <= TOL
    assert abs(lift.hip[0, 0, 2] - s.z_hs) <= TOL and abs(lift.hip[1, 0, 2] - s.v_zhs) <= TOL
    land = dany.targets(np.array([T]))
    assert abs(land.hip[0, 0, 0] - s.x_he) <= TOL and abs(land.hip[1, 0, 0] - s.v_xhe) <= TOL  # T_p = T_s
    assert abs(land.hip[0, 0, 2] - s.z_he) <= TOL and abs(land.hip[1, 0, 2] - s.v_zhe) <= TOL
    assert abs(land.ankle[0, 0, 0] - S) <= TOL and np.all(np.abs(land.ankle[1, 0]) <= TOL)  # lands at rest
    mid = dany.targets(np.array([Td + s.Tm]))
    assert abs(mid.ankle[0, 0, 2] - dany._ankle_height - s.z_fm) <= TOL
    rest = dany.targets(np.linspace(0.0, Td, 20, endpoint=False))
    assert np.allclose(rest.ankle[0, :, 0], -S) and np.allclose(rest.ankle[1:], 0.0)
    # continuous at lift-off and cyclic over half steps: the next half step's start is this one's end
    before = dany.targets(np.array([Td - 1e-9])).hip
    assert np.allclose(before[:, 0], lift.hip[:, 0], atol=1e-6)
    start = dany.targets(np.array([0.0])).hip
    end = dany.targets(np.array([T])).hip
    for k in range(3):
        assert abs(end[k, 0, 0] - S * (k == 0) - start[k, 0, 0]) <= TOL
        assert abs(end[k, 0, 2] - start[k, 0, 2]) <= TOL
        width = leg_geometry(dany.robot).width
        assert abs(end[k, 0, 1] - (width * (k == 0) - start[k, 0, 1])) <= 1e-9  # the sway, mirrored
    y = dany.sway.sample(np.linspace(0.0, T, 9))
    assert np.allclose(dany.targets(np.linspace(0.0, T, 9)).hip[:, :, 1], np.stack(y))


def _in_ground(robot, p, point=True):
    """R0 (x0 up, y0 right, z0 forward, origin at the toe) -> G (x forward, y left, z up, origin under the
    ankle); ``point=False`` for a velocity."""
    o = forward_kinematics(robot, np.zeros(robot.n_joints))[1, :3, 3] * point
    return np.stack([p[..., 2] - o[2], -(p[..., 1] - o[1]), p[..., 0]], axis=-1)


def test_joint_motion_reproduces_the_targets_by_forward_kinematics(dany):
    robot = dany.robot
    t_step = dany._knots[::37]
    q, qd, _ = dany.half_step(t_step)
    F = forward_kinematics(robot, q)
    centre, _ = hip_centre_pose(robot, F)
    want = dany.targets(t_step)
    assert np.abs(_in_ground(robot, centre) - want.hip[0]).max() <= 1e-9
    assert np.abs(_in_ground(robot, F[:, -1, :3, 3]) - want.ankle[0]).max() <= 1e-9
    # the swing ankle's velocity at landing from the joint rates (kinematics differenced along qd): zero
    T = np.array([dany.half_period])
    q, qd, _ = dany.half_step(T)
    eps = 1e-6
    ankle = lambda qq: forward_kinematics(robot, qq)[:, -1, :3, 3]  # noqa: E731
    v = (ankle(q + eps * qd) - ankle(q - eps * qd)) / (2 * eps)
    assert np.abs(v).max() <= 1e-9
    # and the hip's velocity is the planned one
    c = lambda qq: hip_centre_pose(robot, forward_kinematics(robot, qq))[0]  # noqa: E731
    vh = _in_ground(robot, (c(q + eps * qd) - c(q - eps * qd)) / (2 * eps), point=False)
    assert np.abs(vh - dany.targets(T).hip[1]).max() <= 1e-7


def test_save_and_load(dany, tmp_path):
    path = tmp_path / "cubic.npz"
    dany.save(path)
    again = CubicGait.load(path)
    assert again.settings == dany.settings
    t = np.linspace(0.0, dany.period, 23)
    for a, b in zip(dany.sample(t), again.sample(t)):
        assert np.array_equal(a, b)
    np.savez(tmp_path / "other.npz", meta=np.array('{"planner": "lipm", "version": 1}'))
    with pytest.raises(ValueError, match="not a version-1 cubic"):
        CubicGait.load(tmp_path / "other.npz")


@pytest.mark.parametrize("bad, match", [
    (dict(z_hs=0.215), "z_hs.*leg length"), (dict(z_he=0.3), "z_he"), (dict(double_support=0.0), "double_support"),
    (dict(double_support=-0.1), "double_support"), (dict(Tm=0.0), "Tm"), (dict(Tm=0.4), "Tm"), (dict(Tp=0.58), "Tp"),
    (dict(T1=0.0), "T1"), (dict(z_fm=0.0), "z_fm"), (dict(step_length=float("nan")), "step_length"),
    (dict(wobble=1.0), "unknown cubic settings"),
])
def test_bad_settings_name_themselves(bad, match):
    with pytest.raises(ValueError, match=match):
        plan("dany_walker", **bad)


def test_an_unreachable_step_is_infeasible():
    assert leg_length(plan("dany_walker").robot) == pytest.approx(0.21)
    with pytest.raises(InfeasibleGaitError, match=r"knee is straight \(singular\).*step_length = 0.15 m") as info:
        plan("dany_walker", step_length=0.15)
    assert info.value.violations[0][0] == "knee_singularity"


# ---------------------------------------------------------------------------- ZMP, eqs 8-14
def test_multibody_zmp_agrees_with_the_wrench_zmp_in_single_support(dany):
    t_step = np.linspace(dany.double_support_duration + 0.01, dany.half_period - 0.01, 15)
    mine = zmp_in_ground(dany, t_step)
    wrench = dany.zmp_in_sole(t_step)  # (0, y outward, z forward) in R0, from the planned ground wrench
    o = forward_kinematics(dany.robot, np.zeros(dany.robot.n_joints))[1, :3, 3]
    assert np.allclose(mine[:, 0], wrench[:, 2] - o[2], atol=1e-9)
    assert np.allclose(mine[:, 1], -(wrench[:, 1] - o[1]), atol=1e-9)
    t_step = np.linspace(0.0, dany.half_period, 13)
    assert np.allclose(zmp_in_ground(dany, t_step), dany.total_zmp(t_step), atol=1e-9)  # both feet together


def test_zmp_criterion_passes_the_default_and_fails_a_hurried_walk(dany):
    assert support_interval("dany_walker") == pytest.approx((0.05, 0.05))
    assert support_interval("planar7") == pytest.approx((0.06, 0.206))
    c = zmp_criterion(dany)
    assert c.inside and c.margin > 0.009  # the lateral ZMP on the sole sets it (10 mm); eq 11's own 26 mm
    assert -c.x_a < c.single_support[0] < c.single_support[1] < c.x_b
    # the table's walk in 0.5 s, not 4 s (beyond the joint-rate limits: planned for the analysis only)
    hurried = replace(scaled_in_time(paper_settings(z_hs=0.19, z_he=0.19), 0.5), check_limits=False)
    fast = zmp_criterion(CubicGait("dany_walker", hurried))
    assert not fast.inside and fast.margin < 0


def test_eqs_12_to_14():
    rng = np.random.default_rng(3)
    theta, v = rng.uniform(-0.4, 0.4, 50), rng.uniform(0.0, 0.3, 50)
    m, L, x = 0.72, 0.18, 0.05
    tau = ankle_torque_eq_12(theta, v, m, L, x)
    # eq 12 itself: tau = m (g + (tau / (L m) - g sin) sin - v^2 / L cos) x
    g = 9.81
    s, c = np.sin(theta), np.cos(theta)
    assert np.allclose(tau, m * (g + (tau / (L * m) - g * s) * s - v ** 2 / L * c) * x, atol=1e-12)
    ta, tb = ankle_torque_bounds(theta, m, L, x, 0.03)
    assert np.allclose(ta, ankle_torque_eq_12(theta, 0.0, m, L, x), atol=1e-12)  # eq 13: eq 12 without v^2 / L
    assert np.allclose(tb, ankle_torque_eq_12(theta, 0.0, m, L, 0.03), atol=1e-12)  # eq 14
    assert ankle_torque_bounds(0.0, m, L, x, x)[0] == pytest.approx(m * g * x)
    with pytest.raises(ValueError, match="x_a"):
        ankle_torque_bounds(0.0, m, L, -0.01, x)


def test_ankle_torque_report(dany):
    """The planned stance-ankle torque against the pendulum bounds; the heel bound is eq 12 at -x_a (hip
    ahead: theta > 0), which differs from the printed eq 13 where theta != 0."""
    r = ankle_torque_check(dany)
    assert 0.05 < r.max_abs_torque < r.bound_at_max and r.worst_ratio < 1.0
    m, L, x_a = 0.72, 0.17, 0.05
    heel = -ankle_torque_eq_12(0.1, 0.0, m, L, -x_a)
    printed = ankle_torque_bounds(0.1, m, L, x_a, x_a)[0]
    assert heel == pytest.approx(m * 9.81 * x_a * np.cos(0.1) ** 2 / (1 + x_a * np.sin(0.1) / L))
    assert printed > heel * 1.05  # the printed eq 13 is looser by 6 % here


# ---------------------------------------------------------------------------- period search
def test_period_search_takes_the_first_period_that_meets_eq_11(capsys):
    r = period_search("dany_walker", periods=[0.25, 0.29, 0.35, 0.58])
    out = capsys.readouterr().out
    assert "T = 0.290 s" in out and "inside: no" in out and "inside: yes" in out and "chosen: T = 0.350 s" in out
    assert r.half_period == pytest.approx(0.35) and r.gait.half_period == pytest.approx(0.35)
    assert [c.inside for c in r.candidates] == [False, False, True, True]
    assert not r.candidates[1].check.inside  # 0.29 s fails eq 11 itself (and the joint-rate limit too)
    best = period_search("dany_walker", periods=[0.29, 0.35, 0.58], choose="best", verbose=False)
    assert best.half_period == pytest.approx(0.58)


def test_period_search_says_when_no_period_works():
    with pytest.raises(InfeasibleGaitError,
                       match=r"no walking period in \[0.200, 0.250\] s.*double support ZMP") as info:
        period_search("dany_walker", periods=[0.2, 0.25], verbose=False)
    assert len(info.value.violations) == 2 and all(v[1] < 0 for v in info.value.violations)
    with pytest.raises(ValueError, match="choose"):
        period_search("dany_walker", periods=[0.5], choose="fastest")
    with pytest.raises(ValueError, match="periods"):
        period_search("dany_walker", periods=["x"])
    # the ZMP inside, the limits not: said as such
    slow = paper_settings(z_hs=0.19, z_he=0.19)
    with pytest.raises(InfeasibleGaitError, match="ZMP inside .* but beyond velocity_limit") as info:
        period_search("dany_walker", periods=[0.7], settings=slow, verbose=False)
    assert info.value.violations[0][0] == "velocity_limit"


def test_figures_command_writes_its_pictures(tmp_path):
    from reference.cubic.figures import main

    main(["--out", str(tmp_path)])
    for name in ("cubic_stance_leg.png", "cubic_swing_leg.png", "cubic_joints_cycle.png", "cubic_trajectories.png",
                 "cubic_zmp.png", "cubic_paper_table.png"):
        assert (tmp_path / name).stat().st_size > 5000
