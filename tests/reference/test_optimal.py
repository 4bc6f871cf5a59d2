"""The optimal cyclic gait (Tlalolini et al. 2008, sections 3-6): parametrisation, constraints, solver."""
import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from reference.dynamics import friction_ratio, impact, inverse_dynamics, support_margin, zmp
from reference.errors import InfeasibleGaitError
from reference.gait import LEFT, RIGHT
from reference.kinematics import forward_kinematics, swing_foot_pose
from reference.optimal import OptimalGait, SolverSettings, optimize_gait
from reference.optimal.geometry import double_support_configuration, targets
from reference.optimal.problem import HalfStepProblem, ProblemSettings
from reference.optimal.spline import SplineBasis, extreme_values
from reference.pose_tasks import hip_centre_pose, layout
from reference.robots import get_robot


# ---------------------------------------------------------------- splines
@pytest.mark.parametrize("segments", [1, 2, 3, 5])
def test_spline_basis_is_the_clamped_c2_cubic_spline(segments):
    rng = np.random.default_rng(segments)
    T = 0.58
    knots = np.linspace(0, T, segments + 1)
    y, v0, v1 = rng.normal(size=(segments + 1, 4)), rng.normal(size=4), rng.normal(size=4)
    reference = CubicSpline(knots, y, bc_type=((1, v0), (1, v1)))
    t = np.linspace(0, T, 101)
    q, qd, qdd = SplineBasis(T, segments, t).evaluate(np.concatenate([y, v0[None], v1[None]]))
    assert np.abs(q - reference(t)).max() < 1e-12
    assert np.abs(qd - reference(t, 1)).max() < 1e-11
    assert np.abs(qdd - reference(t, 2)).max() < 1e-9


def test_closed_form_extrema_bound_the_spline_everywhere():
    rng = np.random.default_rng(1)
    T = 0.58
    t = np.linspace(0, T, 100001)
    for _ in range(10):
        nodes = rng.normal(size=(6, 5))
        position, velocity = extreme_values(T, 3, nodes)
        q, qd, _ = SplineBasis(T, 3, t).evaluate(nodes)
        # the candidates contain the true extrema (sampling can only approach them from inside)
        assert np.all(position.max(0) >= q.max(0) - 1e-12) and np.all(position.min(0) <= q.min(0) + 1e-12)
        assert np.all(velocity.max(0) >= qd.max(0) - 1e-12) and np.all(velocity.min(0) <= qd.min(0) + 1e-12)
        assert np.abs(position.max(0) - q.max(0)).max() < 1e-8 and np.abs(velocity.min(0) - qd.min(0)).max() < 1e-7


# ---------------------------------------------------------------- double support
@pytest.mark.parametrize("name", ["spejbl", "planar7", "dany_walker"])
def test_double_support_configuration_reaches_its_geometric_targets(name):
    robot = get_robot(name)
    problem = HalfStepProblem(robot, ProblemSettings())
    P = problem.initial_guess()
    p0 = problem.split(P)[2][0]
    rng = np.random.default_rng(2)
    p = p0 + 0.02 * problem.scales()[-len(p0):] * rng.normal(size=(8, len(p0)))
    q, residual = double_support_configuration(robot, p, problem.initial_configuration_guess())
    assert residual.max() < 1e-11
    centre_des, R_des, foot_des = targets(robot, p)
    frames = forward_kinematics(robot, q)
    centre, R = hip_centre_pose(robot, frames)
    lay = layout(robot)
    assert np.abs((centre - centre_des)[:, list(lay.position_components)]).max() < 1e-11
    # both soles flat on the ground: every corner of the swing sole at height 0
    F = swing_foot_pose(robot, q)
    corners = np.einsum("kab,cb->kca", F[:, :3, :3], robot.sole_corners()) + F[:, None, :3, 3]
    assert np.abs(corners[..., 0]).max() < 1e-11
    if name == "spejbl":  # all six pose components of both targets
        assert np.abs(R - R_des).max() < 1e-11 and np.abs(F - foot_des).max() < 1e-11


def test_parameter_count_is_the_papers():
    assert HalfStepProblem(get_robot("spejbl"), ProblemSettings()).n_params == 43  # 24 + 12 + 7
    assert layout(get_robot("spejbl")).names == ("x_h", "y_h", "z_h", "theta_h", "y_lf", "z_lf", "phi_lf")


# ---------------------------------------------------------------- the half-step problem
@pytest.mark.parametrize("name", ["spejbl", "planar7", "dany_walker"])
def test_half_step_is_cyclic_by_construction(name):
    """For any parameters: q(Ts) = E q(0) (eq 23) and E qd+ of the impact at Ts is qd(0) (eq 24)."""
    robot = get_robot(name)
    problem = HalfStepProblem(robot, ProblemSettings())
    rng = np.random.default_rng(3)
    P = problem.initial_guess() + 0.05 * problem.scales() * rng.normal(size=(4, problem.n_params))
    Ts = problem.settings.step_duration
    ev = problem.evaluate(P, times=np.array([0.0, Ts]))
    E = robot.leg_exchange
    q0, qT, qd0, qdT = ev.q[0], ev.q[1], ev.qd[0], ev.qd[1]
    assert np.abs(qT - q0 @ E.T).max() <= 1e-12
    after = impact(robot, qT, qdT)
    assert np.abs(after.qd_plus - qd0).max() <= 1e-10
    assert np.abs(after.q_plus - q0).max() <= 1e-12


def test_cost_is_the_integral_of_the_torque_norm_per_step_length():
    robot = get_robot("spejbl")
    problem = HalfStepProblem(robot, ProblemSettings())
    P = problem.initial_guess()
    ev = problem.evaluate(P)
    tau, _ = inverse_dynamics(robot, ev.q[:, 0], ev.qd[:, 0], ev.qdd[:, 0])
    integral = np.trapezoid(np.sum(tau ** 2, axis=1), ev.times)
    # d: half the stride, from the footprints: right -> left at landing, then left -> right by symmetry
    stride = swing_foot_pose(robot, ev.q_T[0]) @ np.linalg.inv(swing_foot_pose(robot, ev.q0[0]))
    d = np.hypot(stride[1, 3], stride[2, 3]) / 2
    assert ev.cost[0] == pytest.approx(integral / d, rel=1e-12)
    assert ev.step_length[0] == pytest.approx(d, rel=1e-12)


def test_bad_requests_raise_value_errors():
    with pytest.raises(ValueError, match="step_duration"):
        optimize_gait("spejbl", step_duration=0.0)
    with pytest.raises(ValueError, match="speed"):
        optimize_gait("spejbl", speed=-0.2)
    with pytest.raises(ValueError, match="samples"):
        optimize_gait("spejbl", samples=10)
    with pytest.raises(ValueError, match="initial"):
        optimize_gait("spejbl", initial=np.zeros(3))


@pytest.mark.parametrize("request_kwargs, must_name", [({"speed": 1.5}, "speed"), ({"step_duration": 0.05}, "torque")])
def test_infeasible_request_raises_a_typed_error_naming_the_constraints(request_kwargs, must_name):
    solver = SolverSettings(max_iterations=60, verbose=False)
    with pytest.raises(InfeasibleGaitError) as info:
        optimize_gait("spejbl", solver=solver, restarts=0, **request_kwargs)
    err = info.value
    names = [v[0] for v in err.violations]
    assert must_name in names
    assert must_name in str(err)
    assert all(worst != 0 for _, worst, _ in err.violations)


# ---------------------------------------------------------------- the SPEJBL optimum (section 6)
def test_spejbl_optimum_is_feasible_on_an_independent_dense_check(spejbl_gait):
    """Every constraint of section 3.2, recomputed from the gait's public interface on 10x the grid."""
    gait, robot = spejbl_gait, get_robot("spejbl")
    Ts = gait.single_support_duration
    t = np.linspace(0.0, Ts, 10 * gait.settings.samples)
    q, qd, qdd = gait.half_step(t)
    tau, wrench = inverse_dynamics(robot, q, qd, qdd)
    assert np.abs(tau).max(axis=0) @ np.ones(12) > 0
    assert np.all(np.abs(tau) <= robot.torque_limits + 1e-9)  # eq 25
    assert np.all(np.abs(qd) <= robot.velocity_limits + 1e-9)  # eq 26
    assert np.all(q >= robot.lower_limits - 1e-9) and np.all(q <= robot.upper_limits + 1e-9)  # eq 27
    assert np.all(wrench[:, 0] > 0)  # eq 34
    assert np.all(friction_ratio(robot, wrench) <= robot.friction_coefficient + 1e-9)  # eq 32
    assert np.all(support_margin(robot, zmp(robot, wrench)) >= -1e-9)  # eqs 36-37
    F = swing_foot_pose(robot, q)
    corners = np.einsum("kab,cb->kca", F[:, :3, :3], robot.sole_corners()) + F[:, None, :3, 3]
    assert corners[1:-1, :, 0].min() >= -1e-9  # swing sole above the ground
    assert corners[:, :, 1].max() <= -robot.foot_width / 2  # eq 31: clear of the stance sole
    after = impact(robot, q[-1], qd[-1])
    assert bool(after.takeoff_valid) and bool(after.in_friction_cone)  # section 2.4, eqs 33, 35
    assert after.impulse[0] >= 0
    assert min(gait.constraint_margins.values()) >= -gait.solver.check_tolerance


def test_spejbl_optimum_is_cyclic(spejbl_gait):
    gait, robot = spejbl_gait, get_robot("spejbl")
    Ts = gait.single_support_duration
    q_end, qd_end, _ = gait.half_step(np.array(Ts))
    q_start, qd_start, _ = gait.half_step(np.array(0.0))
    after = impact(robot, q_end, qd_end)
    assert np.linalg.norm(after.q_plus - q_start) <= 1e-8
    assert np.linalg.norm(after.qd_plus - qd_start) <= 1e-8


def test_spejbl_optimum_figures(spejbl_gait):
    """Section 6 figures of our model: a forward step, weight carried, CoP inside; printed for the note."""
    gait, robot = spejbl_gait, get_robot("spejbl")
    s = gait.summary()
    print({k: v for k, v in s.items() if k != "solver"})
    assert 0.05 < gait.step_length < 0.3 and gait.speed == pytest.approx(gait.step_length / 0.58)
    # the mean normal reaction is the weight less the share the landing impulse carries
    impulse = impact(robot, *gait.half_step(np.array(0.58))[:2]).impulse[0]
    assert s["mean_normal_force_N"] * 0.58 + impulse == pytest.approx(s["weight_N"] * 0.58, rel=2e-3)
    assert s["min_cop_margin_m"] >= 0.0


def test_gait_interface_is_periodic_and_mirrored(spejbl_gait):
    gait, robot = spejbl_gait, get_robot("spejbl")
    Ts, E = gait.half_period, robot.leg_exchange
    assert gait.period == pytest.approx(2 * Ts)
    t = np.array([0.1, 0.1 + Ts, 0.1 + 2 * Ts, 0.1 + 5 * Ts])
    q, qd, _ = gait.sample(t)
    assert list(gait.stance_leg(t)) == [RIGHT, LEFT, RIGHT, LEFT]
    assert np.allclose(q[2], q[0], atol=1e-12) and np.allclose(q[1], E @ q[0], atol=1e-12)
    assert np.allclose(q[3], q[1], atol=1e-12)
    # positions are continuous across the impacts, velocities jump as the impact map says
    eps = 1e-7
    q_a, qd_a, _ = gait.sample(np.array([Ts - eps]))
    q_b, qd_b, _ = gait.sample(np.array([Ts + eps]))
    assert np.abs(q_a - q_b).max() < 1e-5
    after = impact(robot, gait.end_configuration(), gait.half_step(np.array(Ts))[1])
    assert np.abs(qd_b[0] - after.velocity_plus[6:]).max() < 1e-4
    # torques in physical order follow E
    assert np.allclose(gait.torques(t[1:2])[0], E @ gait.torques(t[:1])[0], atol=1e-10)


def test_root_pose_keeps_the_stance_foot_on_its_footprint(spejbl_gait):
    gait, robot = spejbl_gait, get_robot("spejbl")
    Ts = gait.half_period
    # during left stance the left foot's world pose, from the root pose and FK, is the left footprint
    for t in (Ts + 0.05, Ts + 0.3, 3 * Ts + 0.2):
        q, _, _ = gait.sample(np.array([t]))
        root = gait.root_pose(np.array([t]))[0]
        left = root @ forward_kinematics(robot, q[0])[-1] @ robot.swing_foot_frame
        k = int(t // Ts)
        assert np.abs(left - gait.footprint(k)).max() < 1e-9
    # the root (right foot) does not jump at the impact
    before, after = gait.root_pose(np.array([Ts - 1e-9, Ts + 1e-9]))
    assert np.abs(before - after).max() < 1e-6
    # footprints: each foot advances by a stride of 2 d straight along the world x axis per cycle,
    # without turning, and the feet alternate sides
    for k in range(2):
        a, b = gait.footprint(k), gait.footprint(k + 2)
        assert np.allclose(b[:3, :3], a[:3, :3], atol=1e-9)
        assert np.allclose(b[:3, 3] - a[:3, 3], [2 * gait.step_length, 0.0, 0.0], atol=1e-9)
    ys = [gait.footprint(k)[1, 3] for k in range(2)]
    assert ys[1] > ys[0]


def test_save_and_load_round_trip(spejbl_gait, tmp_path):
    path = tmp_path / "spejbl.npz"
    spejbl_gait.save(path)
    loaded = OptimalGait.load(path)
    t = np.linspace(0, 2 * spejbl_gait.period, 37)
    for a, b in zip(spejbl_gait.sample(t), loaded.sample(t)):
        assert np.array_equal(a, b)
    assert loaded.cost == spejbl_gait.cost
    assert loaded.settings == spejbl_gait.settings and loaded.report.iterations == spejbl_gait.report.iterations


def test_load_rejects_other_files(spejbl_gait, tmp_path):
    import json

    path = tmp_path / "bad.npz"
    spejbl_gait.save(path)
    with np.load(path) as data:
        meta = json.loads(str(data["meta"]))
        params = data["parameters"]
    meta["robot_parameters"]["thigh_mass"] = 0.5
    with open(path, "wb") as fh:
        np.savez(fh, parameters=params, meta=np.array(json.dumps(meta)))
    with pytest.raises(ValueError, match="another description"):
        OptimalGait.load(path)
    meta["version"] = 99
    with open(path, "wb") as fh:
        np.savez(fh, parameters=params, meta=np.array(json.dumps(meta)))
    with pytest.raises(ValueError, match="version"):
        OptimalGait.load(path)


@pytest.mark.slow
def test_spejbl_optimum_is_locally_optimal(spejbl_gait):
    """5 re-solves from randomly perturbed optimal parameters never end more than 1% below J_r."""
    problem = spejbl_gait.problem
    rng = np.random.default_rng(5)
    for _ in range(5):
        P = spejbl_gait.parameters + 0.05 * problem.scales() * rng.normal(size=problem.n_params)
        other = optimize_gait("spejbl", initial=P, solver=SolverSettings(verbose=False))
        assert other.cost >= 0.99 * spejbl_gait.cost


@pytest.mark.slow
@pytest.mark.parametrize("name", ["dany_walker", "planar7"])
def test_other_robots_get_an_optimal_gait(name):
    gait = optimize_gait(name, solver=SolverSettings(verbose=False))
    assert min(gait.constraint_margins.values()) >= -gait.solver.check_tolerance
    assert gait.step_length > 0
