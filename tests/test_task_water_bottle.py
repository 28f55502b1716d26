"""The water-bottle task, run for real in MuJoCo on the paper's bottle hand: each trial hands
over a full and an empty bottle in a drawn order; the full one is weighed as full, poured and
given back, the empty one weighed as empty and dropped in the bin, a machine that mistakes one
for the other is failed by the judge, and a hand without the two lower fingers is turned away
with the reason."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from handloom.cli import app
from handloom.tasks.hand_model import hand_files
from handloom.tasks.machine import parse_machine, shipped_machine_text
from handloom.tasks.registry import task
from handloom.tasks.trial import run_trial

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
FULL_SEED, EMPTY_SEED = 2, 0  # the seeds' first bottles: full (993 g) and empty (28 g)
LOWER = ("lower-left", "lower-right")
runner = CliRunner()


@pytest.fixture(scope="module")
def bottle_hand(tmp_path_factory):
    return hand_files(EXAMPLES / "water_bottle.json", tmp_path_factory.mktemp("bottle-hand"))


def _machine_with_threshold(value: float):
    text = re.sub(r"(?m)^full = [\d.]+", f"full = {value}", shipped_machine_text("water_bottle"))
    return parse_machine(text, "test")


def _weighed(result) -> float:
    """The largest p_max of the lower fingers while the machine weighed the bottle."""
    lower = [result.fingers.index(name) for name in LOWER]
    readings = [t.p_max[lower].max() for t in result.ticks if t.state == "weigh"]
    assert readings, "the machine never weighed the bottle"
    return float(max(readings))


def test_a_full_bottle_is_weighed_as_full_poured_and_given_back_then_the_empty_one_binned(
    bottle_hand,
):
    result = run_trial(task("water_bottle"), bottle_hand, FULL_SEED)
    assert result.values["full"] == 1.0
    threshold = result.thresholds["full"]
    assert _weighed(result) >= threshold  # the tactile reading made the decision
    states = [s for _, s in result.transitions]
    assert "pour" in states and "to_bin" not in states
    assert states.index("give") < states.index("zero2") < states.index("to_bin2")
    assert result.verdict.success, result.verdict.why
    assert result.verdict.parts == {"full_bottle": True, "empty_bottle": True}
    assert "poured" in result.verdict.why and "handed back" in result.verdict.why
    # Given back: the first bottle is put aside by the person, up off the floor.
    assert result.object_pose[-1, 2] > 0.1


def test_an_empty_bottle_is_weighed_as_empty_and_lands_in_the_bin_then_the_full_one_poured(
    bottle_hand,
):
    result = run_trial(task("water_bottle"), bottle_hand, EMPTY_SEED)
    assert result.values["full"] == 0.0
    assert _weighed(result) < result.thresholds["full"]
    states = [s for _, s in result.transitions]
    assert "to_bin" in states and "pour" not in states
    assert states.index("come_back") < states.index("zero2") < states.index("pour2")
    assert result.verdict.success, result.verdict.why
    end = result.object_pose[-1, :3]
    assert end[2] < -0.3  # down in the bin, not on the hand
    assert np.hypot(end[0] - 0.45, end[1] + 0.08) < 0.17


def test_the_judge_fails_a_machine_that_takes_empty_for_full(bottle_hand):
    everything_is_full = _machine_with_threshold(0.0)
    result = run_trial(task("water_bottle"), bottle_hand, EMPTY_SEED, everything_is_full)
    assert "pour" in [s for _, s in result.transitions]  # the machine's mistake
    # Poured, the light bottle is either kept (taken for full) or thrown off: not in the bin.
    assert not result.verdict.success
    assert re.search(r"taken for full|fell outside the bin", result.verdict.why)


def test_the_judge_fails_a_machine_that_takes_full_for_empty(bottle_hand):
    nothing_is_full = _machine_with_threshold(1000.0)
    result = run_trial(task("water_bottle"), bottle_hand, FULL_SEED, nothing_is_full)
    assert not result.verdict.success
    assert "taken for empty" in result.verdict.why


def test_a_hand_without_the_two_lower_fingers_is_turned_away():
    """The wing-screw finger: one locked finger, no flexing motor, no lower fingers."""
    result = runner.invoke(app, ["task", "run", "water_bottle",
                                 str(EXAMPLES / "wing_screw.json"), "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    verdict = json.loads(result.stdout)["verdicts"][0]
    assert not verdict["success"]
    assert verdict["why"].startswith("unfit hand: state zero moves the flex motors")


def test_the_judge_sees_where_the_hand_really_was_not_the_pose_sent(bottle_hand):
    """The hand hangs on the arm by a weld: the judge's hand pose is the flange body's, read
    at the frame with the bottle's, while the pose sent to the arm runs ahead of it."""
    seen: list[np.ndarray] = []

    def follow(tick, data) -> None:
        body = data.model.body("flange").id
        seen.append(np.concatenate([data.xpos[body], data.xquat[body]]))

    result = run_trial(task("water_bottle"), bottle_hand, EMPTY_SEED, follow=follow)
    assert result.hand_pose.shape == (len(result.ticks), 7)
    np.testing.assert_allclose(result.hand_pose, np.array(seen))
    sent = np.array([t.flange for t in result.ticks])
    lead = np.linalg.norm(sent[:, :3] - result.hand_pose[:, :3], axis=1)
    assert lead.max() > 0.002, "the arm moved, so the pose sent was ahead of the hand"
    assert np.median(lead) < 0.001, "at rest the hand is where it was sent"
