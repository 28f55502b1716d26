"""A knitout program's first lines: the version line and the ``;;Name: value`` headers the DAT
back end reads (the bed's width and where the design sits on it)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Final

from handloom.errors import HandloomError

CARRIERS: Final = tuple(str(c) for c in range(1, 11))  # the SWG back end knows exactly these
POSITIONS: Final = ("Left", "Right", "Keep", "Center")


class KnitoutSyntaxError(HandloomError):
    """A knitout line this reader does not understand; the message names the line."""


@dataclass(frozen=True)
class Header:
    width: int = 540  # needles on each bed
    position: str = "Center"  # where the design is put on the bed
    first_operation_line: int = 1  # index of the first line after the headers


def lines_of(text: str) -> list[str]:
    """The program's lines (a Windows line end is taken as a plain one)."""
    return [line.removesuffix("\r") for line in text.split("\n")]


def read_header(lines: list[str]) -> Header:
    if not lines or not re.fullmatch(r";!knitout-\d+", lines[0]):
        start = lines[0] if lines else ""
        raise KnitoutSyntaxError(f"knitout line 1: {start!r} is not the ';!knitout-N' line")
    width, position, carriers = 540, "Center", None
    index = 1
    for index in range(1, len(lines) + 1):
        line = lines[index] if index < len(lines) else ""
        if not line.startswith(";;") or ": " not in line:
            break
        name, value = line[2:].split(": ", 1)
        where = f"knitout line {index + 1}"
        if name == "Carriers":
            carriers = tuple(t for t in value.split(" ") if t)
        elif name == "Width":
            if not re.fullmatch(r"\d+", value) or int(value) == 0:
                raise KnitoutSyntaxError(f"{where}: Width {value!r} is not a positive integer")
            width = int(value)
        elif name == "Position":
            if value not in POSITIONS:
                raise KnitoutSyntaxError(f"{where}: Position {value!r} is not one of {POSITIONS}")
            position = value
        elif name == "Gauge" and not re.fullmatch(r"\d+\.?\d*", value):
            raise KnitoutSyntaxError(f"{where}: Gauge {value!r} is not a positive number")
    if carriers is None:
        raise KnitoutSyntaxError("the knitout has no ';;Carriers:' header")
    if carriers != CARRIERS:
        raise KnitoutSyntaxError(
            f"the ';;Carriers:' header is {' '.join(carriers)!r}; the SWG back end needs "
            f"{' '.join(CARRIERS)!r}"
        )
    return Header(width, position, index)
