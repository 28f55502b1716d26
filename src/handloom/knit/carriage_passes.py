"""Knitout text → the carriage passes a V-bed makes of it.

Operations share a pass when they are of one kind (knit/tuck/miss/drop, or transfers), at one
racking, with one carrier set, in one direction, each needle slot at most once, and moving the
way the carriage goes. Hook operations (inhook, releasehook, outhook) are passes of their own with
no stitches, so a DAT row says exactly one thing about the hook. Needle slots are front needle
numbers; a back needle ``n`` at racking ``r`` sits in slot ``n + r``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Final, Literal

from handloom.errors import HandloomError

# Shima Seiki colour codes of one operation in one needle slot (from knitout-to-dat).
OP_COLOURS: Final[dict[tuple[str, str], int]] = {
    ("knit", "f"): 51,
    ("knit", "b"): 52,
    ("tuck", "f"): 11,
    ("tuck", "b"): 12,
    ("miss", "f"): 216,
    ("miss", "b"): 217,
    ("drop", "f"): 51,
    ("drop", "b"): 52,
    ("xfer", "f"): 20,  # front to back
    ("xfer", "b"): 30,  # back to front
}
_NEEDLE = re.compile(r"^([fb])(-?\d+)$")


class KnitoutSyntaxError(HandloomError):
    """A knitout line this reader does not understand; the message names the line."""


@dataclass(frozen=True)
class Pass:
    kind: Literal["knit", "xfer", "hook"]
    direction: Literal["+", "-"] | None
    racking: int
    carriers: tuple[int, ...]
    stitches: tuple[tuple[int, int], ...]  # (slot, colour), by slot
    hook: Literal["in", "release", "out"] | None = None

    @property
    def slots(self) -> tuple[int, ...]:
        return tuple(s for s, _ in self.stitches)


@dataclass
class _Open:
    kind: Literal["knit", "xfer"]
    direction: Literal["+", "-"] | None
    racking: int
    carriers: tuple[int, ...]
    stitches: dict[int, int]
    last: int

    def close(self) -> Pass:
        return Pass(self.kind, self.direction, self.racking, self.carriers,
                    tuple(sorted(self.stitches.items())))  # fmt: skip


def _needle(text: str, line: int) -> tuple[str, int]:
    match = _NEEDLE.match(text)
    if not match:
        raise KnitoutSyntaxError(f"knitout line {line}: {text!r} is not a needle like f12 or b3")
    return match.group(1), int(match.group(2))


def operations(text: str) -> list[tuple[str, ...]]:
    """The program's operations, one tuple of words each (comments and headers dropped)."""
    out = []
    for line in text.splitlines():
        code = line.split(";", 1)[0].strip()
        if code:
            out.append(tuple(code.split()))
    return out


def passes(text: str) -> list[Pass]:
    result: list[Pass] = []
    current: _Open | None = None
    racking = 0

    def flush() -> None:
        nonlocal current
        if current is not None:
            result.append(current.close())
            current = None

    for number, words in enumerate(operations(text), start=1):
        op = words[0]
        if op == "rack":
            racking = int(float(words[1]))
            continue
        if op in ("inhook", "releasehook", "outhook"):
            flush()
            hook: Literal["in", "release", "out"] = {"inhook": "in", "releasehook": "release",
                                                      "outhook": "out"}[op]  # type: ignore[assignment]  # fmt: skip
            result.append(Pass("hook", None, racking, (int(words[1]),), (), hook))
            continue
        if op in ("in", "out", "pause") or op.startswith("x-"):
            continue
        if op in ("knit", "tuck", "miss", "drop"):
            carriers: tuple[int, ...] = ()
            if op == "drop":
                direction, needle = None, words[1]
            else:
                direction, needle = words[1], words[2]
                carriers = tuple(int(c) for c in words[3:])
            bed, n = _needle(needle, number)
            slot = n + racking if bed == "b" else n
            kind: Literal["knit", "xfer"] = "knit"
        elif op == "xfer":
            bed, n = _needle(words[1], number)
            slot, direction, carriers, kind = n + racking if bed == "b" else n, None, (), "xfer"
        else:
            raise KnitoutSyntaxError(f"knitout line {number}: unknown operation {op!r}")
        colour = OP_COLOURS[(op, bed)]
        fits = (
            current is not None
            and current.kind == kind
            and current.racking == racking
            and current.carriers == carriers
            and (current.direction == direction or direction is None or op == "drop")
            and slot not in current.stitches
            and (
                current.direction is None
                or (slot > current.last if current.direction == "+" else slot < current.last)
            )
        )
        if not fits:
            flush()
            current = _Open(kind, direction, racking, carriers, {}, slot)  # type: ignore[arg-type]
        assert current is not None
        current.stitches[slot] = colour
        current.last = slot
    flush()
    return result
