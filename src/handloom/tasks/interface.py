"""The hand a controller drives: motors, tactile frames and the wrist, nothing else.

The same controller object runs on the simulation (:class:`~handloom.tasks.sim_hand.TaskSimHand`)
and, behind this protocol, on a real hand: Dynamixel motors, the read-out board and the arm.
A controller never reads the physics; it sees only what a real hand would give it.

One unit throughout: a motor is named by the joint it drives, and its goals, range and present
position are that joint's angle (rad). The hand converts them to and from its motors' own angles
through its cable model (:mod:`~handloom.sim.cable_map`), as a real hand's driver must.
"""

from __future__ import annotations

from typing import Literal, Protocol

import numpy as np
from numpy.typing import NDArray

MotorRole = Literal["flex", "spread"]


class Hand(Protocol):
    @property
    def motors(self) -> list[str]:
        """The motors, named by the joints they drive."""
        ...

    def motor_range(self, motor: str) -> tuple[float, float]:
        """The motor's goal range (rad of its joint): the joint's free range."""
        ...

    def motor_role(self, motor: str) -> MotorRole:
        """``flex`` curls a finger toward its sensors; ``spread`` turns it in the palm's plane."""
        ...

    def motor_outermost(self, motor: str) -> bool:
        """True if no other motor moves a part further out on this motor's finger."""
        ...

    def outward(self, motor: str) -> float:
        """+1 if turning a ``spread`` motor positive moves its finger away from the palm's
        middle, -1 if toward it (so ``spread = 0.3`` opens both sides of a hand alike)."""
        ...

    def set_motor_goals(self, goals: dict[str, float]) -> None:
        """Goals as joint angles (rad); the hand turns each motor to the angle that holds its
        joint there. Motors not named keep their goals."""
        ...

    def present_position(self, motor: str) -> float:
        """Where the motor is (a Dynamixel's Present Position), as the joint angle (rad) it
        holds an unloaded joint at: what the hand knows of its joint without a joint sensor."""
        ...

    def present_current(self, motor: str) -> float:
        """The motor's current (A), a Dynamixel's Present Current: its torque's measure."""
        ...

    def tactile_frame(self) -> NDArray[np.uint16]:
        """One frame from the read-out board (rows × columns, raw)."""
        ...

    def move_wrist(self, position: NDArray[np.float64], quaternion: NDArray[np.float64]) -> None:
        """Put the arm's flange at ``position`` (m), turned by ``quaternion`` (w, x, y, z)."""
        ...

    @property
    def time(self) -> float:
        """Seconds since the start."""
        ...

    def advance(self, seconds: float) -> None:
        """Let ``seconds`` pass (the simulation steps; a real hand waits)."""
        ...
