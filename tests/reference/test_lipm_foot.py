"""Swing-ankle trajectories of cases 1 to 4 (Al-Shuka et al. section 1.1.2): every boundary, via-point
and blending condition of eqs 1-22 to 1-28 and 1-38 to 1-43 to 1e-9; for cases 3 and 4 the geometry of
the turning feet (toe, heel fixed), the arcs meeting the swing splines, finite differences."""
import numpy as np
import pytest

from reference.lipm.foot import (
    FRONT,
    REAR,
    SWING,
    fit_piecewise,
    foot_angle_case_3,
    foot_angle_case_4,
    foot_trajectory,
    phase_times,
    swing_ankle_case_1,
    swing_ankle_case_2,
)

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


# cases 3 and 4: planar7's foot (reference/robots/planar7.py), toe-off 17 deg, heel strike 14 deg
L7A, L7B, Q_P, Q_H, Y_OBS_34 = 0.206, 0.060, np.pi - 0.3, np.pi + 0.25, 0.10
ARGS = dict(S=S, x_obs=X_OBS, y_obs=Y_OBS_34, Td=TD, Tm=TM, Ts=TS, l7a=L7A, l7b=L7B, q_p=Q_P, q_h=Q_H)
CASES = [(case, pattern) for case in (3, 4) for pattern in (2, 3)]


def _u(q):
    return np.stack([np.cos(q), np.sin(q)], axis=-1)


def _n(q):
    return np.stack([-np.sin(q), np.cos(q)], axis=-1)


def test_phase_times_of_patterns_2_and_3():
    assert phase_times(TD, TS, 2) == (0.0, TD, TD + TS, 2 * TD + TS)
    assert phase_times(TD, TS, 3) == (0.0, TD / 2, TD / 2 + TS, TD + TS)


def test_case_3_angle_meets_eqs_1_38_to_1_41():
    times = phase_times(TD, TS)
    t1, t2, t4, t5 = times
    q = foot_angle_case_3(times, Q_P, Q_H)
    t4p, q_bar = (t4 + t5) / 2, (Q_H + np.pi) / 2  # Remark 1-7, our defaults
    assert np.allclose(q.knots, [t1, t2, t4, t4p, t5]) and all(len(b) == 5 for b in q.coefficients)  # 4-4, 4-4
    for piece, t, value in ((0, t1, np.pi), (0, t2, Q_P), (1, t2, Q_P), (1, t4, Q_H), (2, t4, Q_H), (2, t4p, q_bar),
                            (3, t4p, q_bar), (3, t5, np.pi)):
        assert abs(q.at(piece, t) - value) <= 1e-9
    for order in (1, 2):
        for piece, t in ((0, t1), (1, t4), (2, t4), (3, t5)):
            assert abs(q.at(piece, t, order)) <= 1e-9  # at rest at t1, heel strike t4 and t5
        assert abs(q.at(0, t2, order) - q.at(1, t2, order)) <= 1e-9  # blends
        assert abs(q.at(2, t4p, order) - q.at(3, t4p, order)) <= 1e-9
    q = foot_angle_case_3(times, Q_P, Q_H, q_bar=np.pi + 0.1, t4p=t4 + 0.03)
    assert abs(q.at(2, t4 + 0.03) - np.pi - 0.1) <= 1e-9 and abs(q.at(3, t4 + 0.03) - np.pi - 0.1) <= 1e-9


def test_case_4_angle_meets_eqs_1_42_1_43():
    t1, t2, t4, t5 = times = phase_times(TD, TS, 3)
    q = foot_angle_case_4(times, Q_P, Q_H)
    assert [len(b) for b in q.coefficients] == [5, 4, 5]  # 4-3-4
    for piece, t, value in ((0, t1, np.pi), (0, t2, Q_P), (1, t2, Q_P), (1, t4, Q_H), (2, t4, Q_H), (2, t5, np.pi)):
        assert abs(q.at(piece, t) - value) <= 1e-9
    for order in (1, 2):
        assert abs(q.at(0, t1, order)) <= 1e-9 and abs(q.at(2, t5, order)) <= 1e-9
        for piece, t in ((0, t2), (1, t4)):
            assert abs(q.at(piece, t, order) - q.at(piece + 1, t, order)) <= 1e-9


def test_case_4_strikes_the_heel_turning_case_3_at_rest():
    for case in (3, 4):
        f = foot_trajectory(case, **ARGS)
        t4 = f.times[3]
        qd, vd = abs(f.angle(t4, 1)), np.linalg.norm(f.ankle(t4, 1))
        if case == 3:
            assert qd <= 1e-9 and vd <= 1e-9
        else:
            assert qd > 0.5 and vd > 0.02  # the angle's velocity is free at t4: an impact


@pytest.mark.parametrize("case, pattern", CASES)
def test_toe_then_heel_stay_on_the_ground(case, pattern):
    f = foot_trajectory(case, **ARGS, pattern=pattern)
    t1, t2, t3, t4, t5 = f.times
    rear, front = np.linspace(t1, t2, 200), np.linspace(t4, t5, 200)
    assert np.all(f.phase(rear[:-1]) == REAR) and np.all(f.phase(front) == FRONT)
    assert np.abs(f.toe(rear) - [f.toe_pivot, 0.0]).max() <= 1e-12
    assert np.abs(f.heel(front) - [f.heel_pivot, 0.0]).max() <= 1e-12
    # the ankle on circles of radius l7a about the toe, l7b about the heel; the foot is rigid
    assert np.abs(np.linalg.norm(f.ankle(rear) - [f.toe_pivot, 0.0], axis=-1) - L7A).max() <= 1e-12
    assert np.abs(np.linalg.norm(f.ankle(front) - [f.heel_pivot, 0.0], axis=-1) - L7B).max() <= 1e-12
    t = np.linspace(t1, t5, 500)
    assert np.abs(np.linalg.norm(f.heel(t) - f.toe(t), axis=-1) - (L7A + L7B)).max() <= 1e-12
    # flat at the ends, ankle from (-S, 0) to (S, 0); heel up while the rear foot turns, toe up at landing
    assert np.abs(f.ankle(t1) - [-S, 0.0]).max() <= 1e-12 and np.abs(f.ankle(t5) - [S, 0.0]).max() <= 1e-12
    assert np.abs(f.heel(t1)[1]) <= 1e-12 and np.abs(f.toe(t5)[1]) <= 1e-12
    assert np.all(f.heel(rear[1:])[:, 1] > 0) and np.all(f.toe(front[:-1])[:, 1] > 0)
    assert abs(f.angle(t2) - Q_P) <= 1e-9 and abs(f.angle(t4) - Q_H) <= 1e-9


@pytest.mark.parametrize("case, pattern", CASES)
def test_arcs_meet_the_swing_splines_to_the_second_derivative(case, pattern):
    f = foot_trajectory(case, **ARGS, pattern=pattern)
    t2, t3, t4 = f.times[1:4]
    for t, pivot, radius in ((t2, (f.toe_pivot, 0.0), L7A), (t4, (f.heel_pivot, 0.0), -L7B)):
        q, qd, qdd = (f.q7(np.array(t), k) for k in range(3))
        arc = (pivot + radius * _u(q), radius * _n(q) * qd, radius * (_n(q) * qdd - _u(q) * qd ** 2))
        piece = 0 if t == t2 else 1
        for k in range(3):
            spline = np.array([f.x_swing.at(piece, t, k), f.y_swing.at(piece, t, k)])
            assert np.abs(spline - arc[k]).max() <= 1e-9
            # and the trajectory itself is continuous across the switch
            assert np.abs(f.ankle(t - 1e-9, k) - f.ankle(t + 1e-9, k)).max() <= 1e-5 * 10 ** k
    for spline, via in ((f.x_swing, X_OBS), (f.y_swing, Y_OBS_34)):  # eq 1-33: 4-4, via-point, blends
        assert all(len(b) == 5 for b in spline.coefficients)
        for k in range(3):
            assert abs(spline.at(0, t3, k) - spline.at(1, t3, k)) <= 1e-9
        assert abs(spline.at(0, t3) - via) <= 1e-9
    assert f.phase(t3) == SWING and np.abs(f.ankle(t3) - [X_OBS, Y_OBS_34]).max() <= 1e-9


@pytest.mark.parametrize("case, pattern", CASES)
def test_velocity_and_acceleration_match_finite_differences(case, pattern):
    f = foot_trajectory(case, **ARGS, pattern=pattern)
    t1, t2, t3, t4, t5 = f.times
    h = 1e-6
    for a, b in ((t1, t2), (t2, t4), (t4, t5)):  # each phase, away from its ends by h
        t = np.linspace(a + 2 * h, b - 2 * h, 200)
        assert np.allclose((f.ankle(t + h) - f.ankle(t - h)) / (2 * h), f.ankle(t, 1), rtol=0, atol=1e-6)
        assert np.allclose((f.ankle(t + h, 1) - f.ankle(t - h, 1)) / (2 * h), f.ankle(t, 2), rtol=0, atol=1e-4)
        assert np.allclose((f.angle(t + h) - f.angle(t - h)) / (2 * h), f.angle(t, 1), rtol=0, atol=1e-6)


def test_evaluation_is_vectorised():
    f = foot_trajectory(3, **ARGS)
    t = np.linspace(0.0, f.times[-1], 12).reshape(3, 4)
    assert f.ankle(t).shape == (3, 4, 2) and f.toe(t).shape == (3, 4, 2) and f.phase(t).shape == (3, 4)
    assert np.allclose(f.ankle(t).reshape(-1, 2), [f.ankle(s) for s in t.ravel()])


@pytest.mark.parametrize("change, name", [
    (dict(case=2), "case"), (dict(pattern=1), "pattern"), (dict(Td=-0.1), "Td"), (dict(Ts=0.0), "Ts"),
    (dict(Tm=TS), "Tm"), (dict(x_obs=S), "x_obs"), (dict(y_obs=0.0), "y_obs"), (dict(l7a=0.0), "l7a"),
    (dict(l7b=np.nan), "l7b"), (dict(q_p=np.pi + 0.1), "q_p"), (dict(q_p=1.5), "q_p"), (dict(q_h=np.pi - 0.1), "q_h"),
    (dict(q_h=4.8), "q_h"), (dict(S=0.1), "S"), (dict(t4p=0.6), "t4p"), (dict(t4p=0.8), "t4p"),
    (dict(q_bar=5.0), "q_bar"), (dict(case=4, q_bar=3.2), "q_bar"),
])
def test_bad_rotating_foot_arguments_name_themselves(change, name):
    with pytest.raises(ValueError, match=name):
        foot_trajectory(**{**ARGS, "case": 3, **change})


def test_bad_times_name_themselves():
    f = foot_trajectory(4, **ARGS)
    with pytest.raises(ValueError, match="t must lie"):
        f.ankle(f.times[-1] + 0.01)
    with pytest.raises(ValueError, match="derivative"):
        f.ankle(0.1, 3)
    with pytest.raises(ValueError, match="times"):
        foot_angle_case_4((0.0, 0.2, 0.1, 0.5), Q_P, Q_H)
