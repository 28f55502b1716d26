"""The baselines a task's judge must fail: the task's own machine run on a hand that feels
nothing, or on a hand whose motors never move.

- ``machine``: the hand as it is (the default);
- ``blind``: every frame the board sends is the first one it sent, so after the zero mean every
  finger reads 0 for the whole trial; the machine, the motors and the arm run as they would;
- ``frozen``: no motor moves: the hand's never get a goal (they hold where the trial started),
  and the arm carries the hand without turning it (the wrist keeps the start's orientation), so
  a hand with no motor of its own, whose turn is the arm's (the wing screw's), is frozen too;
  the frames and the arm's travel run as they would.

A judge that passes either baseline passes a hand that does not do the job (docs/tasks.md).
"""

from __future__ import annotations

from typing import Literal, get_args

import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.tasks.interface import Hand, MotorRole

ControllerKind = Literal["machine", "blind", "frozen"]
CONTROLLERS: tuple[str, ...] = get_args(ControllerKind)


class UnknownController(HandloomError):
    """No baseline has that name."""


class _Wrapped:
    """A :class:`~handloom.tasks.interface.Hand` passed through, for the baselines to change one
    thing of."""

    def __init__(self, hand: Hand) -> None:
        self.hand = hand

    @property
    def motors(self) -> list[str]:
        return self.hand.motors

    def motor_range(self, motor: str) -> tuple[float, float]:
        return self.hand.motor_range(motor)

    def motor_role(self, motor: str) -> MotorRole:
        return self.hand.motor_role(motor)

    def motor_outermost(self, motor: str) -> bool:
        return self.hand.motor_outermost(motor)

    def outward(self, motor: str) -> float:
        return self.hand.outward(motor)

    def set_motor_goals(self, goals: dict[str, float]) -> None:
        self.hand.set_motor_goals(goals)

    def present_position(self, motor: str) -> float:
        return self.hand.present_position(motor)

    def present_current(self, motor: str) -> float:
        return self.hand.present_current(motor)

    def tactile_frame(self) -> NDArray[np.uint16]:
        return self.hand.tactile_frame()

    def move_wrist(self, position: NDArray[np.float64], quaternion: NDArray[np.float64]) -> None:
        self.hand.move_wrist(position, quaternion)

    @property
    def time(self) -> float:
        return self.hand.time

    def advance(self, seconds: float) -> None:
        self.hand.advance(seconds)


class BlindHand(_Wrapped):
    """Every frame is the first frame read: the baseline, so the fingers never feel anything."""

    def __init__(self, hand: Hand) -> None:
        super().__init__(hand)
        self._first: NDArray[np.uint16] | None = None

    def tactile_frame(self) -> NDArray[np.uint16]:
        if self._first is None:
            self._first = self.hand.tactile_frame().copy()
        return self._first.copy()


class FrozenHand(_Wrapped):
    """No motor goal is ever sent: every motor holds where it started; the wrist goes where it
    is sent, turned as it was first sent."""

    def __init__(self, hand: Hand) -> None:
        super().__init__(hand)
        self._turn: NDArray[np.float64] | None = None

    def set_motor_goals(self, goals: dict[str, float]) -> None:
        return None

    def move_wrist(self, position: NDArray[np.float64], quaternion: NDArray[np.float64]) -> None:
        if self._turn is None:
            self._turn = np.array(quaternion, dtype=np.float64)
        self.hand.move_wrist(position, self._turn.copy())


def baseline_hand(hand: Hand, kind: str) -> Hand:
    """``hand`` as the controller ``kind`` sees it (one of :data:`CONTROLLERS`)."""
    if kind == "machine":
        return hand
    if kind == "blind":
        return BlindHand(hand)
    if kind == "frozen":
        return FrozenHand(hand)
    raise UnknownController(f"no controller {kind!r}: the controllers are {', '.join(CONTROLLERS)}")
