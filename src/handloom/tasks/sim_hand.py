"""The :class:`~handloom.tasks.interface.Hand` protocol over the simulation's
:class:`~handloom.sim.hand.SimHand`, with a hook the scene uses to watch every physics step."""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.sim.hand import SimHand
from handloom.tasks.interface import MotorRole

# A joint whose axis lies within this angle of the palm's normal turns in the palm's plane.
SPREAD_COSINE = np.cos(np.radians(30))


class TaskSimHand:
    def __init__(self, hand: SimHand, monitor: Callable[[mujoco.MjData], None] | None = None
                 ) -> None:  # fmt: skip
        self.sim = hand
        self.monitor = monitor
        Pose = tuple[NDArray[np.float64], NDArray[np.float64]]
        self._wrist: Pose | None = None  # where the flange is, and where it goes next
        self._wrist_target: Pose | None = None
        model = hand.model
        self._range = {m: tuple(float(v) for v in model.joint(m).range) for m in hand.motors}
        # Body frames are parallel to the hand's at rest (sim/model.py), and the hand's palm
        # faces +z: the sensors' side, toward which the fingers flex.
        self._role: dict[str, MotorRole] = {
            m: "spread" if abs(float(model.joint(m).axis[2])) > SPREAD_COSINE else "flex"
            for m in hand.motors
        }

    @property
    def motors(self) -> list[str]:
        return list(self.sim.motors)

    def motor_range(self, motor: str) -> tuple[float, float]:
        low, high = self._range[motor]
        return low, high

    def motor_role(self, motor: str) -> MotorRole:
        return self._role[motor]

    def set_motor_goals(self, goals: dict[str, float]) -> None:
        self.sim.set_motor_goals(goals)

    def tactile_frame(self) -> NDArray[np.uint16]:
        return self.sim.tactile_frame()

    def move_wrist(self, position: NDArray[np.float64], quaternion: NDArray[np.float64]) -> None:
        """The flange goes to this pose by the end of the next :meth:`advance`, moving steadily
        through it as an arm does, rather than jumping there at once (a jump each frame would
        shake whatever the hand holds at the frame rate)."""
        target = (np.asarray(position, dtype=np.float64), np.asarray(quaternion, np.float64))
        if self._wrist is None:
            self.sim.move_mount(*target)
            self._wrist = target
        self._wrist_target = target

    @property
    def time(self) -> float:
        return self.sim.time

    def advance(self, seconds: float) -> None:
        steps = max(1, round(seconds / float(self.sim.model.opt.timestep)))
        start, end = self._wrist, self._wrist_target
        moving = (
            start is not None
            and end is not None
            and (not np.array_equal(start[0], end[0]) or not np.array_equal(start[1], end[1]))
        )
        if self.monitor is None and not moving:
            self.sim.step(steps * float(self.sim.model.opt.timestep))
            return
        for k in range(1, steps + 1):
            if moving:
                assert start is not None and end is not None
                u = k / steps
                # q and -q are one turn: blend along the shorter way (a frame's turn is small).
                goal = end[1] if float(np.dot(start[1], end[1])) >= 0 else -end[1]
                turn = start[1] + u * (goal - start[1])
                self.sim.move_mount(start[0] + u * (end[0] - start[0]), turn / np.linalg.norm(turn))
            self.sim.step()
            if self.monitor is not None:
                self.monitor(self.sim.data)
        self._wrist = end
