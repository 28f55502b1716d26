"""The :class:`~handloom.tasks.interface.Hand` protocol over the simulation's
:class:`~handloom.sim.hand.SimHand`, with a hook the scene uses to watch every physics step.

Goals and present positions are joint angles; the hand's cable model
(:class:`~handloom.sim.cable_map.CableMap`) turns them into the motors' angles and back."""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.sim.cable_map import CableMap
from handloom.sim.hand import SimHand
from handloom.tasks.interface import MotorRole

# A joint whose axis lies within this angle of the palm's normal turns in the palm's plane.
SPREAD_COSINE = np.cos(np.radians(30))
AMBIGUOUS = 0.2  # |cos| below this: a turn moves the finger across, not out or in
REACH_SHARE = 0.8  # of a motor's torque limit: the most the cables may need to hold a joint


class TaskSimHand:
    def __init__(self, hand: SimHand, monitor: Callable[[mujoco.MjData], None] | None = None
                 ) -> None:  # fmt: skip
        self.sim = hand
        self.monitor = monitor
        self._mount = int(hand.model.body("mount").mocapid[0])
        self._wrist_goal: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self._placed = False
        model = hand.model
        self.cable_map = CableMap(model)
        # The goal range: the joint's free range, as far as the cables can hold it there within
        # the motors' torque (with a margin for the hinge's friction and the motion's own).
        limits = np.abs(model.actuator_forcerange[:, 1])
        self._range = {
            m: self.cable_map.reachable(i, REACH_SHARE * float(limits[i]))
            for i, m in enumerate(hand.motors)
        }
        self._kp = np.array(model.actuator_gainprm[:, 0])
        # Body frames are parallel to the hand's at rest (sim/model.py), and the hand's palm
        # faces +z: the sensors' side, toward which the fingers flex.
        self._role: dict[str, MotorRole] = {
            m: "spread" if abs(float(model.joint(m).axis[2])) > SPREAD_COSINE else "flex"
            for m in hand.motors
        }
        bodies = {m: int(model.joint(m).bodyid[0]) for m in hand.motors}

        def below(body: int, top: int) -> bool:
            while body > 0:
                body = int(model.body_parentid[body])
                if body == top:
                    return True
            return False

        self._outermost = {
            m: not any(below(bodies[o], bodies[m]) for o in hand.motors if o != m)
            for m in hand.motors
        }
        self._outward = {m: self._outward_sign(m) for m in hand.motors}
        self._joint_goals = np.zeros(len(hand.motors))
        self._sent: NDArray[np.float64] | None = None  # the joint goals last converted
        # The last motor angles read and the joint angles they give (solved once a frame)
        self._present: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None

    def _outward_sign(self, motor: str) -> float:
        """From the model at rest, in the palm's frame: where a positive turn moves the finger's
        centre of mass, against the way from the whole hand's centre of mass to the finger's."""
        model, data = self.sim.model, self.sim.data
        joint = model.joint(motor)
        body = int(joint.bodyid[0])
        palm = next(b for b in range(model.nbody) if model.body(b).name == "palm")
        turn = data.xmat[palm].reshape(3, 3)
        anchor = turn.T @ (data.xanchor[joint.id] - data.xpos[palm])
        axis = turn.T @ data.xaxis[joint.id]
        centre = turn.T @ (data.subtree_com[body] - data.xpos[palm])
        middle = turn.T @ (data.subtree_com[palm] - data.xpos[palm])
        moves = np.cross(axis, centre - anchor)
        away = centre - middle
        away[2] = 0.0  # in the palm's plane
        cosine = float(moves @ away) / max(
            1e-12, float(np.linalg.norm(moves) * np.linalg.norm(away))
        )
        # A finger on the palm's middle line turns sideways: it has no outward; keep the sign.
        return -1.0 if cosine < -AMBIGUOUS else 1.0

    @property
    def motors(self) -> list[str]:
        return list(self.sim.motors)

    def motor_range(self, motor: str) -> tuple[float, float]:
        low, high = self._range[motor]
        return low, high

    def motor_role(self, motor: str) -> MotorRole:
        return self._role[motor]

    def motor_outermost(self, motor: str) -> bool:
        return self._outermost[motor]

    def outward(self, motor: str) -> float:
        return self._outward[motor]

    def set_motor_goals(self, goals: dict[str, float]) -> None:
        """Joint angles (rad) → the motor angles that hold them, through the cable model."""
        for joint, angle in goals.items():
            if joint not in self.sim.motors:
                raise KeyError(f"no motor drives {joint!r}: the motors are {self.sim.motors}")
            self._joint_goals[self.sim.motors.index(joint)] = angle
        if self._sent is None or not np.array_equal(self._sent, self._joint_goals):
            self.sim.set_motor_goals(self.motor_goal_angles())  # solved only when goals change
            self._sent = self._joint_goals.copy()

    def motor_goal_angles(self) -> dict[str, float]:
        """The motors' own goal angles (rad) for the joint goals: the angles that hold the
        joints there, each ahead by what its position loop lags under the cables' pull."""
        angles, torques = self.cable_map.holding(self._joint_goals)
        goals = angles + torques / self._kp
        return dict(zip(self.sim.motors, goals.tolist(), strict=True))

    def present_position(self, motor: str) -> float:
        motors = self.sim.motor_angles()
        angles = np.array([motors[m] for m in self.sim.motors])
        if self._present is None or not np.array_equal(self._present[0], angles):
            self._present = (angles, self.cable_map.joint_angles(angles))
        return float(self._present[1][self.sim.motors.index(motor)])

    def present_current(self, motor: str) -> float:
        return self.sim.motor_currents()[motor]

    def tactile_frame(self) -> NDArray[np.uint16]:
        return self.sim.tactile_frame()

    def move_wrist(self, position: NDArray[np.float64], quaternion: NDArray[np.float64]) -> None:
        # The arm gets there over the next advance, as a UR's servo loop moves between the
        # poses it is sent; a jump once a frame would kick whatever the hand touches.
        self._wrist_goal = (np.asarray(position, dtype=np.float64),
                            np.asarray(quaternion, dtype=np.float64))  # fmt: skip
        if not self._placed:  # the hand starts where the first pose puts it
            self.sim.move_mount(*self._wrist_goal)
            self._placed = True

    @property
    def time(self) -> float:
        return self.sim.time

    def advance(self, seconds: float) -> None:
        steps = max(1, round(seconds / float(self.sim.model.opt.timestep)))
        data, mount = self.sim.data, self._mount
        path = None
        if self._wrist_goal is not None:
            path = mount_path(data.mocap_pos[mount], data.mocap_quat[mount], *self._wrist_goal,
                              steps)  # fmt: skip
        # Views into MjData kept for the loop: each step costs MuJoCo's step and two row copies.
        positions, turns, monitor = data.mocap_pos, data.mocap_quat, self.monitor
        for k in range(steps):
            if path is not None:
                positions[mount], turns[mount] = path[0][k], path[1][k]
            self.sim.step()
            if monitor is not None:
                monitor(data)


def mount_path(
    position: NDArray[np.float64],
    turn: NDArray[np.float64],
    goal_position: NDArray[np.float64],
    goal_turn: NDArray[np.float64],
    steps: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The mount's pose at the end of each of ``steps`` physics steps, moving steadily from
    (``position``, ``turn``) to the goal: positions (steps × 3) along the line, and turns (steps ×
    4, w x y z) interpolated and normalised, the short way round."""
    start = np.array(turn, dtype=np.float64)
    goal = np.asarray(goal_turn, dtype=np.float64)
    if float(start @ goal) < 0:
        start = -start  # the same turn: interpolate the short way
    u = (np.arange(1, steps + 1, dtype=np.float64) / steps)[:, None]
    origin = np.asarray(position, dtype=np.float64)
    positions = origin + u * (np.asarray(goal_position, dtype=np.float64) - origin)
    turns = start + u * (goal - start)
    return positions, turns / np.linalg.norm(turns, axis=1, keepdims=True)
