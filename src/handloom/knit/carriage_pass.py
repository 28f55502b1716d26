"""One carriage pass, and when the next operation may ride on it.

These are the rules of CMU's knitout-to-dat.js (the reference back end), restated: an operation
joins the pass before it only if type, racking, stitch number, speed, direction and carriers all
match, the presser agrees, the hook and gripper actions fit (an in or a release may start a pass,
an out may end one), and its slot lies ahead of the carriage (or, without a direction, is free or
combines with what is there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final, Literal

from handloom.knit.machine_ops import Op, combine

PassType = Literal["knit-tuck", "a-miss", "split", "xfer"]
Direction = Literal["-", "+", ""]
Hook = Literal["in", "release", "out"]
Gripper = Literal["in", "out"]
LEFT: Final = "-"
RIGHT: Final = "+"
NONE: Final = ""


def js_slot_order(slots: list[int]) -> list[int]:
    """Slots in the order a JavaScript object keyed by them lists them: the non-negative ones
    ascending, then the negative ones as they came (the reference emits passes in this order)."""
    return sorted(s for s in slots if s >= 0) + [s for s in slots if s < 0]


@dataclass
class Pass:
    type: PassType
    direction: Direction
    racking: float
    stitch: int
    speed: int
    carriers: tuple[str, ...]
    slots: dict[int, Op] = field(default_factory=dict)
    hook: Hook | None = None
    gripper: Gripper | None = None
    presser: str | None = None  # None: the operation did not say (kicks, hooks, outs, xfers)
    pause: bool = False

    @property
    def has_front(self) -> bool:
        return any(op.front for op in self.slots.values())

    @property
    def has_back(self) -> bool:
        return any(op.back for op in self.slots.values())

    @property
    def quarter_pitch(self) -> bool:
        return self.racking != math.floor(self.racking)

    def _same_setup(self, other: Pass) -> bool:
        mine = (self.type, self.racking, self.stitch, self.speed, self.direction, self.carriers)
        theirs = (other.type, other.racking, other.stitch, other.speed, other.direction,
                  other.carriers)  # fmt: skip
        return mine == theirs

    def _presser_allows(self, other: Pass) -> bool:
        if self.presser is not None and other.presser is not None and self.presser != other.presser:
            return False
        if self.presser == "on":  # the presser cannot hold both beds' stitches in one pass
            if (self.has_front and other.has_back) or (self.has_back and other.has_front):
                return False
            if other.hook is not None:
                return False
        return True

    def _hooks_allow(self, other: Pass) -> bool:
        hooks_fit = (
            (self.hook is None and other.hook is None)
            or (self.hook in ("in", "release") and other.hook is None)
            or (self.hook is None and other.hook == "out")
        )
        grippers_fit = (
            (self.gripper is None and other.gripper is None)
            or (self.gripper == "in" and other.gripper is None)
            or (self.gripper is None and other.gripper == "out")
        )
        return hooks_fit and grippers_fit

    def _slots_allow(self, other: Pass) -> bool:
        quarter = self.quarter_pitch
        if self.direction == RIGHT:
            edge = max(self.slots, default=-math.inf)
            for s, op in other.slots.items():
                if s < edge or (s == edge and combine(self.slots[s], op, quarter) is None):
                    return False
        elif self.direction == LEFT:
            edge = min(self.slots, default=math.inf)
            for s, op in other.slots.items():
                if s > edge or (s == edge and combine(op, self.slots[s], quarter) is None):
                    return False
        else:
            for s, op in other.slots.items():
                here = self.slots.get(s)
                if here is not None and (
                    combine(here, op, quarter) is None and combine(op, here, quarter) is None
                ):
                    return False
        return True

    def append(self, other: Pass) -> bool:
        """Take ``other``'s operations into this pass if they can ride on it; say whether."""
        if other.pause or not self._same_setup(other):
            return False
        if not (self._presser_allows(other) and self._hooks_allow(other)):
            return False
        if not self._slots_allow(other):
            return False
        if other.presser is not None:
            self.presser = other.presser
        if self.hook is None:
            self.hook = other.hook
        if self.gripper is None:
            self.gripper = other.gripper
        quarter = self.quarter_pitch
        for s, op in other.slots.items():
            here = self.slots.get(s)
            if here is None:
                self.slots[s] = op
                continue
            if self.direction == LEFT:
                both = combine(op, here, quarter)
            else:
                both = combine(here, op, quarter)
                if both is None and self.direction == NONE:
                    both = combine(op, here, quarter)
            assert both is not None, "checked above"
            self.slots[s] = both
        return True
