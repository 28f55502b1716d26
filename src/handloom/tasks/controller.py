"""Run a :class:`~handloom.tasks.machine.Machine` against a :class:`~handloom.tasks.interface.Hand`:
one tick a read-out frame, as the real loop runs (read a frame, decide, send goals and the
wrist's pose).

The controller sees only what the hand interface gives (frames, motor ranges and roles, present
positions, time), so the same object drives the simulation and a real hand. Goals are joint
angles; a ramp advances by its rate times the time measured since the last frame (a late frame
moves it further), and it is done when its goal is at its joint's end and the motor is there.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from handloom.tasks.interface import Hand
from handloom.tasks.machine import (
    CONTINUE,
    GROUPS,
    Machine,
    State,
    TaskFileError,
    Transition,
    Waypoint,
)
from handloom.tasks.tactile import TactileProcessor

Pose = tuple[NDArray[np.float64], Rotation]
# A waypoint (the grasp point in the scene's frame) → where the flange goes.
ToFlange = Callable[[Waypoint], Pose]
# A motor is at its joint's end when its present position is this share of the range from it:
# the same 2% the hand's cable model is held to (tests/test_tasks_units.py).
AT_END = 0.02


@dataclass(frozen=True)
class Tick:
    """What the controller saw and did at one frame."""

    time: float
    frame: NDArray[np.uint16]
    p_max: NDArray[np.float64]
    state: str
    goals: dict[str, float]
    flange: NDArray[np.float64]  # x, y, z, qw, qx, qy, qz


def _quaternion_wxyz(rotation: Rotation) -> NDArray[np.float64]:
    x, y, z, w = rotation.as_quat()
    return np.array([w, x, y, z])


def motors_of(hand: Hand, key: str) -> list[str]:
    """The motors a state's key names: a group of :data:`~handloom.tasks.machine.GROUPS`, or
    one motor."""
    if key == "all":
        return list(hand.motors)
    if key in ("flex", "spread"):
        return [m for m in hand.motors if hand.motor_role(m) == key]
    if key in ("flex_distal", "flex_proximal"):
        outermost = key == "flex_distal"
        return [
            m for m in hand.motors
            if hand.motor_role(m) == "flex" and hand.motor_outermost(m) == outermost
        ]  # fmt: skip
    return [key]


def _slerp(q0: NDArray[np.float64], q1: NDArray[np.float64], u: float) -> NDArray[np.float64]:
    """The turn (a unit quaternion, any one order of components) a fraction ``u`` of the way
    from ``q0`` to ``q1``, the shorter way (scalars in :mod:`math`: it runs once a frame)."""
    dot = float(q0 @ q1)
    if dot < 0:
        q1, dot = -q1, -dot
    angle = math.acos(min(dot, 1.0))
    if angle < 1e-6:
        return q1
    q = (math.sin((1 - u) * angle) * q0 + math.sin(u * angle) * q1) / math.sin(angle)
    return np.asarray(q / math.sqrt(float(q @ q)), dtype=np.float64)


# The wrist's pose inside the controller: position (m) and quaternion (w, x, y, z).
WristPose = tuple[NDArray[np.float64], NDArray[np.float64]]


def _wrist_pose(pose: Pose) -> WristPose:
    return np.asarray(pose[0], dtype=np.float64), _quaternion_wxyz(pose[1])


class Controller:
    def __init__(self, machine: Machine, hand: Hand, tactile: TactileProcessor,
                 to_flange: ToFlange) -> None:  # fmt: skip
        self.machine, self.hand, self.tactile, self.to_flange = machine, hand, tactile, to_flange
        self._check_names()
        self.goals = {m: 0.0 for m in hand.motors}
        self.state = machine.start
        self.outcome: str | None = None  # "success" / "failure" once an end state is entered
        self.why = ""
        self.transitions: list[tuple[float, str]] = []  # (time, state entered)
        self._last_tick: float | None = None  # when the last frame was read
        self._path: tuple[str, ...] = ()  # the waypoints of the present state's wrist path
        # The waypoints the last path had not reached when its state was left, for a
        # ``wrist = "continue"`` to go on with.
        self._unfinished: tuple[str, ...] = ()
        start = machine.states[machine.start]
        self.flange = _wrist_pose(to_flange(machine.waypoints[start.wrist[0]]))
        self._enter(machine.start, hand.time)

    def _check_names(self) -> None:
        motors = set(self.hand.motors)
        fingers = set(self.tactile.fingers)
        for name, state in self.machine.states.items():
            for field in ("motors", "ramp"):
                for key in getattr(state, field):
                    if key not in GROUPS and key not in motors:
                        raise TaskFileError(
                            f"task {self.machine.task}: states.{name}.{field}: {key!r} is neither "
                            f"a group {list(GROUPS)} nor a motor of this hand {sorted(motors)}"
                        )
            for k, t in enumerate(state.next):
                unknown = set(t.fingers or ()) - fingers
                if unknown:
                    raise TaskFileError(
                        f"task {self.machine.task}: states.{name}.next[{k}].fingers: "
                        f"{sorted(unknown)} are not fingers of this hand {sorted(fingers)}"
                    )

    def _motors_of(self, key: str) -> list[str]:
        return motors_of(self.hand, key)

    def _sign(self, key: str, motor: str) -> float:
        """The ``spread`` group's values open the hand (outward) on every side."""
        return self.hand.outward(motor) if key == "spread" else 1.0

    def _enter(self, name: str, now: float) -> None:
        self.state = name
        self.transitions.append((now, name))
        state = self.machine.states[name]
        self._since = now
        if state.rezero:
            self.tactile.rezero()
        for key, goal in state.motors.items():
            for motor in self._motors_of(key):
                low, high = self.hand.motor_range(motor)
                self.goals[motor] = float(np.clip(goal * self._sign(key, motor), low, high))
        self._ramps = {m: rate * self._sign(key, m) for key, rate in state.ramp.items()
                       for m in self._motors_of(key)}  # fmt: skip
        if state.wrist == (CONTINUE,):
            self._path = self._unfinished
            if not self._path:
                self.outcome = "failure"
                self.why = (
                    f"states.{name}.wrist: 'continue' has no unfinished path to go on with (the "
                    f"path before it ran to its end)"
                )
        else:
            self._path = state.wrist
        # The wrist's path: from where it is, through each waypoint, one leg per wrist_seconds
        # (a continued one's first leg, from where the wrist stopped, too).
        self._legs = [self.flange] + [
            _wrist_pose(self.to_flange(self.machine.waypoints[w])) for w in self._path
        ]
        if state.end is not None:
            self.outcome = state.end
            self.why = self.why or state.why

    def _unreached(self, state: State, now: float) -> tuple[str, ...]:
        """The waypoints of the path not reached by ``now``: a state that holds the wrist
        leaves the path as it found it."""
        if not self._path:
            return self._unfinished
        return self._path[int((now - self._since) / state.wrist_seconds) :]

    def _wrist_at(self, state: State, now: float) -> tuple[WristPose, bool]:
        if len(self._legs) == 1:
            return self._legs[0], True
        legs = (now - self._since) / state.wrist_seconds
        k = min(int(legs), len(self._legs) - 2)
        u = min(max(legs - k, 0.0), 1.0)
        (p0, q0), (p1, q1) = self._legs[k], self._legs[k + 1]
        turn = q1 if u >= 1.0 else q0 if u <= 0.0 else _slerp(q0, q1, u)
        return (p0 + u * (p1 - p0), turn), legs >= len(self._legs) - 1

    def _ramps_done(self) -> bool:
        """Every ramp's goal is at its joint's end, and its motor has got there."""
        for motor, rate in self._ramps.items():
            low, high = self.hand.motor_range(motor)
            end = high if rate > 0 else low
            if (rate > 0 and self.goals[motor] < high) or (rate < 0 and self.goals[motor] > low):
                return False
            if abs(self.hand.present_position(motor) - end) > AT_END * (high - low):
                return False
        return True

    def _holds(self, t: Transition, p_max: NDArray[np.float64], now: float, wrist_done: bool
               ) -> bool:  # fmt: skip
        if t.when == "baseline_done":
            return self.tactile.ready
        if t.when == "wrist_done":
            return wrist_done
        if t.when == "motors_done":
            return self._ramps_done()
        if t.when == "after":
            assert t.seconds is not None
            return now - self._since >= t.seconds
        assert t.threshold is not None
        level = self.machine.thresholds[t.threshold]
        names = t.fingers or tuple(self.tactile.fingers)
        values = [float(p_max[self.tactile.fingers.index(n)]) for n in names]
        hits = (
            sum(1 for v in values if v >= level)
            if t.when == "fingers_over"
            else sum(1 for v in values if v < level)
        )
        return hits >= (t.count or len(names))

    def tick(self, dt: float) -> Tick:
        """Read a frame, take the transition that holds, and send goals and the wrist's pose for
        the next ``dt`` seconds (nominal: ramps move by the time measured since the last
        frame, as a real loop's frames come late or early)."""
        now = self.hand.time
        elapsed = 0.0 if self._last_tick is None else now - self._last_tick
        self._last_tick = now
        frame = self.hand.tactile_frame()
        p_max = self.tactile.process(frame)
        state = self.machine.states[self.state]
        pose, wrist_done = self._wrist_at(state, now)
        if self.outcome is None:
            for t in state.next:
                if self._holds(t, p_max, now, wrist_done):
                    if self.machine.states[t.to].end == "failure":
                        self.why = t.why
                    self.flange = pose
                    self._unfinished = self._unreached(state, now)
                    self._enter(t.to, now)
                    state = self.machine.states[self.state]
                    pose, wrist_done = self._wrist_at(state, now)
                    break
        for motor, rate in self._ramps.items():
            low, high = self.hand.motor_range(motor)
            self.goals[motor] = min(max(self.goals[motor] + rate * elapsed, low), high)
        self.hand.set_motor_goals(self.goals)
        self.hand.move_wrist(*pose)
        return Tick(now, frame, p_max, self.state, dict(self.goals), np.concatenate(pose))
