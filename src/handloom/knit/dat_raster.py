"""Carriage passes → the DAT raster: one row per pass between fixed courses, with option lines.

The layout is the reference back end's (CMU's knitout-to-dat.js), restated:

* Width 55 + slots + 55; height 5 + 3 + passes + 3 + 8. Row 0 is the bottom.
* Rows 5–7 are the fixed start courses (216 →, 51 ←, 52 →), then one row per pass, then the
  fixed end courses (51 ←, 52 →, 3 ←). Each fixed course fills every slot and has stop marks.
* A pass row holds its operations' colours in their slots and a stop mark (13) just outside.
* 20 option lines a side: line o's label (o) at column 51 − 2o and its value at 50 − 2o; on the
  right, label at 58 + slots + 2o and value one further. Line 1's label is the direction
  (7 leftward, 6 rightward, 1 none).
* The carriage starts on the right after the fixed courses. A pass that runs the same way as the
  one before needs the carriage moved back first: R5 = 2 on it. A drop or an a-miss has no
  direction and runs the way the carriage can go.
* Two rows above the end courses: colour 1 across the slots and five beyond each side, and the
  design's position on the bed in column 48 (units there, hundreds on the row above).
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
from numpy.typing import NDArray

from handloom.discrete import half_up
from handloom.errors import HandloomError
from handloom.knit.carriage_pass import LEFT, NONE, RIGHT, Pass
from handloom.knit.knitout_header import Header

LEFT_SPACE: Final = 55  # 10 + 20 option lines × 2 + 5
RIGHT_SPACE: Final = 55
BOTTOM_ROWS: Final = 5
FIXED: Final = 3
TOP_ROWS: Final = 8
STOP: Final = 13
DIRECTION_MARK: Final = {LEFT: 7, RIGHT: 6, NONE: 1}
HOOK_CODE: Final = {"in": 10, "release": 90, "out": 20}


class DatRasterError(HandloomError):
    """The passes cannot be drawn as a DAT raster; the message says which and why."""


def carrier_code(carriers: tuple[str, ...], kind: str) -> int | None:
    """R3's carrier number: one carrier is itself; two are written leading carrier first."""
    if not carriers:
        return 255 if kind == "knit-tuck" else 0  # 255: "really no carrier" on a knitting pass
    if len(carriers) == 1:
        return int(carriers[0])
    if len(carriers) == 2:
        first, second = carriers
        if first == "10":
            return int("1" + second)
        if second == "10" and first != "1":
            return int(first + "0")
        return int(first + second)
    return None  # the reference has no code for three carriers and writes nothing (0)


def _byte(value: float | None) -> int:
    """A value as the reference's byte array stores it (truncated, modulo 256; none is 0)."""
    return 0 if value is None else int(value) % 256


class _Canvas:
    def __init__(self, first: int, slots: int, height: int) -> None:
        self.first, self.slots = first, slots
        self.width = LEFT_SPACE + slots + RIGHT_SPACE
        self.pixels = np.zeros((height, self.width), dtype=np.uint8)

    def options(self, y: int, direction: str, values: dict[str, int | None]) -> None:
        row = self.pixels[y]
        for o in range(1, 21):
            row[51 - 2 * o] = row[LEFT_SPACE + self.slots + 3 + 2 * o] = o
            if f"L{o}" in values:
                row[50 - 2 * o] = _byte(values[f"L{o}"])
            if f"R{o}" in values:
                row[LEFT_SPACE + self.slots + 4 + 2 * o] = _byte(values[f"R{o}"])
        row[49] = row[LEFT_SPACE + self.slots + 5] = DIRECTION_MARK[direction]

    def full_course(
        self, y: int, colour: int, direction: str, extra: dict[str, int | None]
    ) -> None:
        self.pixels[y, LEFT_SPACE : LEFT_SPACE + self.slots] = colour
        self.pixels[y, LEFT_SPACE - 1] = self.pixels[y, LEFT_SPACE + self.slots] = STOP
        self.options(y, direction, {"R3": 255, "R9": 1, "L4": 10, **extra})


def _position(header: Header, first: int, last: int) -> int:
    slots = last - first + 1
    if header.position == "Center":
        return half_up(header.width - slots, 2)
    if header.position == "Keep":
        if first > 0 and last <= header.width:
            return first
        raise DatRasterError(f"Position Keep: slots {first}–{last} are not on the "
                             f"{header.width}-needle bed (1–{header.width})")  # fmt: skip
    return 0 if header.position == "Right" else 1  # Right: the machine places it


def _racking_options(racking: float) -> dict[str, int]:
    if abs(racking) > 8:
        raise DatRasterError(f"racking {racking:g} is more than the machine's 8")
    if racking >= 1:
        values = {"L4": 11, "L2": math.floor(racking - 1)}  # "right 0" is already one needle
    else:
        values = {"L4": 10, "L2": -math.floor(racking)}
    values["L3"] = 0 if racking == math.floor(racking) else 1  # quarter pitch
    return values


def raster(passes: list[Pass], header: Header) -> NDArray[np.uint8]:
    """The DAT picture of these passes, row 0 at the bottom."""
    used = [s for p in passes for s in p.slots]
    if not used:
        raise DatRasterError("the program makes no carriage pass: there is nothing to write")
    first, last = min(used), max(used)
    height = TOP_ROWS + len(passes) + BOTTOM_ROWS + 2 * FIXED
    canvas = _Canvas(first, last - first + 1, height)
    px = canvas.pixels
    top = height - TOP_ROWS + 1
    position = _position(header, first, last)
    px[top, LEFT_SPACE - 7] = _byte(math.fmod(position, 100))
    px[top + 1, LEFT_SPACE - 7] = _byte(math.floor(position / 100))
    px[top, LEFT_SPACE - 5 : LEFT_SPACE + canvas.slots + 5] = 1
    y = BOTTOM_ROWS
    for colour, direction in ((216, RIGHT), (51, LEFT), (52, RIGHT)):
        canvas.full_course(y, colour, direction, {})
        y += 1
    carriage = RIGHT  # the fixed courses leave the carriage on the right
    hook_active = False
    for p in passes:
        for s, op in p.slots.items():
            px[y, LEFT_SPACE + s - first] = op.colour
        px[y, LEFT_SPACE + min(p.slots) - first - 1] = STOP
        px[y, LEFT_SPACE + max(p.slots) - first + 1] = STOP
        code = carrier_code(p.carriers, p.type)
        values: dict[str, int | None] = {"R9": 1, "R3": code}  # R9 1: no links process
        if p.type == "split":
            values["L12"] = 10
        if p.gripper is not None:
            values["R10"] = None if code is None else (0 if p.gripper == "in" else 100) + code
        if p.pause:
            values["L7"] = 20  # optional stop
        if p.presser == "on" or (
            p.presser == "auto" and not hook_active and p.hook is None
            and not (p.has_front and p.has_back)
        ):  # fmt: skip
            values["R11"] = 101
        if p.hook is not None:
            values["R15"] = HOOK_CODE[p.hook]
            hook_active = {"in": True, "release": False}.get(p.hook, hook_active)
        values["R6"] = p.stitch
        values["L5"] = values["L6"] = 0 if p.speed == 0 else p.speed + 10
        if p.type == "xfer":
            values["R5"] = 1  # knit cancel: transfers are knit + transfer stitches
            if p.stitch != 0:
                values["R13"] = 100
        if p.type == "a-miss":
            values["L12"] = 20
        values.update(_racking_options(p.racking))
        direction = p.direction
        if direction == NONE and p.type in ("knit-tuck", "a-miss"):
            direction = RIGHT if carriage == LEFT else LEFT
        if (direction == LEFT and carriage == LEFT) or (direction == RIGHT and carriage == RIGHT):
            values["R5"] = 2  # the carriage is on the wrong side: move it first
        if direction != NONE:
            carriage = direction
        canvas.options(y, direction, values)
        y += 1
    canvas.full_course(y, 51, LEFT, {"R5": 2 if carriage == LEFT else 0})
    canvas.full_course(y + 1, 52, RIGHT, {})
    canvas.full_course(y + 2, 3, LEFT, {"L3": 1, "R7": 11})  # R7 11: drop failure detection
    return px
