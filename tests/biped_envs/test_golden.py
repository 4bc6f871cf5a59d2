"""Behaviour unchanged where nothing was wrong: seeded rollouts of every env id x control mode x planner
(and a few non-default keyword sets) hash to the values recorded before a refactor: v1's before the
env split of issue 13, v2's before the randomisation, pushes and terrain of issue 14 (all of them off)
(``tests/golden.py``; ``python -m tests.golden --check [--version v2]`` prints them all). They are
replayed in the CPU-independent arithmetic they were recorded in (``tests.golden.PORTABLE``)."""
import json

import pytest

from tests.golden import CONTROLS, EXTRA, IDS, PATHS, PLANNERS, portable_hashes

pytestmark = pytest.mark.filterwarnings("ignore:.*is out of date")  # v1 on purpose

RECORDED = {v: json.loads(p.read_text(encoding="utf-8")) for v, p in PATHS.items()}
CASES = {f"{r}/{c}/{p}": (r, c, p, {}) for r in IDS for c in CONTROLS for p in PLANNERS} | EXTRA
REPLAYED: dict = {}
"""The replayed hashes per version (tests.golden.portable_hashes), made once."""


@pytest.mark.parametrize("version", sorted(PATHS))
def test_every_case_is_recorded(version):
    assert set(CASES) == set(RECORDED[version])


@pytest.mark.parametrize("version", sorted(PATHS))
@pytest.mark.parametrize("key", sorted(CASES))
def test_seeded_rollout_is_bit_identical_to_the_recorded_one(key, version):
    if version not in REPLAYED:  # every case of a version in one process of the recordings' arithmetic
        REPLAYED[version] = portable_hashes(version)
    assert REPLAYED[version][key] == RECORDED[version][key]
