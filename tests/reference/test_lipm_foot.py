"""Swing-ankle trajectories of cases 1 and 2 (Al-Shuka et al. section 1.1.2): every boundary, via-point
and blending condition of eqs 1-22 to 1-28 to 1e-9."""
import numpy as np
import pytest

from reference.lipm.foot import fit_piecewise, swing_ankle_case_1, swing_ankle_case_2

S, X_OBS, Y_OBS, TD, TM, TS = 0.25, 0.02, 0.06, 0.125, 0.22, 0.5
T1, T2, T3 = 0.0, TD + TM, TD + TS


def test_case_1_meets_its_ten_conditions_per_coordinate():
    x, y = swing_ankle_case_1(S, X_OBS, Y_OBS, TD, TM, TS)
    for f, (start, via, end) in ((x, (-S, X_OBS, S)), (y, (0.0, Y_OBS, 0.0))):
        assert len(f.coefficients) == 2 and all(len(b) == 5 for b in f.coefficients)  # 4-4
        assert abs(f.at(0, T1) - start) <= 1e-9 and abs(f.at(1, T3) - end) <= 1e-9
        assert abs(f.at(0, T2) - via) <= 1e-9 and abs(f.at(1, T2) - via) <= 1e-9
        for order in (1, 2):
            assert abs(f.at(0, T1, order)) <= 1e-9 and abs(f.at(1, T3, order)) <= 1e-9
            assert abs(f.at(0, T2, order) - f.at(1, T2, order)) <= 1e-9  # blending


def test_case_2_releases_the_x_via_point_and_lands_with_speed():
    x, y = swing_ankle_case_2(S, X_OBS, Y_OBS, TD, TM, TS)
    assert len(x.coefficients) == 1 and len(x.coefficients[0]) == 4  # one cubic (eq 1-27)
    assert abs(x.at(0, T1) + S) <= 1e-9 and abs(x.at(0, T3) - S) <= 1e-9
    assert abs(x.at(0, T1, 1)) <= 1e-9 and abs(x.at(0, T1, 2)) <= 1e-9
    assert x.at(0, T3, 1) > 0.1  # it lands moving: the impact case
    assert all(len(b) == 4 for b in y.coefficients)  # 3-3 (eq 1-28)
    assert abs(y.at(0, T1)) <= 1e-9 and abs(y.at(1, T3)) <= 1e-9
    assert abs(y.at(0, T2) - Y_OBS) <= 1e-9 and abs(y.at(1, T2) - Y_OBS) <= 1e-9
    for order in (1, 2):
        assert abs(y.at(0, T1, order)) <= 1e-9
        assert abs(y.at(0, T2, order) - y.at(1, T2, order)) <= 1e-9


def test_evaluation_matches_finite_differences():
    x, _ = swing_ankle_case_1(S, X_OBS, Y_OBS, TD, TM, TS)
    t = np.linspace(0.01, T3 - 0.01, 40)
    h = 1e-6
    assert np.allclose((x(t + h) - x(t - h)) / (2 * h), x(t, 1), atol=1e-6)
    assert np.allclose((x(t + h, 1) - x(t - h, 1)) / (2 * h), x(t, 2), atol=1e-4)


def test_bad_inputs_name_themselves():
    with pytest.raises(ValueError, match="x_obs"):
        swing_ankle_case_1(S, 0.3, Y_OBS, TD, TM, TS)
    with pytest.raises(ValueError, match="Tm"):
        swing_ankle_case_1(S, X_OBS, Y_OBS, TD, 0.6, TS)
    with pytest.raises(ValueError, match="Td"):
        swing_ankle_case_2(S, X_OBS, Y_OBS, 0.0, TM, TS)
    with pytest.raises(ValueError, match="do not determine"):
        fit_piecewise([0.0, 1.0], (3,), [(0, 0.0, 0, 0.0)])


def test_figures_command_writes_its_pictures(tmp_path):
    from reference.lipm.figures import main

    main(["--out", str(tmp_path)])
    for name in ("fig_1_7_cog_methods_2_3.png", "swing_ankle_cases_1_2.png"):
        assert (tmp_path / name).stat().st_size > 5000
