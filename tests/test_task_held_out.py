"""The paper hands on their own tasks at held-out seeds (1000 and up: thresholds, waypoints and
scene ranges are tuned on seeds below 1000, never on these), whole trials, the scissors' too,
on the widened scenes of each task's ``[scene]`` table.

The first three of the seeds the rates are measured on, each a scene drawn afresh (the object's
mass, friction and place, the noise, the pretension; the scissors' pair): the rates over 20
held-out seeds are measured by ``handloom task run TASK examples/HAND.json --trials 20 --seed
1000 --json`` and written in docs/tasks.md; this test keeps the first three passing. The
bottle's trial sorts a full and an empty bottle."""

from __future__ import annotations

from pathlib import Path

import pytest

from handloom.tasks.hand_model import hand_files
from handloom.tasks.registry import task
from handloom.tasks.scene import scene_ranges
from handloom.tasks.trial import run_trial

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
HELD_OUT = (1000, 1001, 1002)
TASKS = ("egg", "wing_screw", "water_bottle", "scissors")


@pytest.fixture(scope="module")
def hands(tmp_path_factory):
    """Each paper hand's simulation files, computed once for its three trials."""
    made = {}

    def hand(name: str):
        if name not in made:
            made[name] = hand_files(EXAMPLES / f"{name}.json", tmp_path_factory.mktemp(name))
        return made[name]

    return hand


@pytest.mark.parametrize("seed", HELD_OUT)
@pytest.mark.parametrize("name", TASKS)
def test_the_paper_hand_does_its_task_at_a_held_out_seed(name, seed, hands):
    result = run_trial(task(name), hands(name), seed)
    assert result.verdict.success, result.verdict.why
    assert all(result.verdict.parts.values())
    ranges = scene_ranges(name)
    for key, value in result.values.items():
        if key in ranges:  # every draw within its stated range
            low, high = ranges[key]
            assert low <= value <= high, (key, value, ranges[key])
