"""The section-6 figures and the fig-8 sweep of the optimal gait."""
import json

import numpy as np
import pytest

from reference.optimal.figures import cost_against_speed, write_all
from reference.optimal.sweep import SweepPoint


def test_figures_3_to_7_are_written(spejbl_gait, tmp_path):
    import matplotlib.pyplot as plt

    paths = write_all(spejbl_gait, tmp_path)
    assert [p.name for p in paths] == ["fig3_half_step.png", "fig4_three_steps.png", "fig5_normal_reaction.png",
                                       "fig6_cop.png", "fig7_joint_angles.png"]
    for p in paths:
        image = plt.imread(p)
        assert image.shape[0] > 200 and image[..., :3].std() > 0.05  # a picture, not a blank page
    points = [SweepPoint(0.1, True, 20.0, 0.058), SweepPoint(0.2, True, 13.0, 0.116),
              SweepPoint(0.3, False, np.nan, np.nan)]
    cost_against_speed(points, spejbl_gait, tmp_path / "fig8.png", v_max=0.25)
    assert plt.imread(tmp_path / "fig8.png").shape[0] > 200


@pytest.mark.slow
def test_figure_8_trend_and_largest_speed(tmp_path):
    """J_r at the lowest speeds is above J_r at the middle speeds; the largest feasible speed is found
    and every swept speed is feasible (the command's own output)."""
    from reference.optimal.__main__ import main

    main(["--robot", "spejbl", "--out", str(tmp_path), "--sweep", "--speeds", "8"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    sweep = summary["sweep"]
    assert len(sweep) >= 8 and all(p["feasible"] for p in sweep)
    costs = [p["cost"] for p in sorted(sweep, key=lambda p: p["speed"])]
    assert costs[0] > costs[len(costs) // 2] and costs[1] > costs[len(costs) // 2]
    assert summary["v_max"] > summary["gait"]["speed_m_per_s"]
    assert (tmp_path / "fig8_cost_vs_speed.png").stat().st_size > 0
