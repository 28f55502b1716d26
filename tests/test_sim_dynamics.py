"""The simulated hand behaves as the built one would: still at rest, each motor turning its own
joint through its free range and back, the cables' moment arms the routed geometry's."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from handloom.sim.hand import SimHand
from handloom.sim.model import SimMotor
from handloom.sim.readout import NoiseModel
from sim_hands import HANDS, exported

STILL = 1e-3  # rad/s and rad: what "at rest" allows
OTHERS = 0.05  # rad: how far a joint may move while another joint's motor alone turns
REACH = 0.1  # rad: how close to an end of its free range a motor brings its joint
INSIDE = 0.01  # rad: aimed this far inside each end, so no motor pushes its joint on a stop


def _hand(name: str) -> SimHand:
    return SimHand.load(exported(name).xml, NoiseModel(enabled=False))


def moment_arms(hand: SimHand) -> dict[str, np.ndarray]:
    """∂(tendon length)/∂(joint angle) at the current pose, per hinge: each cable's arm, m."""
    m, d = hand.model, hand.data
    q0 = d.qpos.copy()
    mujoco.mj_forward(m, d)
    rest = d.ten_length.copy()
    out = {}
    for name in hand.joints:
        d.qpos[:] = q0
        d.qpos[m.joint(name).qposadr[0]] += 1e-6
        mujoco.mj_forward(m, d)
        out[name] = (d.ten_length - rest) / 1e-6
    d.qpos[:] = q0
    mujoco.mj_forward(m, d)
    return out


@pytest.mark.parametrize("name", HANDS)
def test_ten_seconds_at_rest_stay_finite_and_still(name):
    hand = _hand(name)
    hand.step(1.0)  # the cables' pretension settles the joints
    settled = hand.joint_angles()
    for _ in range(9):
        hand.step(1.0)
        assert np.all(np.isfinite(hand.data.qpos)) and np.all(np.isfinite(hand.data.qvel))
        hinge_speeds = [abs(float(hand.data.joint(j).qvel[0])) for j in hand.joints]
        assert max(hinge_speeds, default=0.0) < STILL
    assert hand.time == pytest.approx(10.0)
    for joint, angle in hand.joint_angles().items():
        assert abs(angle - settled[joint]) < STILL, joint
        assert abs(angle) < OTHERS, f"{joint} sags {angle:.3f} rad under its cables at rest"


@pytest.mark.parametrize("name", HANDS)
def test_each_cables_moment_arm_is_its_lanes_distance_from_the_pin(name):
    """Where a cable crosses a pin it wraps a cylinder of its lane's distance from the axis:
    MuJoCo's ∂length/∂angle is that distance (measured here from the routed path itself)."""
    hand, built = _hand(name), exported(name)
    arms = moment_arms(hand)
    joints = {j.node: j for j in built.assembly.joints}
    for cable in built.parts.routing.cables:
        joint = joints[cable.joint]
        axis = joint.axis / np.linalg.norm(joint.axis)
        # the cable's last straight span, from the joint's proximal face to its anchor
        start, anchor = cable.path[-2], cable.path[-1]
        along = (anchor - start) / np.linalg.norm(anchor - start)
        at_pin = start + ((joint.origin - start) @ along) * along
        offset = at_pin - joint.origin
        lane = np.linalg.norm(offset - (offset @ axis) * axis) / 1000
        arm = arms[cable.joint][hand.tendons.index(f"{cable.joint}-{cable.side}")]
        assert abs(arm) == pytest.approx(lane, rel=0.02), f"{cable.joint} {cable.side}"


def _geometric_goal(hand: SimHand, rest: np.ndarray, motor: SimMotor, angle: float) -> float:
    """The motor angle that winds in exactly what the pulling cable's path loses from the rest
    pose to ``angle`` (MuJoCo's kinematics of the routed path), over the spool's radius."""
    data = mujoco.MjData(hand.model)
    data.qpos[:] = rest
    mujoco.mj_forward(hand.model, data)
    pull = hand.tendons.index(motor.pull)
    before = float(data.ten_length[pull])
    data.qpos[hand.model.joint(motor.joint).qposadr[0]] = angle
    mujoco.mj_forward(hand.model, data)
    return (before - float(data.ten_length[pull])) / motor.radius


def _resisted(arms: dict[str, np.ndarray], hand: SimHand, joint: str, sense: float) -> bool:
    """Whether turning ``joint`` this way stretches both cables of another joint's loop: the
    routing put them on one side of this pin, so that loop holds this joint (a real coupling)."""
    for other in hand.motors:
        if other == joint:
            continue
        ids = [i for i, t in enumerate(hand.tendons) if t.startswith(f"{other}-")]
        if all(sense * arms[joint][i] > 1e-4 for i in ids):
            return True
    return False


@pytest.mark.parametrize("name", [h for h in HANDS if exported(h).model.motors])
def test_each_motor_alone_turns_its_joint_through_its_free_range_and_back(name):
    """The motor's goal is what the joint's angle asks of its cable (the geometry's moment
    arms), open loop; the other motors keep their goals at zero."""
    hand = _hand(name)
    hand.step(0.5)
    rest, rest_q = hand.joint_angles(), hand.data.qpos.copy()
    arms = moment_arms(hand)
    limits = {j.name: j.range for j in exported(name).model.joints}
    reached = 0
    for motor in exported(name).model.motors:
        for end in (*limits[motor.joint], rest[motor.joint]):
            sense = float(np.sign(end - rest[motor.joint]))
            if end != rest[motor.joint] and _resisted(arms, hand, motor.joint, sense):
                continue
            aim = end - sense * INSIDE
            hand.set_motor_goals({motor.joint: _geometric_goal(hand, rest_q, motor, aim)})
            hand.step(1.0)
            angles = hand.joint_angles()
            assert abs(angles[motor.joint] - end) < REACH, (motor.joint, end, angles)
            reached += end != rest[motor.joint]
            for other, angle in angles.items():
                if other != motor.joint:
                    assert abs(angle - rest[other]) < OTHERS, (motor.joint, other, angle)
    assert reached >= len(exported(name).model.motors)  # each joint went at least one way


def test_a_motor_turns_toward_its_goal_at_its_speed_and_moves_its_spool_by_the_arc():
    """No faster than the XM430's no-load speed; the spool (the BOM's 20 mm) carries the cable
    10 mm per radian."""
    hand = _hand("egg")
    motor = exported("egg").model.motors[0]
    hand.set_motor_goals({motor.joint: 0.5})
    hand.step(0.05)
    assert hand.motor_angles()[motor.joint] < motor.speed_limit * 0.05 + 0.01
    hand.step(0.5)
    angle = hand.motor_angles()[motor.joint]
    assert angle == pytest.approx(0.5, abs=0.02)
    spool = float(hand.data.joint(f"motor-{motor.joint}-spool").qpos[0])
    assert spool == pytest.approx(angle * 0.010, rel=1e-4)  # angle is read a step before
    assert motor.radius == 0.010 and motor.torque_limit == pytest.approx(4.1 * 2.0 / 2.3)
