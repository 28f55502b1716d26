"""The simulated hand behaves as the built one would: still at rest, each motor turning its own
joint through its free range and back, the cables' moment arms the routed geometry's."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from handloom.sim.hand import SimHand
from handloom.sim.hardware import SPOOL
from handloom.sim.motion import motor_goal, pulling_cable
from handloom.sim.readout import NoiseModel
from sim_hands import HANDS, exported

STILL = 1e-3  # rad/s and rad: what "at rest" allows
OTHERS = 0.05  # rad: how far a joint may move while another joint's motor alone turns
REACH = 0.1  # rad: how close to an end of its free range a motor brings its joint
INSIDE = 0.01  # rad: aimed this far inside each end, so no motor pushes its joint on a stop
# A held joint's reach is bounded by the stretch of the cables holding it against its motor's
# whole force (``_held_reach``, linear in the arms at the turn's start and end): what the
# bowstrung spans' change between those two poses moves it by (the held joints measure 0.19-0.90
# of the bound: random-3's k1 the most).
HELD_SLACK = 1.05
SLACK = 1.0  # N: a released cable under this is slack (its pulling side carries hundreds)
HELD_OTHERS = 0.15  # rad: a holding loop's joint, pulled along while a held joint is driven
# The effective arm lies between two quasi-static limits, each taken at the turn's start and
# end: a numerical margin only (on the paper and random hands every arm lies inside both, the
# closest 5% inside the longer).
ARM_TOLERANCE = 1.02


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


def _holding(arms: dict[str, np.ndarray], hand: SimHand, joint: str, sense: float) -> list[int]:
    """The cables of other joints' loops that hold ``joint`` this way: where a loop's two
    cables both pass this pin on one side (the routing put them there), turning it stretches
    both, and that loop's motor, held at its goal, cannot pay out either side."""
    held = []
    for other in hand.motors:
        if other == joint:
            continue
        ids = [i for i, t in enumerate(hand.tendons) if t.startswith(f"{other}-")]
        if all(sense * arms[joint][i] > 1e-4 for i in ids):
            held += ids
    return held


def _following(arms: dict[str, np.ndarray], hand: SimHand, joint: str) -> dict[str, float]:
    """The other joints that turn with ``joint``, and by how much a radian: those whose loop
    crosses its pin so that both cables keep their lengths only if that joint turns too (the
    ratio that cancels both cables' change, to a tenth: the routing's own coupling)."""
    out = {}
    for other in hand.motors:
        if other == joint:
            continue
        ids = [i for i, t in enumerate(hand.tendons) if t.startswith(f"{other}-")]
        here, own = arms[joint][ids], arms[other][ids]
        if np.abs(here).max() < 1e-4:
            continue  # the loop does not cross this pin
        ratio = -float(own @ here) / float(own @ own)
        if np.abs(here + ratio * own).max() < 0.1 * np.abs(here).max():  # bowstrung arms vary
            out[other] = ratio
    return out


def _held_reach(hand: SimHand, poses: list[dict[str, np.ndarray]], joint: str,
                holding: list[int]) -> float:  # fmt: skip
    """How far (rad) a held joint can turn at most: its motor's whole force (torque limit over
    spool radius) on its pulling cable's arm, against the stiffness of what the turn stretches.
    That is each holding loop's two cables, with the loop's own joint free to turn so they share
    the stretch (Σk·a² − (Σk·a·b)²/Σk·b², a the arms about this pin, b about the loop's own),
    and its own released side unless the motor's pay-out left it slack. The arms are taken at
    whichever of ``poses`` (moment arms at the start and the end of the turn) allows more."""
    model = hand.model
    actuator = model.actuator(f"motor-{joint}")
    force = float(model.actuator_forcerange[actuator.id, 1])  # N·m of the motor's torque
    force *= float(model.actuator_gear[actuator.id, 0])  # over the spool radius: N on the cable
    tensions = hand.cable_tensions()
    own = [i for i, t in enumerate(hand.tendons) if t.startswith(f"{joint}-")]
    pull = max(own, key=lambda i: tensions[hand.tendons[i]])  # the side the motor winds in
    taut = [i for i in own if i != pull and tensions[hand.tendons[i]] > SLACK]
    loops: dict[str, list[int]] = {}
    for i in holding:
        loops.setdefault(hand.tendons[i].split("-")[0], []).append(i)
    k = np.asarray(model.tendon_stiffness, dtype=float)
    reach = 0.0
    for arms in poses:
        stiffness = sum(k[i] * float(arms[joint][i]) ** 2 for i in taut)
        for other, ids in loops.items():
            a, b, kk = arms[joint][ids], arms[other][ids], k[ids]
            stiffness += float(kk @ a**2 - (kk @ (a * b)) ** 2 / (kk @ b**2))
        reach = max(reach, force * abs(float(arms[joint][pull])) / stiffness)
    return reach


@pytest.mark.parametrize("name", [h for h in HANDS if exported(h).model.motors])
def test_each_motor_alone_turns_its_joint_through_its_free_range_and_back(name):
    """The motor's goal is what the joint's angle asks of its cable (the geometry's moment
    arms), open loop; the other motors keep their goals at zero. A direction in which another
    loop holds the joint is driven too: the joint turns that way, but no farther than its
    motor's force can stretch the holding cables."""
    hand = _hand(name)
    hand.step(0.5)
    rest, rest_q = hand.joint_angles(), hand.data.qpos.copy()
    arms = moment_arms(hand)
    limits = {j.name: j.range for j in exported(name).model.joints}
    reached, held = set(), set()
    for motor in exported(name).model.motors:
        for end in (*limits[motor.joint], rest[motor.joint]):
            sense = float(np.sign(end - rest[motor.joint]))
            # an end within REACH of rest is where the joint already is: nothing holds it there
            far = abs(end - rest[motor.joint]) > REACH
            holding = _holding(arms, hand, motor.joint, sense) if far else []
            aim = end - sense * INSIDE
            hand.set_motor_goals({motor.joint: motor_goal(hand, motor.joint, aim, rest_q)})
            hand.step(1.0)
            angles = hand.joint_angles()
            turned = angles[motor.joint] - rest[motor.joint]
            if holding:
                # it turns that way or not at all, stops short of the end (it is held), and
                # no farther than the holding cables' stretch allows
                reach = _held_reach(hand, [arms, moment_arms(hand)], motor.joint, holding)
                assert sense * turned > -STILL, (motor.joint, end, turned)
                assert abs(turned) < abs(end - rest[motor.joint]) - REACH, (motor.joint, end)
                assert abs(turned) <= HELD_SLACK * reach, (motor.joint, end, turned, reach)
                held.add(motor.joint)
            else:
                assert abs(angles[motor.joint] - end) < REACH, (motor.joint, end, angles)
                reached |= {motor.joint} if far else set()
            pulled = {hand.tendons[i].split("-")[0] for i in holding}
            follow = _following(arms, hand, motor.joint)
            for other, angle in angles.items():
                if other == motor.joint:
                    continue
                if other in follow:
                    # its loop crosses this pin so that it keeps its length only if that joint
                    # turns too: it follows the way the arms say, no farther than they ask
                    # (its own stop, or a third loop that holds it, may keep it short)
                    low, high = limits[other]
                    asked = float(np.clip(rest[other] + follow[other] * turned, low, high))
                    moved, most = angle - rest[other], asked - rest[other]
                    assert -OTHERS < moved * np.sign(most) < abs(most) + REACH, (
                        motor.joint, other, angle, asked
                    )  # fmt: skip
                else:
                    # a holding loop's joint is pulled along by its stretched cables
                    allowed = HELD_OTHERS if other in pulled else OTHERS
                    assert abs(angle - rest[other]) < allowed, (motor.joint, other, angle)
    # each joint went to an end at least one way, unless other loops hold it every way it turns
    # (the scissors' j6 and j16: both cables of j8's and j18's loops pass them on one side)
    assert reached | held == set(hand.motors)
    assert reached, "no joint reached an end"


def _two_cable_arm(hand: SimHand, poses: list[dict[str, np.ndarray]], joint: str
                   ) -> tuple[float, float]:  # fmt: skip
    """The range the joint's effective arm (cable travel per radian of joint) must lie in: its
    pulling cable's own arm, when the released side pays out more than it needs and goes slack;
    the two sides' stiffness-weighted balance, Σk·a²/Σk·a, when both stay taut (a released
    side whose arm is the longer is stretched by the turn). A bowstrung span's arm changes as
    the joint turns: both are taken at each of ``poses`` (the turn's start and end)."""
    pull = pulling_cable(hand, joint)
    release = next(i for i, t in enumerate(hand.tendons) if t.startswith(f"{joint}-") and i != pull)
    k = hand.model.tendon_stiffness
    bounds = []
    for arms in poses:
        a_pull, a_release = abs(float(arms[joint][pull])), abs(float(arms[joint][release]))
        balance = (k[pull] * a_pull**2 + k[release] * a_release**2) / (
            k[pull] * a_pull + k[release] * a_release
        )
        bounds += [a_pull, float(balance)]
    return min(bounds), max(bounds)


@pytest.mark.parametrize("name", [h for h in HANDS if exported(h).model.motors])
def test_joint_angle_against_motor_angle_follows_the_moment_arms(name):
    """A motor turned by θ moves its cable r·θ; the joint turns r·θ over its effective arm,
    which the two cables' arms (MuJoCo's ∂length/∂angle, the lanes' distances from the pin)
    bound. Measured at a third of the free range, away from the stops, for each joint whose pin
    no other loop crosses (the others' coupling is the motor test's): within ARM_TOLERANCE."""
    hand = _hand(name)
    hand.step(0.5)
    rest, rest_q = hand.joint_angles(), hand.data.qpos.copy()
    arms = moment_arms(hand)
    checked = 0
    for joint in hand.motors:
        low, high = hand.model.joint(joint).range
        sense = 1.0 if high - rest[joint] >= rest[joint] - low else -1.0
        crossing = [i for i, t in enumerate(hand.tendons)
                    if not t.startswith(f"{joint}-") and abs(arms[joint][i]) > 1e-4]  # fmt: skip
        if crossing:
            continue  # other loops cross its pin: the motor test checks how they couple
        aim = rest[joint] + sense * (high - low) / 3
        theta = motor_goal(hand, joint, aim, rest_q)
        hand.set_motor_goals({joint: theta})
        hand.step(1.0)
        turned = hand.joint_angles()[joint] - rest[joint]
        effective = hand.motor_angles()[joint] * SPOOL.radius / turned
        shortest, longest = _two_cable_arm(hand, [arms, moment_arms(hand)], joint)
        assert shortest / ARM_TOLERANCE <= effective <= longest * ARM_TOLERANCE, (
            joint, effective, shortest, longest
        )  # fmt: skip
        checked += 1
        hand.set_motor_goals({joint: 0.0})
        hand.step(1.0)
    assert checked >= 1


def test_a_motor_turns_toward_its_goal_at_its_speed_and_moves_its_spool_by_the_arc():
    """No faster than the XM430's no-load speed; the spool (the BOM's 20 mm) carries the cable
    10 mm per radian."""
    hand = _hand("egg")
    motor = exported("egg").model.motors[0]
    hand.set_motor_goals({motor.joint: 0.3})  # inside the knuckle's free range, and its cables'
    hand.step(0.05)
    assert hand.motor_angles()[motor.joint] < motor.speed_limit * 0.05 + 0.01
    hand.step(0.5)
    angle = hand.motor_angles()[motor.joint]
    assert angle == pytest.approx(0.3, abs=0.02)
    spool = float(hand.data.joint(f"motor-{motor.joint}-spool").qpos[0])
    assert spool == pytest.approx(angle * 0.010, rel=1e-4)  # angle is read a step before
    assert motor.radius == 0.010 and motor.torque_limit == pytest.approx(4.1 * 2.0 / 2.3)
