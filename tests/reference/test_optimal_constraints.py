"""The optimal gait's constraint layout: the flat vector SLSQP sees is tiled by the named groups in the
evaluation's order, and every located value is the constraint its axes name, recomputed from the
evaluation's motion and wrench and from forward kinematics of the gait's own splines."""
from dataclasses import replace

import numpy as np
import pytest

from reference.dynamics import friction_ratio, impact, inverse_dynamics
from reference.kinematics import forward_kinematics, swing_foot_pose
from reference.optimal import OptimalGait, SolverSettings, optimize_gait
from reference.optimal.constraints import Axis, ConstraintLayout
from reference.optimal.problem import HalfStepProblem, ProblemSettings
from reference.optimal.solver import describe_violations
from reference.robots import ROBOT_NAMES, get_robot


def _evaluation(name, check, speed=None, seed=0):
    robot = get_robot(name)
    problem = HalfStepProblem(robot, ProblemSettings(speed=speed))
    rng = np.random.default_rng(seed)
    P = problem.initial_guess() + 0.05 * rng.normal(size=problem.n_params) * problem.scales()
    times = np.linspace(0.0, problem.settings.step_duration, 137) if check else None
    return robot, problem, P, problem.evaluate(P, times=times, check=check)


@pytest.mark.parametrize("name", ROBOT_NAMES)
@pytest.mark.parametrize("check", [False, True])
def test_the_layout_tiles_the_flat_vector_in_the_evaluations_order(name, check):
    robot, problem, _, ev = _evaluation(name, check, speed=0.2)
    lay = ev.layout
    assert [g.name for g in lay] == list(ev.constraints)
    assert np.array_equal(np.concatenate(list(ev.constraints.values()), axis=1), ev.values)
    assert lay.size == ev.values.shape[1] and lay.equality_size == 1 and lay.groups[-1].name == "speed"
    assert lay.inequality.stop == lay["speed"].start and lay.equality == lay["speed"].slice
    assert ("lateral_foot_clearance" in lay) == (not robot.planar)
    assert lay is problem.constraint_layout(ev.times, check)  # the one layout of that grid
    assert all(g.doc for g in lay)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_every_located_value_is_the_constraint_its_axes_name(name):
    robot, problem, P, ev = _evaluation(name, check=True)
    lay, g = ev.layout, ev.constraints
    Ts, L, W, mg = problem.settings.step_duration, robot.foot_length, robot.foot_width, problem.mg
    sign = {"upper": 1.0, "lower": -1.0}
    for group, limit, motion in (("torque", robot.torque_limits, ev.tau),
                                 ("joint_velocity", robot.velocity_limits, ev.qd)):
        for i in range(lay[group].size):
            at = lay.locate(group, i)
            side = lay[group].axis("bound").labels[at["bound"]]
            x, lim = motion[at["time"], 0, at["joint"]], limit[at["joint"]]
            assert g[group][0, i] == pytest.approx((lim - sign[side] * x) / lim, abs=1e-12)
    span = robot.upper_limits - robot.lower_limits
    for i in range(lay["joint_limits"].size):
        at = lay.locate("joint_limits", i)
        j, q = at["joint"], ev.q[at["time"], 0, at["joint"]]
        side = lay["joint_limits"].axis("bound").labels[at["bound"]]
        room = q - robot.lower_limits[j] if side == "lower" else robot.upper_limits[j] - q
        assert g["joint_limits"][0, i] == pytest.approx(room / span[j], abs=1e-12)
    # the CoP edges: g = Fx (distance of the CoP inside that edge) / (m g L)
    for i in range(lay["cop"].size):
        at = lay.locate("cop", i)
        F, M = ev.wrench[at["time"], 0, :3], ev.wrench[at["time"], 0, 3:]
        y, z = -M[2] / F[0], M[1] / F[0]
        inside = {"heel": z + L, "toe": -z, "outer": W / 2 - y, "inner": y + W / 2}
        edge = lay["cop"].axis("edge").labels[at["edge"]]
        assert g["cop"][0, i] == pytest.approx(F[0] * inside[edge] / (mg * L), abs=1e-9)
    for i in range(lay["unilateral"].size):
        assert g["unilateral"][0, i] == pytest.approx(ev.wrench[lay.locate("unilateral", i)["time"], 0, 0] / mg)
    # eq 28 at q0: the hip joint of each leg to its ankle, from forward kinematics
    frames = forward_kinematics(robot, ev.q0[0])
    legs = {"stance": (robot.torso_link, 1), "swing": (robot.torso_link + 1, robot.n_joints - 1)}
    for i, leg in enumerate(lay["hip_foot_distance"].axes[0].labels):
        hip, ankle = legs[leg]
        distance = np.linalg.norm(frames[hip, :3, 3] - frames[ankle, :3, 3])
        expected = (problem.settings.leg_extension * problem.leg_reach - distance) / problem.leg_reach
        assert g["hip_foot_distance"][0, i] == pytest.approx(expected, abs=1e-12)
    # the swing sole, from the gait's own piecewise-cubic half step (not the problem's spline basis)
    gait = OptimalGait(robot, problem.settings, P)
    for group, times in (("swing_foot_height", ev.air_times), ("lateral_foot_clearance", ev.foot_times)):
        if group not in lay:
            continue
        F = swing_foot_pose(robot, gait.half_step(times)[0])
        corners = np.einsum("kab,cb->kca", F[:, :3, :3], robot.sole_corners()) + F[:, None, :3, 3]
        for i in range(0, lay[group].size, 7):
            at = lay.locate(group, i)
            corner = corners[at[lay[group].axes[0].name], at["corner"]]
            if group == "lateral_foot_clearance":
                assert g[group][0, i] * L == pytest.approx(-problem.a - corner[1], abs=1e-9)
            else:
                u = times[at["air_time"]] / Ts
                envelope = 0.5 * problem.settings.swing_clearance * L * (4 * u * (1 - u)) ** 2  # halved in the check
                assert g[group][0, i] * L == pytest.approx(corner[0] - envelope, abs=1e-9)


def test_describe_violations_names_what_the_layout_locates():
    robot, problem, _, ev = _evaluation("spejbl", check=True)
    lay = ev.layout
    group = lay["joint_limits"]
    index = int(np.ravel_multi_index((40, 1, 7), group.shape))  # time sample 40, the upper bound, joint 7
    ev.constraints = {k: np.ones_like(v) for k, v in ev.constraints.items()}
    ev.constraints["joint_limits"][0, index] = -0.5
    (name, worst, detail), = describe_violations(problem, ev, 1e-6)
    assert (name, worst) == ("joint_limits", -0.5)
    assert f"q[{robot.joint_names[7]}] beyond its limit {robot.upper_limits[7]:.4g} rad" in detail
    assert f"at t = {ev.times[40]:.4g} s" in detail


def test_the_layout_refuses_what_does_not_fit():
    lay = ConstraintLayout.of([("a", (Axis("time", 3), Axis("bound", 2, ("upper", "lower")))), ("b", ()),
                               ("c", (), True)])
    assert (lay.size, lay.inequality, lay.equality) == (8, slice(0, 7), slice(7, 8))
    assert lay.locate("a", 5) == {"time": 2, "bound": 1} and lay.locate("b", 0) == {}
    flat = lay.empty(2)
    lay.put(flat, "a", np.arange(12.0).reshape(2, 3, 2))
    assert np.array_equal(lay.split(flat)["a"][1], np.arange(6.0, 12.0))
    assert list(lay.split(np.zeros(7), "inequality")) == ["a", "b"]
    with pytest.raises(ValueError, match="index 6"):
        lay.locate("a", 6)
    with pytest.raises(ValueError, match="shape"):
        lay.put(flat, "a", np.zeros((2, 6)))
    with pytest.raises(ValueError, match="no constraint group 'd'"):
        lay["d"]
    with pytest.raises(ValueError, match="8 entries"):
        lay.split(np.zeros(7), "all")
    with pytest.raises(ValueError, match="after an equality"):
        ConstraintLayout.of([("c", (), True), ("a", ())])
    with pytest.raises(ValueError, match="2 labels"):
        Axis("bound", 3, ("upper", "lower"))


def test_the_solver_splits_its_multipliers_by_group(spejbl_gait):
    assert list(spejbl_gait.report.multipliers) == [g.name for g in spejbl_gait.problem.constraint_layout()]


# ---------------------------------------------------------------- the groups, by name; the friction cone
PAPER_GROUPS = ("torque", "joint_velocity", "joint_limits", "hip_foot_distance", "lateral_foot_clearance",
                "swing_foot_height", "landing", "friction", "unilateral", "cop", "impact_friction", "impact_unilateral",
                "takeoff", "double_support_closure", "step_length")
"""The inequality groups of every optimal half step (eqs 25-37 and the double supports'), in this order."""


@pytest.mark.parametrize("name", ROBOT_NAMES)
@pytest.mark.parametrize("check", [False, True])
@pytest.mark.parametrize("speed", [None, 0.2])
def test_the_optimal_problem_has_exactly_the_named_constraint_groups(name, check, speed):
    """The constraint groups of section 3.2, exactly: eqs 25-27 (torque, rates, joint limits), 28, 31 (spatial
    robots only), the swing sole, the Coulomb cone of the ground reaction (eq 32, "friction") and of the impact
    impulse (eq 33, "impact_friction"), unilateral contact (eqs 34-35), the CoP (eqs 36-37), take-off, the
    double-support closure, the step length, and the speed equality when one is imposed."""
    robot, problem, _, ev = _evaluation(name, check, speed=speed)
    expected = [g for g in PAPER_GROUPS if g != "lateral_foot_clearance" or not robot.planar]
    expected += ["speed"] if speed is not None else []
    lay = ev.layout
    assert [g.name for g in lay] == expected
    assert list(ev.constraints) == expected
    assert [g.name for g in problem.constraint_layout(ev.times, check)] == expected
    assert [g.name for g in lay if g.equality] == (["speed"] if speed is not None else [])
    # eq 32 holds at every sample of the grid, eq 33 once, at the impact
    assert lay["friction"].axes == (Axis("time", len(ev.times)),) and lay["impact_friction"].axes == ()
    assert "eq 32" in lay["friction"].doc and "eq 33" in lay["impact_friction"].doc


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_the_friction_group_is_the_coulomb_cone_of_the_ground_reaction(name):
    """Eq 32, sqrt(Fy^2 + Fz^2) <= mu Fx (|Fz| <= mu Fx for a planar robot), as the friction group's value
    g = ((mu Fx)^2 - F_t^2) / (m g)^2 at each sample: recomputed here from the public Newton-Euler ground
    wrench of the evaluation's motion. mu is the robot description's ``friction_coefficient`` unless the problem
    settings give one; a mu just below the motion's largest |F_t| / Fx makes the cone bind (negative g, and the
    violation named) exactly where the ratio exceeds it, one just above leaves every g >= 0."""
    robot, problem, P, ev = _evaluation(name, check=True)
    assert problem.mu == robot.friction_coefficient
    _, wrench = inverse_dynamics(robot, ev.q[:, 0], ev.qd[:, 0], ev.qdd[:, 0])
    Fn = wrench[:, 0]
    ratio = friction_ratio(robot, wrench)
    assert np.all(Fn > 0) and np.all(np.isfinite(ratio))
    mg2 = problem.mg ** 2
    g = ev.constraints["friction"][0]
    np.testing.assert_allclose(g, Fn ** 2 * (robot.friction_coefficient ** 2 - ratio ** 2) / mg2, rtol=0, atol=1e-12)
    worst, k = ratio.max(), int(np.argmax(ratio))
    below, above = 0.95 * worst, 1.05 * worst
    for low, mu in ((HalfStepProblem(robot, ProblemSettings(friction_coefficient=below)), below),
                    (HalfStepProblem(replace(robot, friction_coefficient=below), ProblemSettings()), below),
                    (HalfStepProblem(robot, ProblemSettings(friction_coefficient=above)), above)):
        assert low.mu == mu
        ev_mu = low.evaluate(P, times=ev.times, check=True)
        g_mu = ev_mu.constraints["friction"][0]
        np.testing.assert_allclose(g_mu, Fn ** 2 * (mu ** 2 - ratio ** 2) / mg2, rtol=0, atol=1e-12)
        assert np.array_equal(g_mu < 0, ratio > mu)
        named = {v[0]: v for v in describe_violations(low, ev_mu, 1e-6)}
        if mu < worst:
            assert g_mu[k] == g_mu.min() < 0
            _, value, detail = named["friction"]
            assert value == g_mu[k] and f"|F_t| / Fx = {worst:.4g}, mu = {mu}" in detail
            assert f"at t = {ev.times[k]:.4g} s" in detail
        else:
            assert g_mu.min() > 0 and "friction" not in named


LOW_FRICTION = 0.2
"""A friction coefficient well below the largest |F_t| / Fx (about 0.37) of SPEJBL's mu = 0.7 optimum."""


def test_a_low_friction_coefficient_binds_the_optimal_gait(spejbl_gait):
    """Eq 32 binds. SPEJBL's optimum for mu = 0.7 (section 6) asks a tangential-to-normal ratio of the ground
    reaction up to ~0.37; re-solved from it with mu = 0.2 (which also tightens the impact's cone, eq 33), the
    optimum holds its ground reaction, recomputed by Newton-Euler from the gait's own splines on a grid ten
    times the optimisation grid, inside the cone sqrt(Fy^2 + Fz^2) <= mu Fx to the dense check's tolerance,
    while the cone is active: the ratio comes within a few percent of mu, the group's smallest margin on the
    optimisation grid is the solver's margin, and its SLSQP multiplier is positive. It costs more (eq 44) than
    the mu = 0.7 optimum, whose reaction would slip with mu = 0.2."""
    robot, wide = get_robot("spejbl"), spejbl_gait
    Ts = wide.single_support_duration
    t = np.linspace(0.0, Ts, 10 * wide.settings.samples)

    def ground_reaction(gait):
        q, qd, qdd = gait.half_step(t)
        _, wrench = inverse_dynamics(robot, q, qd, qdd)
        return wrench[:, 0], np.hypot(wrench[:, 1], wrench[:, 2]), q[-1], qd[-1]

    Fn, Ft, _, _ = ground_reaction(wide)
    assert wide.problem.mu == robot.friction_coefficient == 0.7
    assert np.max(Ft / Fn) > 1.5 * LOW_FRICTION  # the wide cone's optimum would slip in the narrow one

    solver = SolverSettings(verbose=False)
    gait = optimize_gait("spejbl", step_duration=Ts, initial=wide, friction_coefficient=LOW_FRICTION, solver=solver)
    assert gait.problem.mu == LOW_FRICTION
    Fn, Ft, q_T, qd_T = ground_reaction(gait)
    mg = gait.problem.mg
    assert np.all(Fn > 0)  # eq 34
    assert np.all((LOW_FRICTION * Fn) ** 2 - Ft ** 2 >= -solver.check_tolerance * mg ** 2), \
        f"the ground reaction leaves the friction cone: max |F_t| / Fx = {np.max(Ft / Fn):.4g}, mu = {LOW_FRICTION}"
    assert np.max(Ft / Fn) <= LOW_FRICTION + 1e-6
    assert np.max(Ft / Fn) >= 0.95 * LOW_FRICTION  # active, not merely satisfied
    after = impact(robot, q_T, qd_T, friction_coefficient=LOW_FRICTION)
    assert bool(after.in_friction_cone)  # eq 33 at the same mu
    g = gait.problem.evaluate(gait.parameters).constraints["friction"][0]
    assert g.min() == pytest.approx(solver.dynamic_margin, abs=1e-6)  # the margin SLSQP imposes, reached
    assert gait.report.multipliers["friction"] > 0
    assert gait.cost > wide.cost
