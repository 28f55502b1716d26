"""The motions the video and the build's sheet show: a joint closes the way its flexor pulls, a
knuckle toward the other fingers, and closing the hand asks each motor what its pulling cable
loses between the rest pose and the closed pose (other joints' turns included)."""

from __future__ import annotations

import numpy as np
import pytest

from handloom.sim.hand import SimHand
from handloom.sim.motion import INSIDE, closing_end, motor_goal, motor_goals, pulling_cable
from handloom.sim.readout import NoiseModel
from sim_hands import exported


def _hand(name: str) -> SimHand:
    return SimHand.load(exported(name).xml, NoiseModel(enabled=False))


def test_fingers_close_the_flexors_way_and_knuckles_toward_the_other_fingers():
    hand = _hand("egg")
    for joint in ("j7", "j10", "j14", "j17"):
        high = hand.model.joint(joint).range[1]
        assert closing_end(hand, joint) == pytest.approx(high - INSIDE)  # flexion is positive
        assert hand.tendons[pulling_cable(hand, joint)] == f"{joint}-flexor"
    # the egg's knuckles: k3 carries the pair at −x, k5 the pair at +x; each closes toward
    # the other, which is the short side of its free range (the pairs meet there)
    k3, k5 = closing_end(hand, "k3"), closing_end(hand, "k5")
    assert k3 < 0 < k5
    assert k3 == pytest.approx(hand.model.joint("k3").range[0] + INSIDE)
    assert k5 == pytest.approx(hand.model.joint("k5").range[1] - INSIDE)


def test_closing_together_asks_for_what_the_other_joints_turns_change():
    """The scissors' thumb: j8's loop crosses j6's pin, so closing both asks j8's motor for
    more than closing j8 alone; j6's own loop crosses no other pin."""
    hand = _hand("scissors")
    rest = hand.data.qpos.copy()
    targets = {j: closing_end(hand, j) for j in ("j6", "j8")}
    together = motor_goals(hand, targets, rest)
    alone = {j: motor_goal(hand, j, a, rest) for j, a in targets.items()}
    assert together["j6"] == pytest.approx(alone["j6"], rel=1e-6)
    assert together["j8"] > 2 * alone["j8"] > 0
    # a motor's goal is its pulling cable's loss over the spool's radius: for a small turn,
    # r·θ = the cable's moment arm × the turn (a bowstrung span's arm grows farther on)
    r = 1 / float(hand.model.actuator_gear[hand.model.actuator("motor-j13").id, 0])
    motor = next(m for m in exported("scissors").model.motors if m.joint == "j13")
    small = motor_goal(hand, "j13", 0.05, rest)
    assert small * r == pytest.approx(motor.moment_arm * 0.05, rel=0.05)
    assert np.isfinite(list(together.values())).all()
