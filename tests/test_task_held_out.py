"""The paper hands on their own tasks at held-out seeds (1000 and up: thresholds, waypoints and
scene ranges are tuned on seeds below 1000, never on these), whole trials, the scissors' too,
on the widened scenes of each task's ``[scene]`` table.

One trial a task: a trial is deterministic for its seed, so a second seed of the same task
would guard the same code again at the cost of another 5-15 s of the suite; the bottle's one
trial sorts a full and an empty bottle. The rates over 20 held-out seeds are measured by
``handloom task run TASK examples/HAND.json --trials 20 --seed 1000 --json`` and written in
docs/tasks.md; this test keeps the first of those seeds passing."""

from __future__ import annotations

from pathlib import Path

import pytest

from handloom.tasks.hand_model import hand_files
from handloom.tasks.registry import task
from handloom.tasks.scene import scene_ranges
from handloom.tasks.trial import run_trial

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
HELD_OUT = 1000


@pytest.mark.parametrize("name", ["egg", "wing_screw", "water_bottle", "scissors"])
def test_the_paper_hand_does_its_task_at_a_held_out_seed(name, tmp_path):
    hand = hand_files(EXAMPLES / f"{name}.json", tmp_path)
    result = run_trial(task(name), hand, HELD_OUT)
    assert result.verdict.success, result.verdict.why
    assert all(result.verdict.parts.values())
    ranges = scene_ranges(name)
    for key, value in result.values.items():
        if key in ranges:  # every draw within its stated range
            low, high = ranges[key]
            assert low <= value <= high, (key, value, ranges[key])
