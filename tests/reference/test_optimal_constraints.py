"""The optimal gait's constraint layout: the flat vector SLSQP sees is tiled by the named groups in the
evaluation's order, and every located value is the constraint its axes name, recomputed from the
evaluation's motion and wrench and from forward kinematics of the gait's own splines."""
import numpy as np
import pytest

from reference.kinematics import forward_kinematics, swing_foot_pose
from reference.optimal import OptimalGait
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
