"""Knitout text → the carriage passes the reference SWG back end (CMU's knitout-to-dat.js) makes
of it, so that our DAT is its DAT.

Its rules, restated (none of its code is used):

* Each operation is a one-slot pass, appended to the pass before it when it can ride on it
  (:meth:`Pass.append`). A back needle ``n`` at racking ``r`` is in slot ``n + floor(r)``.
* **Hooks.** A carrier's first stitch after ``inhook`` starts a pass that brings it in on the
  hook (``in``: the gripper only). ``releasehook`` is a pass of its own, a soft miss at the
  carrier's last needle, run the way the hook came in; if the pass before runs that way too, an
  empty pass the other way goes first (the machine will not release on a carriage move).
  ``out``/``outhook`` is a rightward soft miss at the carrier's last needle, which may end the
  pass before it.
* **Kicks.** A carrier stays where it last stitched. Before a knit, tuck or transfer at a slot,
  every other carrier parked on the wrong side of it is moved out of the way by a soft-miss pass
  of its own (kickOthers). Before a new pass with a carrier, the carrier itself is moved back if
  the pass could start on the wrong side of it.
* ``x-stitch-number N`` sets the stitch number of the passes after it (transfers keep 0),
  ``x-speed-number`` the speed, ``x-presser-mode`` the presser, ``pause`` an optional stop.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from typing import Final

from handloom.knit.carriage_pass import (
    LEFT,
    NONE,
    RIGHT,
    Direction,
    Gripper,
    Hook,
    Pass,
    PassType,
    js_slot_order,
)
from handloom.knit.knitout_header import CARRIERS, Header, KnitoutSyntaxError, lines_of, read_header
from handloom.knit.machine_ops import (
    SOFT_MISS,
    SPLIT_TO_BACK,
    SPLIT_TO_FRONT,
    STITCH_OPS,
    XFER_TO_BACK,
    XFER_TO_FRONT,
    Op,
)

_NEEDLE: Final = re.compile(r"^([fb]s?)(-?\d+)$")
__all__ = ["KnitoutSyntaxError", "Needle", "Program", "operations", "passes", "read_program"]


@dataclass(frozen=True)
class Needle:
    bed: str  # f, b, fs, bs
    number: int

    @property
    def front(self) -> bool:
        return self.bed.startswith("f")


@dataclass
class _Mark:
    """Where a carrier is: the needle it last stitched (or was kicked to) and the way it went."""

    needle: Needle
    direction: Direction


@dataclass
class _Carrier:
    name: str
    bringing_in: tuple[str, tuple[str, ...]] | None  # (in or inhook, the carriers brought in)
    on_hook: bool
    last: _Mark | None = None
    kick: _Mark | None = None


@dataclass(frozen=True)
class Program:
    header: Header
    passes: list[Pass]


def operations(text: str) -> list[tuple[str, ...]]:
    """The program's operations, one tuple of words each (comments and headers dropped)."""
    out = []
    for line in lines_of(text):
        words = tuple(w for w in line.split(";", 1)[0].split(" ") if w)
        if words:
            out.append(words)
    return out


class _Reader:
    def __init__(self) -> None:
        self.passes: list[Pass] = []
        self.carriers: dict[str, _Carrier] = {}
        self.hook: tuple[Direction, tuple[str, ...]] | None = None
        self.racking = 0.0
        self.stitch = 5  # the back end's default stitch number
        self.speed = 0
        self.presser = "off"
        self.pause_pending = False
        self.where = ""

    def error(self, message: str) -> KnitoutSyntaxError:
        return KnitoutSyntaxError(f"{self.where}: {message}")

    def slot(self, needle: Needle) -> int:
        return needle.number if needle.front else needle.number + math.floor(self.racking)

    def needle(self, text: str) -> Needle:
        match = _NEEDLE.match(text)
        if not match:
            raise self.error(f"{text!r} is not a needle like f12 or b3")
        if match.group(1) in ("fs", "bs"):
            raise self.error(f"{text!r}: sliders are not supported by handloom's DAT writer")
        return Needle(match.group(1), int(match.group(2)))

    def direction(self, word: str) -> Direction:
        if word == LEFT:
            return LEFT
        if word == RIGHT:
            return RIGHT
        raise self.error(f"{word!r} is not a direction (+ or -)")

    def new_pass(
        self,
        kind: PassType,
        direction: Direction,
        carriers: tuple[str, ...],
        slot: int,
        op: Op = SOFT_MISS,
        *,
        hook: Hook | None = None,
        gripper: Gripper | None = None,
        presser: str | None = None,
        pause: bool = False,
    ) -> Pass:
        stitch = 0 if kind == "xfer" else self.stitch  # transfers keep the default (0)
        made = Pass(kind, direction, self.racking, stitch, self.speed, carriers,
                    hook=hook, gripper=gripper, presser=presser, pause=pause)  # fmt: skip
        made.slots[slot] = op
        return made

    # -- passes and kicks

    def merge(self, new: Pass) -> None:
        pause, self.pause_pending = self.pause_pending, False
        if self.passes and not pause and self.passes[-1].append(new):
            return
        (slot,) = new.slots
        kicks: dict[int, list[str]] = {}
        for c in new.carriers:
            carrier = self.carriers[c]
            if carrier.last is None or carrier.kick is None:  # being brought in
                continue
            kicked = self.slot(carrier.kick.needle)
            if carrier.kick.direction == LEFT:
                if new.direction == LEFT:  # it may have stopped any distance to the left
                    kicks.setdefault(kicked, []).append(c)
                elif kicked > slot:
                    kicks.setdefault(slot, []).append(c)
            elif new.direction == RIGHT:
                kicks.setdefault(kicked, []).append(c)
            elif kicked < slot:
                kicks.setdefault(slot, []).append(c)
        if kicks:
            away: Direction = RIGHT if new.direction == LEFT else LEFT
            for at in js_slot_order(list(kicks)):
                self.merge(self.new_pass("knit-tuck", away, tuple(kicks[at]), at, pause=pause))
                pause = False
                for c in kicks[at]:
                    self.carriers[c].kick = _Mark(Needle("f", at), away)
        new.pause = new.pause or pause
        if kicks:
            self.merge(new)
        else:
            self.passes.append(new)

    def kick_others(self, needle: Needle, carriers: tuple[str, ...]) -> None:
        """Move every other carrier parked on the wrong side of ``needle`` out of its way."""
        here = self.slot(needle)
        for name in sorted(self.carriers, key=int):
            carrier = self.carriers[name]
            if name in carriers or carrier.last is None or carrier.kick is None:
                continue
            attached = self.slot(carrier.last.needle)
            side = attached - 0.1 if carrier.last.direction == LEFT else attached + 0.1
            parked = self.slot(carrier.kick.needle)
            if side < here:
                if carrier.kick.direction == LEFT and parked <= here:
                    continue
                away: Direction = LEFT
            else:
                if carrier.kick.direction == RIGHT and parked >= here:
                    continue
                away = RIGHT
            self.merge(self.new_pass("knit-tuck", away, (name,), attached))
            carrier.kick = _Mark(Needle("f", attached), away)

    def bring_in(self, carriers: tuple[str, ...], made: Pass) -> None:
        """If these carriers wait to come in, this first pass of theirs brings them in."""
        pending = None
        for c in carriers:
            if c not in self.carriers:
                raise self.error(f"carrier {c} is used before it is brought in")
            if self.carriers[c].bringing_in is not None:
                pending, self.carriers[c].bringing_in = self.carriers[c].bringing_in, None
        if pending is None:
            return
        how, together = pending
        if together != carriers:
            raise self.error(f"carriers {' '.join(carriers)} are used first, but "
                             f"{' '.join(together)} came in together")  # fmt: skip
        made.gripper = "in"
        if how == "inhook":
            if self.hook is not None:
                raise self.error(f"the hook still holds carrier(s) {' '.join(self.hook[1])}")
            made.hook = "in"
            self.hook = (made.direction, carriers)

    def stitched(self, carriers: tuple[str, ...], direction: Direction, needle: Needle) -> None:
        for c in carriers:
            self.carriers[c].last = _Mark(needle, direction)
            self.carriers[c].kick = _Mark(needle, direction)

    # -- operations

    def carriers_in(self, op: str, carriers: tuple[str, ...]) -> None:
        if not carriers:
            raise self.error(f"{op} names no carrier")
        for c in carriers:
            if c not in CARRIERS:
                raise self.error(f"carrier {c} is not in the ';;Carriers:' header")
            if c in self.carriers:
                raise self.error(f"carrier {c} is already in")
        for c in carriers:
            self.carriers[c] = _Carrier(c, (op, carriers), on_hook=op == "inhook")

    def release_hook(self, carriers: tuple[str, ...]) -> None:
        if self.hook is None or self.hook[1] != carriers:
            held = "nothing" if self.hook is None else " ".join(self.hook[1])
            raise self.error(f"releasehook {' '.join(carriers)}, but the hook holds {held}")
        for c in carriers:
            self.carriers[c].on_hook = False
        last = self.carriers[carriers[0]].last
        assert last is not None, "a carrier is on the hook only after its first stitch"
        at = self.slot(last.needle)
        direction = self.hook[0]
        if self.passes[-1].direction == direction:  # no release on a carriage move: turn first
            back: Direction = RIGHT if direction == LEFT else LEFT
            self.passes.append(self.new_pass("knit-tuck", back, (), at))
        self.passes.append(self.new_pass("knit-tuck", direction, (), at, hook="release"))
        self.hook = None

    def carriers_out(self, op: str, carriers: tuple[str, ...]) -> None:
        for c in carriers:
            if c not in self.carriers:
                raise self.error(f"{op} {c}: carrier {c} is not in")
            if self.carriers[c].last is None:
                raise self.error(f"{op} {c}: carrier {c} has not stitched yet")
            if op == "out" and self.carriers[c].on_hook:
                raise self.error(f"out {c}: carrier {c} is still on the hook (release it first)")
        if op == "outhook" and self.hook is not None:
            raise self.error(f"outhook: the hook still holds carrier(s) {' '.join(self.hook[1])}")
        marks = [self.carriers[c].last for c in carriers]
        rightmost = max(self.slot(m.needle) for m in marks if m is not None)
        made = self.new_pass("knit-tuck", RIGHT, carriers, rightmost, gripper="out")
        if op == "outhook":
            made.hook = "out"
        self.merge(made)
        for c in carriers:
            del self.carriers[c]

    def stitch_op(self, op: str, words: list[str], no_carriers: bool) -> None:
        if len(words) < 2:
            raise self.error(f"{op} needs a direction and a needle")
        direction, needle = self.direction(words[0]), self.needle(words[1])
        carriers = tuple(words[2:])
        if no_carriers and carriers:
            raise self.error(f"{op} takes no carriers")
        if not carriers:
            if op == "miss":
                raise self.error("a miss needs a carrier")
            direction = NONE  # a drop or an a-miss has no direction of its own
        if op != "miss":  # a miss does not care where the other carriers are
            self.kick_others(needle, carriers)
        kind: PassType = "a-miss" if op == "tuck" and not carriers else "knit-tuck"
        made = self.new_pass(kind, direction, carriers, self.slot(needle),
                             STITCH_OPS[(op, needle.bed)], presser=self.presser)  # fmt: skip
        self.bring_in(carriers, made)
        self.merge(made)
        self.stitched(carriers, direction, needle)

    def split_op(self, words: list[str], no_carriers: bool) -> None:
        if len(words) < 3:
            raise self.error("a transfer or split needs a direction and two needles")
        src, dst = self.needle(words[1]), self.needle(words[2])
        carriers = tuple(words[3:])
        if no_carriers and carriers:
            raise self.error("xfer takes no carriers (use split)")
        if src.front == dst.front:
            raise self.error(f"{src.bed}{src.number} and {dst.bed}{dst.number} are on one bed")
        front, back = (src, dst) if src.front else (dst, src)
        if front.number != back.number + self.racking:
            raise self.error(
                f"{words[1]} and {words[2]} are not aligned at racking {self.racking:g}"
            )
        kind: PassType
        direction: Direction
        if carriers:
            direction, kind = self.direction(words[0]), "split"
            op = SPLIT_TO_BACK if src.front else SPLIT_TO_FRONT
        else:  # a transfer has no direction
            direction, kind, op = NONE, "xfer", XFER_TO_BACK if src.front else XFER_TO_FRONT
        self.kick_others(src, carriers)
        made = self.new_pass(kind, direction, carriers, self.slot(src), op)
        self.bring_in(carriers, made)
        self.merge(made)
        for carrier in self.carriers.values():  # a loop moved takes its carriers' place along
            if carrier.last is not None and carrier.last.needle == src:
                carrier.last = _Mark(dst, carrier.last.direction)
        self.stitched(carriers, direction, src)

    def setting(self, op: str, words: list[str]) -> None:
        if len(words) != 1:
            raise self.error(f"{op} takes one argument")
        if op == "rack":
            if not re.fullmatch(r"[+-]?\d*\.?\d+", words[0]):
                raise self.error(f"racking {words[0]!r} is not a number")
            racking = float(words[0])
            if racking - math.floor(racking) not in (0.0, 0.25):
                raise self.error(f"racking {words[0]} is neither whole nor whole + 0.25")
            self.racking = racking
        elif op == "x-presser-mode":
            if words[0] not in ("on", "off", "auto"):
                raise self.error(f"presser mode {words[0]!r} is not on, off or auto")
            self.presser = words[0]
        else:
            if not re.fullmatch(r"\+?\d+", words[0]):
                raise self.error(f"{op} {words[0]!r}: a whole number of zero or more is needed")
            if op == "x-stitch-number":
                self.stitch = int(words[0])
            else:
                self.speed = int(words[0])

    def read(self, number: int, words: tuple[str, ...]) -> None:
        self.where = f"knitout line {number}"
        op, args = words[0], list(words[1:])
        no_carriers = op in ("amiss", "drop", "xfer")
        if op in ("amiss", "drop"):  # an a-miss is a tuck and a drop a knit, without yarn
            op, args = ("tuck" if op == "amiss" else "knit"), ["+", *args]
        elif op == "xfer":
            op, args = "split", ["+", *args]
        if op in ("in", "inhook"):
            self.carriers_in(op, tuple(args))
        elif op == "releasehook":
            self.release_hook(tuple(args))
        elif op in ("out", "outhook"):
            self.carriers_out(op, tuple(args))
        elif op in ("rack", "x-stitch-number", "x-speed-number", "x-presser-mode"):
            self.setting(op, args)
        elif op in ("knit", "tuck", "miss"):
            self.stitch_op(op, args, no_carriers)
        elif op == "split":
            self.split_op(args, no_carriers)
        elif op == "pause":
            self.pause_pending = True
        elif op == "stitch":
            raise self.error("'stitch L T' is not supported: use x-stitch-number")
        elif op.startswith("x-"):
            warnings.warn(f"{self.where}: extension {op!r} is ignored", stacklevel=2)
        else:
            raise self.error(f"unknown operation {op!r}")


def read_program(text: str) -> Program:
    """The header and the carriage passes of a knitout program, as the reference makes them."""
    lines = lines_of(text)
    header = read_header(lines)
    reader = _Reader()
    for index in range(header.first_operation_line, len(lines)):
        words = tuple(w for w in lines[index].split(";", 1)[0].split(" ") if w)
        if words:
            reader.read(index + 1, words)
    if reader.carriers:
        left = " ".join(sorted(reader.carriers, key=int))
        raise KnitoutSyntaxError(f"the program ends with carrier(s) {left} still in: take them out")
    return Program(header, reader.passes)


def passes(text: str) -> list[Pass]:
    return read_program(text).passes
