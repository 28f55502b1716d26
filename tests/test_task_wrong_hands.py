"""The issue's two wrong hands are turned away before any physics, for what they lack: the
wing-screw finger from the egg (a rigid finger, where the machine spreads and closes two
knuckles) and the
egg hand from the scissors (no flexing joint but each finger's outermost, so no thumb that flexes
apart from its tip). The same checks let each task's own paper hand through, so the refusals
come from the hands, not from the checks."""

from __future__ import annotations

import re

import mujoco
import pytest

from handloom.sim.hand import SimHand
from handloom.tasks.controller import motors_of
from handloom.tasks.hand_model import HandFiles
from handloom.tasks.registry import task
from handloom.tasks.sim_hand import TaskSimHand
from handloom.tasks.tactile import patches
from handloom.tasks.trial import run_trial, unfit
from sim_hands import exported


def _hand(name: str) -> HandFiles:
    hand = exported(name)
    assert hand.mapping is not None
    return HandFiles(name, hand.xml, hand.mapping)


def _driven(hand: HandFiles) -> TaskSimHand:
    return TaskSimHand(SimHand(mujoco.MjModel.from_xml_path(str(hand.xml))))


def _fingers(hand: HandFiles) -> list[str]:
    return [p.name for p in patches(hand.sensor_map)]


@pytest.mark.parametrize(
    ("name", "wrong", "lacks"),
    [
        (
            "egg",
            "wing_screw",
            r"state zero moves the motor k3; it has none$",
        ),
        ("scissors", "egg", r"moves the flex_proximal motors; the hand has none"),
    ],
)
def test_the_wrong_hand_is_refused_for_what_it_lacks_and_its_own_hand_is_not(name, wrong, lacks):
    chosen = task(name)
    result = run_trial(chosen, _hand(wrong), seed=0)
    assert not result.verdict.success
    assert result.verdict.why.startswith("unfit hand: ")
    assert re.search(lacks, result.verdict.why), result.verdict.why
    assert result.ticks == [] and result.simulated_s == 0.0  # no physics ran
    assert result.failed_state is None  # refused before any state ran: none failed
    assert result.verdict.why == f"unfit hand: {result.refused}"
    summary = result.summary()
    assert summary["failed_state"] is None and summary["refused"] == result.refused
    assert summary["states"] == []
    own = _hand(name)
    assert unfit(chosen.machine(), _fingers(own), _driven(own)) is None


def test_the_egg_hand_flexes_only_at_its_fingertips_so_it_has_no_scissors_thumb():
    hand = _driven(_hand("egg"))
    flex = motors_of(hand, "flex")
    # its outer fingers flex (the inner two sweep in the palm's plane, to pinch): what it lacks
    # is a proximal flex joint
    assert len(flex) == 2
    assert motors_of(hand, "flex_distal") == flex and motors_of(hand, "flex_proximal") == []
    scissors = _driven(_hand("scissors"))
    assert motors_of(scissors, "flex_proximal")  # the paper's scissors hand: its thumb's joint
