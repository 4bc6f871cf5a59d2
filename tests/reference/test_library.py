"""The gait library: continuation over imposed speeds, infeasible speeds kept by name, one file that is
re-checked when loaded, and the Ray runner giving the serial result."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reference.optimal import OptimalGait, SolverSettings
from reference.optimal.library import CYCLIC_TOLERANCE, GaitLibrary, SerialRunner, build_library, continuation_chain

SHIPPED = Path(__file__).resolve().parents[2] / "biped_envs" / "assets" / "gaits" / "spejbl_optimal.npz"
SPEEDS = [0.24, 0.28]
QUIET = SolverSettings(verbose=False)


@pytest.fixture(scope="module")
def library():
    """SPEJBL at two speeds around its free optimum (0.26 m/s), from the shipped optimum."""
    return build_library("spejbl", speeds=SPEEDS, initial=OptimalGait.load(SHIPPED), solver=QUIET, verbose=False)


def test_library_gaits_impose_their_speeds_are_cyclic_and_feasible(library):
    assert np.allclose(library.speeds, SPEEDS) and not library.infeasible
    for point in library.points:
        gait = point.gait
        assert abs(gait.speed - point.speed) <= 1e-6 * point.speed  # the equality held
        assert library.cyclic_residual(gait) <= CYCLIC_TOLERANCE
        assert min(gait.constraint_margins.values()) >= -QUIET.check_tolerance
    assert library.check() == []
    # J_r has its minimum near the free optimum: both neighbours cost more (Fig. 8)
    assert all(p.cost > 4.6053 for p in library.points)
    assert library.nearest(0.3) is library.points[-1].gait


def test_a_library_file_round_trips_and_is_re_checked_when_loaded(library, tmp_path):
    path = tmp_path / "library.npz"
    library.save(path)
    loaded = GaitLibrary.load(path)
    assert np.array_equal(loaded.speeds, library.speeds)
    for a, b in zip(loaded.gaits, library.gaits):
        assert np.array_equal(a.parameters, b.parameters) and a.cost == b.cost
    # a tampered gait is refused by its speed
    with np.load(path) as data:
        meta, parameters = data["meta"], np.array(data["parameters"])
    parameters[1, 0] += 0.05
    bad = tmp_path / "tampered.npz"
    np.savez(bad, parameters=parameters, meta=meta)
    with pytest.raises(ValueError, match="0.28"):
        GaitLibrary.load(bad)


def test_an_infeasible_or_failing_speed_is_reported_by_name_and_the_chain_goes_on():
    """A speed far beyond the feasible ones keeps its violated constraints; a solve that raises is kept
    with its error; the speeds after them are still solved."""
    start = OptimalGait.load(SHIPPED).parameters
    solver = SolverSettings(verbose=False, max_iterations=60)
    points = continuation_chain("spejbl", 0.58, [1.2, -0.1, 0.27], start, solver, {}, restarts=0)
    too_fast, bad, fine = points
    assert not too_fast.feasible and "speed" in [v[0] for v in too_fast.violations]
    assert not bad.feasible and bad.violations[0][0] == "error" and "speed" in bad.violations[0][2]
    assert fine.feasible and abs(fine.gait.speed - 0.27) < 1e-6


def test_a_short_grid_is_refused_by_name():
    with pytest.raises(ValueError, match="count"):
        build_library("spejbl", count=5, runner=SerialRunner(), verbose=False)


def test_the_ray_runner_gives_the_serial_result_bit_for_bit(tmp_path):
    """The same library from a local Ray of 2 CPUs and from a serial run: the same parameters, bit for
    bit. (Both with one BLAS thread, as the Ray workers are given: a multi-threaded BLAS may sum in
    another order. The serial run is a subprocess for that.)"""
    import os
    import subprocess
    import sys

    pytest.importorskip("ray")
    from reference.optimal.parallel import RayRunner

    serial_path = tmp_path / "serial.npz"
    code = ("from reference.optimal import OptimalGait, SolverSettings; "
            "from reference.optimal.library import build_library; "
            f"build_library('spejbl', speeds={SPEEDS}, initial=OptimalGait.load({str(SHIPPED)!r}), "
            f"solver=SolverSettings(verbose=False), verbose=False).save({str(serial_path)!r})")
    subprocess.run([sys.executable, "-c", code], check=True, env={**os.environ, "OMP_NUM_THREADS": "1",
                                                                     "OPENBLAS_NUM_THREADS": "1"})
    serial = GaitLibrary.load(serial_path)
    runner = RayRunner(num_cpus=2, verbose=False)
    try:
        parallel = build_library("spejbl", speeds=SPEEDS, initial=OptimalGait.load(SHIPPED), solver=QUIET,
                                 runner=runner, verbose=False, transitions=False)
        assert len(parallel.gaits) == len(serial.gaits) == 2
        for a, b in zip(parallel.gaits, serial.gaits):
            assert np.array_equal(a.parameters, b.parameters)
        # a task that fails is reported with its speed, and the others come back
        points = runner.map(continuation_chain, [("spejbl", 0.58, [-0.1], None, QUIET, {}),
                                                 ("spejbl", 0.58, [0.27], serial.gaits[1].parameters, QUIET, {})])
        assert points[0][0].violations[0][0] == "error" and points[1][0].feasible
    finally:
        runner.shutdown()


def test_reference_imports_and_builds_without_ray():
    """Floor 1 never needs Ray: importing the library and the runners' module does not import it."""
    import subprocess
    import sys

    code = ("import sys, reference.optimal.library, reference.optimal.parallel; "
            "assert 'ray' not in sys.modules, 'ray was imported'")
    subprocess.run([sys.executable, "-c", code], check=True)
