"""One unit through the hand's interface: goals, ranges and present positions are joint angles,
converted to the motors' angles through the hand's cable model; measured in MuJoCo on every
paper hand's motors."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from handloom.sim.cable_map import CableMap
from handloom.sim.hand import SimHand
from handloom.sim.hardware import MOTOR
from handloom.sim.readout import NoiseModel
from handloom.tasks.controller import AT_END, Controller
from handloom.tasks.hand_model import hand_files
from handloom.tasks.machine import parse_machine
from handloom.tasks.sim_hand import TaskSimHand
from handloom.tasks.tactile import Patch, TactileProcessor

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
HOLD_S = 1.5  # simulated seconds a goal is held before the joint is read
MOTORED = ("egg", "water_bottle", "scissors")  # the wing-screw hand has no joint to drive


@pytest.fixture(scope="module")
def hands(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("unit-hands")
    return {name: hand_files(EXAMPLES / f"{name}.json", out / name).xml for name in MOTORED}


def _at_ends(xml: Path, through_cables: bool) -> list[tuple[str, float, float, float]]:
    """Each motor's joint sent to each end of its range (every other joint's goal at rest),
    held HOLD_S: (motor, end, where the joint got, the range's width). ``through_cables``
    False sends the range's end to the motor as its own angle, as the old interface did."""
    model = mujoco.MjModel.from_xml_path(str(xml))
    hand = TaskSimHand(SimHand(model, NoiseModel(enabled=False)))
    out = []
    for motor in hand.motors:
        low, high = hand.motor_range(motor)
        for end in (high, low):
            mujoco.mj_resetData(model, hand.sim.data)
            goals = {m: 0.0 for m in hand.motors} | {motor: end}
            if through_cables:
                hand.set_motor_goals(goals)
            else:
                hand.sim.set_motor_goals(goals)
            hand.sim.step(HOLD_S)
            out.append((motor, end, hand.sim.joint_angles()[motor], high - low))
    return out


@pytest.mark.parametrize("name", MOTORED)
def test_a_joint_sent_to_its_range_end_gets_there_within_two_percent(hands, name):
    reached = _at_ends(hands[name], through_cables=True)
    assert reached
    off = [
        f"{motor} at {got:+.3f} for {end:+.3f} ({abs(got - end) / width:.1%} of its range)"
        for motor, end, got, width in reached
        if abs(got - end) > AT_END * width
    ]
    assert not off, f"{name}: " + "; ".join(off)


def test_the_old_interface_misses_the_ends(hands):
    """The check above fails on the old behaviour (the joint's angle sent as the motor's): the
    scissors' and the egg's motors stop well short of their ends."""
    for name in ("egg", "scissors"):
        reached = _at_ends(hands[name], through_cables=False)
        assert any(abs(got - end) > AT_END * width for _, end, got, width in reached), name


def test_the_goal_range_is_the_free_range_as_far_as_the_motors_can_hold_it(hands):
    model = mujoco.MjModel.from_xml_path(str(hands["egg"]))
    hand = TaskSimHand(SimHand(model))
    cables = CableMap(model)
    limit = float(model.actuator_forcerange[0, 1])
    assert limit == pytest.approx(MOTOR.torque_limit)
    narrowed = 0
    for i, motor in enumerate(hand.motors):
        low, high = hand.motor_range(motor)
        free_low, free_high = (float(v) for v in model.joint(motor).range)
        assert free_low <= low < high <= free_high
        for end, free in ((low, free_low), (high, free_high)):
            joints = np.zeros(len(hand.motors))
            joints[i] = end
            assert np.max(np.abs(cables.holding(joints)[1])) <= limit
            if abs(end - free) > 1e-6:  # cut short: at the free end the motors cannot hold it
                narrowed += 1
                joints[i] = free
                assert np.max(np.abs(cables.holding(joints)[1])) > 0.8 * limit
    # the knuckle k5 closing toward the palm stretches its fingers' whole loops (docs/simulation.md)
    assert narrowed >= 1


def test_the_cable_map_is_nonlinear_and_its_inverse_gives_the_joints_back(hands):
    model = mujoco.MjModel.from_xml_path(str(hands["scissors"]))
    cables = CableMap(model)
    i = cables.motors.index("j8")
    ratios = []
    for angle in (0.4, 0.8, 1.2):
        joints = np.zeros(len(cables.motors))
        joints[i] = angle
        motors = cables.motor_angles(joints)
        assert cables.joint_angles(motors) == pytest.approx(joints, abs=1e-4)
        ratios.append(angle / motors[i])
    assert max(ratios) - min(ratios) > 0.01, ratios  # a bowstrung span's arm changes


def test_present_position_and_current_are_what_the_motors_report(hands):
    model = mujoco.MjModel.from_xml_path(str(hands["egg"]))
    hand = TaskSimHand(SimHand(model, NoiseModel(enabled=False)))
    assert all(hand.present_current(m) == pytest.approx(MOTOR.standby_current, abs=0.05)
               for m in ("j14", "j17"))  # fmt: skip
    high = hand.motor_range("j7")[1]
    hand.set_motor_goals({"j7": 0.6 * high})
    hand.sim.step(1.0)
    assert hand.present_position("j7") == pytest.approx(0.6 * high, abs=0.02)
    assert hand.present_position("j7") == pytest.approx(hand.sim.joint_angles()["j7"], abs=0.02)
    # k5 toward the palm stretches its fingers' loops: its motor pulls hard to hold it
    k5_low = hand.motor_range("k5")[0]
    hand.set_motor_goals({"k5": k5_low})
    hand.sim.step(1.0)
    torque = abs(float(hand.sim.data.actuator_force[hand.motors.index("k5")]))
    current = hand.present_current("k5")
    assert current == pytest.approx(torque / MOTOR.torque_constant + MOTOR.standby_current)
    assert current > 0.5


class _LateHand:
    """A hand whose frames come at uneven times, to see what the ramps do with them."""

    def __init__(self) -> None:
        self.time, self.goals, self.motors = 0.0, {"j1": 0.0}, ["j1"]

    def motor_range(self, motor: str) -> tuple[float, float]:
        return (-1.0, 1.0)

    def motor_role(self, motor: str) -> str:
        return "flex"

    def motor_outermost(self, motor: str) -> bool:
        return True

    def outward(self, motor: str) -> float:
        return 1.0

    def set_motor_goals(self, goals: dict[str, float]) -> None:
        self.goals |= goals

    def present_position(self, motor: str) -> float:
        return self.goals[motor]

    def present_current(self, motor: str) -> float:
        return 0.0

    def tactile_frame(self) -> np.ndarray:
        return np.zeros((2, 2), dtype=np.uint16)

    def move_wrist(self, position: np.ndarray, quaternion: np.ndarray) -> None:
        pass

    def advance(self, seconds: float) -> None:
        self.time += seconds


MACHINE = """
task = "ramp"
description = "one ramp"
start = "go"
frame_rate_hz = 10.0
[thresholds]
[waypoints]
here = { position = [0.0, 0.0, 0.0] }
[states.go]
wrist = "here"
ramp = { j1 = 0.5 }
next = [{ to = "done", when = "motors_done" }]
[states.done]
end = "success"
"""


def test_ramps_move_by_the_measured_time_and_end_at_the_joints_end():
    from scipy.spatial.transform import Rotation

    hand = _LateHand()
    tactile = TactileProcessor((Patch("f", (0,), (0,)),), baseline_frames=1)
    machine = parse_machine(MACHINE, "ramp.toml")
    controller = Controller(machine, hand, tactile,  # type: ignore[arg-type]
                            lambda w: (np.zeros(3), Rotation.identity()))  # fmt: skip
    controller.tick(0.1)
    for late in (0.1, 0.25, 0.05):  # nominal 0.1 s a frame; the second frame is late
        hand.advance(late)
        before = controller.goals["j1"]
        controller.tick(0.1)
        assert controller.goals["j1"] - before == pytest.approx(0.5 * late)
    while controller.outcome is None and hand.time < 5:
        hand.advance(0.1)
        controller.tick(0.1)
    assert controller.outcome == "success"
    assert hand.goals["j1"] == pytest.approx(1.0)
