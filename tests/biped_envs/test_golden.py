"""Behaviour unchanged where nothing was wrong: seeded rollouts of every env id x control mode x planner
(and a few non-default keyword sets) hash to the values recorded before the env refactor of issue 13
(``tests/golden.py``; ``python -m tests.golden --check`` prints them all)."""
import json

import pytest

from tests.golden import CONTROLS, EXTRA, IDS, PATH, PLANNERS, rollout_hash

RECORDED = json.loads(PATH.read_text(encoding="utf-8"))
CASES = {f"{r}/{c}/{p}": (r, c, p, {}) for r in IDS for c in CONTROLS for p in PLANNERS} | EXTRA


def test_every_case_is_recorded():
    assert set(CASES) == set(RECORDED)


@pytest.mark.parametrize("key", sorted(CASES))
def test_seeded_rollout_is_bit_identical_to_the_recorded_one(key):
    robot, control, planner, kwargs = CASES[key]
    assert rollout_hash(robot, control, planner, **kwargs) == RECORDED[key]
