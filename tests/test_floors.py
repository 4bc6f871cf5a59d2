"""The three floors of the house: no import runs upward, and reference stays numpy/scipy only."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {
    "reference": {"pybullet", "pybullet_data", "gymnasium", "gym", "torch", "stable_baselines3", "biped_envs", "train"},
    "biped_envs": {"torch", "stable_baselines3", "train"},
    "train": set(),
}


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split(".")[0]


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_no_upward_or_forbidden_import_in_source(package):
    files = sorted((ROOT / package).rglob("*.py"))
    assert files, package
    offenders = [(str(f.relative_to(ROOT)), m) for f in files for m in _imports(f) if m in FORBIDDEN[package]]
    assert offenders == []


def test_importing_reference_loads_no_simulator_or_learning_library():
    code = ("import sys, reference, reference.robots, reference.kinematics, reference.robots.urdf;"
            "import reference.dynamics, reference.optimal, reference.gait;"
            "from reference.robots import get_robot;"
            "[get_robot(n).urdf() for n in ('spejbl', 'planar7', 'dany_walker')];"
            "reference.dynamics.impact('spejbl', [0.0] * 12, [0.1] * 12);"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
            "{'pybullet', 'gymnasium', 'torch', 'stable_baselines3', 'biped_envs', 'train'});"
            "print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == ""
