"""The LIPM/LPM planner (reference.lipm.plan): its reference-gait interface, bad parameters, the lateral
sway, and the ZMP compensation of Al-Shuka et al. (2019), Table 1-2 and Fig. 1-14."""
import numpy as np
import pytest

from reference.errors import InfeasibleGaitError
from reference.lipm import LipmGait, plan
from reference.lipm.compensation import compensate, zmp_check
from reference.sway import lateral_sway

TABLE_1_2 = dict(H=0.88, double_support=0.125, single_support=0.5)
"""Table 1-2, before compensation (its rho follows from eq 1-16: 0.7575, the printed 0.5757 is not
consistent with T_d = 0.125 s)."""


@pytest.fixture(scope="module")
def compensated():
    return compensate("planar7", step_length=0.5, pattern=3, verbose=False, **TABLE_1_2)


def test_the_interface_and_the_timing(tmp_path):
    gait = plan("planar7")
    s = gait.settings
    assert gait.planner == "lipm"
    assert gait.half_period == pytest.approx(s.single_support + s.double_support)
    assert gait.speed == pytest.approx(s.step_length / gait.half_period)
    t = np.linspace(0.0, 2 * gait.period, 77)
    q, qd, qdd = gait.sample(t)
    assert q.shape == (77, 6) and np.all(np.isfinite(qdd))
    assert np.all(gait.in_double_support(np.array([0.0, 0.5 * s.double_support])))
    assert not gait.in_double_support(np.array([s.double_support + 0.01]))[0]
    path = tmp_path / "lipm.npz"
    gait.save(path)
    again = LipmGait.load(path)
    assert np.array_equal(again.sample(t)[0], q) and again.settings == gait.settings


@pytest.mark.parametrize("kwargs, name", [
    (dict(H=0.95), "H"),  # above planar7's straight-leg hip height 0.928 m
    (dict(double_support=0.0), "double_support"),
    (dict(double_support=-0.1), "double_support"),
    (dict(rho=1.2, double_support=None), "rho"),
    (dict(rho=0.0, double_support=None), "rho"),
    (dict(step_length=1.2), "step_length"),  # the legs cannot reach
    (dict(method=4), "method"),
    (dict(pattern=1, foot_case=3), "foot_case"),
    (dict(clearance=-0.01), "clearance"),
    (dict(speed=1.0), "unknown LIPM settings"),
])
def test_bad_parameters_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        plan("planar7", **kwargs)


def test_the_singular_knee_is_an_infeasible_gait_naming_the_constraint():
    with pytest.raises(InfeasibleGaitError, match="knee") as info:
        plan("planar7", H=0.90, step_length=0.5)
    assert info.value.violations[0][0] == "knee_singularity"


def test_lateral_sway_is_c2_over_the_walk_and_its_zmp_sits_on_the_stance_ankle():
    """The frontal-plane method 2 (reference.sway): C2 inside the half step and across the leg exchange
    (the next half step is the mirror image, y -> W - y), the pendulum ZMP at the stance ankle through
    single support and at the other ankle at the start of double support."""
    H, W, Ts, Td = 0.255, 0.13, 0.4, 0.18
    sway = lateral_sway(H, W, Ts, Td)
    y0, v0, a0 = (float(x) for x in sway.sample(np.array(0.0)))
    yT, vT, aT = (float(x) for x in sway.sample(np.array(Ts + Td)))
    assert yT == pytest.approx(W - y0, abs=1e-12)
    assert vT == pytest.approx(-v0, abs=1e-12) and aT == pytest.approx(-a0, abs=1e-9)
    eps = 1e-9
    below, above = (np.array(x) for x in zip(*(sway.sample(np.array([Td - eps, Td + eps])))))
    assert np.abs(below[0] - above[0]).max() < 1e-9 and abs(below[1] - above[1]) < 1e-7
    assert abs(below[2] - above[2]) < 1e-6
    single = np.linspace(Td, Td + Ts, 50)
    assert np.abs(sway.zmp(single)).max() < 1e-12
    assert sway.zmp(np.array(0.0)) == pytest.approx(W, abs=1e-12)
    # the ODE of the pendulums: y'' = g/H (y - p) in single support, -w_d^2 (y - W/2) in double support
    y, _, a = sway.sample(single)
    assert np.allclose(a, 9.81 / H * y, atol=1e-10)
    with pytest.raises(ValueError, match="Td"):
        lateral_sway(H, W, Ts, 0.0)


def test_compensation_reproduces_the_table_1_2_finding(compensated):
    """From Table 1-2's initial set the knee is singular (eq 1-45); the algorithm of Fig. 1-6 lowers H
    and lengthens the phases until the multibody ZMP stays in the support polygon (eq 1-46). Paper:
    H = 0.86 m, rho = 0.6203, T_d = 0.3 s, T_s = 1.2 s; ours is reported in the issue's note."""
    first = compensated.history[0]
    assert first[4] == "knee singular"
    assert compensated.check.inside
    assert compensated.check.worst > 0.0
    # the final set is one the planner accepts and whose ZMP check is re-computable
    again = zmp_check(compensated.gait)
    assert again.inside and again.worst == pytest.approx(compensated.check.worst)
    # ours, pinned (a regression check; the paper ends at 0.86 m, 0.3 s, 1.2 s with its own robot)
    s = compensated.gait.settings
    assert (s.H, s.double_support, s.single_support) == pytest.approx((0.86, 0.175, 0.7))
    assert s.rho == pytest.approx(0.7213, abs=1e-4)
    assert [row[4] for row in compensated.history] == ["knee singular"] * 2 + ["ZMP outside"] * 2 + ["inside"]


def test_pattern_3_keeps_the_zmp_inside_at_the_start_of_double_support_where_pattern_2_does_not(compensated):
    """Fig. 1-14: with the compensated parameters, pattern 2 (both feet turn at once) has its ZMP out of
    the polygon at the start of the double support — the rear foot instantly stands on its toe —
    while pattern 3 (the front foot turns flat first) keeps it inside."""
    s = compensated.gait.settings
    two = zmp_check(plan("planar7", H=s.H, step_length=s.step_length, single_support=s.single_support,
                         double_support=s.double_support, pattern=2, check_limits=False))
    three = compensated.check
    start = two.t_step < 0.25 * s.double_support
    assert two.margin[start].min() < -0.05
    assert three.margin[three.t_step < 0.25 * s.double_support].min() > 0.0


def test_compensation_says_when_it_cannot_converge():
    with pytest.raises(InfeasibleGaitError, match="did not converge"):
        compensate("planar7", step_length=0.5, pattern=2, verbose=False, max_iter=4, **TABLE_1_2)
