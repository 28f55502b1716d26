"""The baselines every task's judge must fail, run for real: the task's machine on a hand that
feels nothing (``blind``: every frame its baseline) and on one whose motors never move
(``frozen``), through ``handloom task run --controller``; and the water bottle's rate for full
and empty bottles apart, so a hand that bins every bottle unfelt cannot hide behind the empties."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from handloom.cli import app
from handloom.sim.hand import SimHand
from handloom.sim.readout import NoiseModel
from handloom.tasks.baselines import BlindHand, FrozenHand
from handloom.tasks.hand_model import hand_files
from handloom.tasks.registry import task
from handloom.tasks.sim_hand import TaskSimHand
from handloom.tasks.trial import run_trial, trial_setup

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
runner = CliRunner()


@pytest.fixture(scope="module")
def egg_hand(tmp_path_factory):
    return hand_files(EXAMPLES / "egg.json", tmp_path_factory.mktemp("egg-hand"))


def _sim(hand) -> TaskSimHand:  # type: ignore[no-untyped-def]
    setup = trial_setup(task("egg"), hand, 0, task("egg").machine())
    return TaskSimHand(SimHand(setup.model, NoiseModel(seed=0)))


def test_a_blind_hand_reads_its_first_frame_forever_while_the_board_changes(egg_hand):
    sim = _sim(egg_hand)
    blind = BlindHand(sim)
    first = blind.tactile_frame()
    sim.advance(0.5)
    assert not np.array_equal(sim.tactile_frame(), first)  # the board's noise moves on
    assert np.array_equal(blind.tactile_frame(), first)


def test_a_frozen_hand_sends_no_goal(egg_hand):
    sim = _sim(egg_hand)
    frozen = FrozenHand(sim)
    motor = sim.motors[0]
    frozen.set_motor_goals({motor: 0.5})
    frozen.advance(0.5)
    assert abs(sim.sim.joint_angles()[motor]) < 0.02
    sim.set_motor_goals({motor: 0.5})  # the same goal sent by the hand itself moves it
    sim.advance(0.5)
    assert abs(sim.sim.joint_angles()[motor]) > 0.1


def test_the_blind_egg_hand_closes_on_until_it_crushes_the_egg(egg_hand):
    result = run_trial(task("egg"), egg_hand, 1000, controller="blind")
    assert not result.verdict.success
    assert result.failed_state == "close"
    assert "the egg broke" in result.verdict.why
    assert all(not t.p_max.any() for t in result.ticks)  # it never felt anything


def test_the_cli_runs_a_baseline_and_reports_the_bottles_apart():
    """Blind on the bottle: every bottle goes to the bin unfelt, so every empty one is sorted
    and no full one; each trial has one of each, so no trial succeeds, and the rates apart say
    why."""
    args = ["task", "run", "water_bottle", str(EXAMPLES / "water_bottle.json"), "--json",
            "--controller", "blind", "--trials", "2", "--seed", "1000"]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["controller"] == "blind"
    assert {v["controller"] for v in report["verdicts"]} == {"blind"}
    assert report["successes"] == 0
    assert report["full_bottles"] == {"trials": 2, "successes": 0, "rate": 0.0}
    assert report["empty_bottles"] == {"trials": 2, "successes": 2, "rate": 1.0}
    assert all("taken for empty" in v["why"] for v in report["verdicts"])


def test_an_unknown_controller_is_refused_before_any_work():
    result = runner.invoke(app, ["task", "run", "egg", str(EXAMPLES / "egg.json"),
                                 "--controller", "deaf"])  # fmt: skip
    assert result.exit_code != 0
    assert "--controller 'deaf'" in result.output and "blind, frozen" in result.output


def test_the_frozen_wing_screw_hand_never_turns_the_screw():
    """The wing-screw hand has no motor: the arm's turn screws the wing in, so the frozen
    baseline holds the wrist's turn too, and the screw stays where it started."""
    hand = hand_files(EXAMPLES / "wing_screw.json")
    result = run_trial(task("wing_screw"), hand, 1000, controller="frozen")
    assert not result.verdict.success, result.verdict.why
    turns = result.hand_pose[:, 3:]  # the hand's turn as it really was, every frame
    assert np.abs(turns @ turns[0]).min() > 0.995  # never turned (under 11°: the weld's give)
    screwed = run_trial(task("wing_screw"), hand, 1000)  # the same trial as the machine runs it
    assert np.abs(screwed.hand_pose[:, 3:] @ screwed.hand_pose[0, 3:]).min() < 0.9
