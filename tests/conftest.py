import os

# MuJoCo reads its OpenGL platform at its first import: headless EGL, whichever test imports it first
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from reference.robots import ROBOT_NAMES, get_robot  # noqa: E402


@pytest.fixture(params=ROBOT_NAMES)
def robot(request):
    return get_robot(request.param)


def random_configurations(robot, count, seed=0, margin=0.0):
    """``count`` uniformly random configurations within the joint limits (shrunk by ``margin`` rad)."""
    rng = np.random.default_rng(seed)
    lo = robot.lower_limits + margin
    hi = robot.upper_limits - margin
    return rng.uniform(lo, hi, size=(count, robot.n_joints))


@pytest.fixture(scope="session")
def spejbl_gait():
    """The optimal SPEJBL gait of section 6 (Ts = 0.58 s), solved once per test session (~25 s)."""
    from reference.optimal import SolverSettings, optimize_gait

    return optimize_gait("spejbl", step_duration=0.58, solver=SolverSettings(verbose=False))
