"""CoG motion with double support (Al-Shuka et al. 2019, section 1.1.1): methods 1-3 against each
other, C2 at every switch, eq 1-16 and the paper's rho, the pendulum ODEs integrated numerically."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reference.lipm import cog_trajectory, double_support_duration, eq_1_16, friction_satisfied, rho_for_double_support

H, S, TS, TD = 0.88, 0.5, 0.5, 0.125


@pytest.fixture(scope="module")
def rho():
    return rho_for_double_support(H, TS, TD)


def test_rho_consistent_with_eq_1_16_is_the_papers(rho):
    """With T_s = 0.5 s, T_d = 0.125 s and H = 0.88 m (Table 1-2's height), eq 1-16 gives rho = 0.75747:
    the paper's 0.7575 for cases 3 and 4. Its 0.7561 for cases 1 and 2 corresponds to H = 0.855 m (a
    hip lower by the flat-foot cases' geometry, we read); we report it, we do not force it."""
    assert rho == pytest.approx(0.7575, abs=5e-4)
    assert double_support_duration(H, rho, TS) == pytest.approx(TD, abs=1e-12)
    assert rho_for_double_support(0.855, TS, TD) == pytest.approx(0.7561, abs=5e-4)


def test_eq_1_16_as_printed_equals_the_closed_form(rho):
    c = cog_trajectory(H, S, rho, TS, 2)
    _, v0, _ = c.ssp(TS)
    assert eq_1_16(c.wd, -c.Sd, c.Sd, v0, v0) == pytest.approx(c.Td, rel=1e-12)


def test_friction_limit_eq_1_18(rho):
    assert friction_satisfied(rho, S, H, mu=0.5)  # rho S / 2H = 0.215
    assert not friction_satisfied(rho, 3.0, H, mu=0.5)  # a 3 m step needs mu >= 1.29


def test_methods_1_and_2_give_the_same_cog_motion(rho):
    t = np.linspace(0.0, 4.0, 4001)
    one, two = cog_trajectory(H, S, rho, TS, 1), cog_trajectory(H, S, rho, TS, 2)
    assert one.Td == two.Td
    for a, b in zip(one.sample(t), two.sample(t)):
        assert np.abs(a - b).max() <= 1e-9


@pytest.mark.parametrize("method", [1, 2, 3])
def test_every_switch_is_c2(rho, method):
    c = cog_trajectory(H, S, rho, TS, method)
    ssp_end, dsp_start = np.array(c.ssp(c.Ts)), np.array(c.dsp(0.0))
    dsp_end, ssp_start = np.array(c.dsp(c.Td)), np.array(c.ssp(0.0))
    # SSP -> DSP: positions about the stance foot and about the mid-point differ by S/2
    assert np.abs(ssp_end - dsp_start - [S / 2, 0, 0]).max() <= 1e-9
    # DSP -> next SSP: the mid-point is S/2 behind the next stance foot
    assert np.abs(dsp_end - ssp_start - [S / 2, 0, 0]).max() <= 1e-9
    # and the sampled walk is continuous across several steps
    T = c.step_duration
    for switch in (c.Ts, T, T + c.Ts, 2 * T):
        before = np.array(c.sample(np.array([switch - 1e-7])))[:, 0]
        after = np.array(c.sample(np.array([switch + 1e-7])))[:, 0]
        assert np.abs(after - before).max() <= 1e-5  # 2e-7 s of velocity, acceleration and jerk


def test_method_3_is_close_to_method_2(rho):
    """Method 3 (its T_d from the position condition) against method 2, over one step in the
    normalised phase: within 2 mm and 1 % of T_d (measured: 1.1 mm, 0.23 %)."""
    two, three = cog_trajectory(H, S, rho, TS, 2), cog_trajectory(H, S, rho, TS, 3)
    assert abs(three.Td - two.Td) <= 0.01 * two.Td
    s = np.linspace(0.0, 1.0, 501, endpoint=False)
    x2, x3 = two.sample(s * two.step_duration)[0], three.sample(s * three.step_duration)[0]
    assert np.abs(x2 - x3).max() <= 2e-3
    a3 = three.dsp(np.linspace(0, three.Td, 50))[2]
    a_ssp = three.ssp(np.linspace(0, TS, 50))[2]
    assert np.allclose(a3, -a_ssp, atol=1e-12)  # eq 1-19: the SSP's acceleration, negated (stretched)


def test_closed_forms_equal_the_integrated_pendulums(rho):
    """Integrate x'' = (g / H)(x - p) with the ZMP of each phase (p at the stance foot in SSP, p = c /
    (1 - rho) about the mid-point in DSP, eq 1-14) from the closed form's initial state."""
    c = cog_trajectory(H, S, rho, TS, 2)
    g = c.g

    def ssp(t, y):
        return [y[1], g / H * y[0]]

    def dsp(t, y):
        return [y[1], g / H * (y[0] - y[0] / (1.0 - rho))]

    x0, v0, _ = c.ssp(0.0)
    sol = solve_ivp(ssp, (0, TS), [x0, v0], rtol=1e-12, atol=1e-14, dense_output=True)
    t = np.linspace(0, TS, 50)
    assert np.abs(sol.sol(t)[0] - c.ssp(t)[0]).max() <= 1e-9
    xd, vd, _ = c.dsp(0.0)
    sol = solve_ivp(dsp, (0, c.Td), [xd, vd], rtol=1e-12, atol=1e-14, dense_output=True)
    t = np.linspace(0, c.Td, 50)
    assert np.abs(sol.sol(t)[0] - c.dsp(t)[0]).max() <= 1e-9
    # the ZMP: at the stance foot in single support
    steps = np.arange(3) * c.step_duration
    mid_ssp = steps + TS / 2
    assert np.abs(c.zmp(mid_ssp) - np.arange(3) * S).max() <= 1e-12


@pytest.mark.parametrize("kwargs, name", [({"H": -0.1}, "H"), ({"rho": 1.2}, "rho"), ({"rho": 0.0}, "rho"),
                                          ({"Ts": 0.0}, "Ts"), ({"S": -1}, "S")])
def test_bad_parameters_name_themselves(kwargs, name):
    args = {"H": H, "S": S, "rho": 0.7, "Ts": TS, **kwargs}
    with pytest.raises(ValueError, match=name):
        cog_trajectory(**args)


def test_bad_double_support_and_height():
    with pytest.raises(ValueError, match="Td"):
        rho_for_double_support(H, TS, 0.0)
    with pytest.raises(ValueError, match="leg length"):
        cog_trajectory(0.95, S, 0.7, TS, leg_length=0.9)
    with pytest.raises(ValueError, match="method"):
        cog_trajectory(H, S, 0.7, TS, method=4)
