import pytest

from train.sweep import RunSpec, sweep

from .short_runs import PANEL, SHORT


@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory):
    """(sweep directory, run directory) of one short SPEJBL run with its short panel, once per test module
    (the modules that use it add to the run's panels)."""
    out = tmp_path_factory.mktemp("sweep")
    spec = RunSpec("spejbl", "optimal", 0, quick=True, overrides=SHORT, panel=PANEL)
    (status,) = sweep([spec], out, say=lambda *a, **k: None)
    assert status["state"] == "done", status.get("error")
    return out, out / spec.name
