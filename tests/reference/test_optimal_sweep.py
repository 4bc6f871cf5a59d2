"""The speed sweep's continuation (Fig. 8): which warm starts it tries and which solve each speed keeps,
on a stand-in for the solver whose outcome depends on the start (the real solves are the slow tests')."""
from types import SimpleNamespace

import numpy as np

from reference.optimal import sweep
from reference.optimal.sweep import SweepPoint, speed_sweep


def _fake_solve(robot_name, step_duration, speed, initial, solver):
    """Started from the solution at speed u (``initial`` = [u]): fails more than 0.1 m/s away, and at 0.4
    m/s coming from below (a continuation step that lands badly); from below it costs 1 more, but at 0.3 m/s
    from above 2 more; at 0.2 m/s without the first-step box 0.5 less (a better optimum the box kept it
    from)."""
    u = float(initial[0])
    if abs(speed - u) > 0.1 + 1e-12 or (u < speed and abs(speed - 0.4) < 1e-12):
        return SweepPoint(float(speed), False, float("nan"), float("nan"), [("torque", -0.01)])
    cost = 10 * speed + (1.0 if u < speed else 0.0) + (2.0 if u > speed and speed == 0.3 else 0.0) \
        - (0.5 if solver.first_step_box is None and speed == 0.2 else 0.0)
    return SweepPoint(float(speed), True, cost, 0.1, [], np.array([speed]))


def test_a_chain_down_from_the_fastest_feasible_gait_rescues_the_speeds_the_upward_chain_lost(monkeypatch):
    monkeypatch.setattr(sweep, "_solve", _fake_solve)
    gait = SimpleNamespace(robot=SimpleNamespace(name="spejbl"), settings=SimpleNamespace(step_duration=0.58),
                           parameters=np.array([0.26]), speed=0.26)
    speeds = [0.2, 0.3, 0.4, 0.5]
    without = speed_sweep(gait, speeds, workers=1, polish=False)
    assert [p.feasible for p in without] == [True, True, False, False]  # the upward chain broke at 0.4
    top = SweepPoint(0.57, True, 5.7, 0.3, [], np.array([0.57]))
    with_top = speed_sweep(gait, speeds, workers=1, top=top, polish=False)
    assert [p.speed for p in with_top] == speeds and all(p.feasible for p in with_top)
    # each speed keeps its cheaper feasible solve: 0.3 from below (4.0), not from above (5.0, solved later);
    # 0.4 and 0.5 from above (feasible), not from below (infeasible, solved first)
    assert [round(p.cost, 9) for p in with_top] == [2.0, 4.0, 4.0, 5.0]
    infeasible_top = SweepPoint(0.57, False, float("nan"), float("nan"), [("torque", -1.0)], None)
    assert [p.feasible for p in speed_sweep(gait, speeds, workers=1, top=infeasible_top, polish=False)] == \
        [True, True, False, False]
    # polished: each feasible speed solved again unboxed from its neighbours, the cheaper kept (0.2 only)
    for workers in (1, 2):  # serially, and in the process pool (forked: the stand-in goes with it)
        polished = speed_sweep(gait, speeds, workers=workers, top=top)
        assert [round(p.cost, 9) for p in polished] == [1.5, 4.0, 4.0, 5.0]
