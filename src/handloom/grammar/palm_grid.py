"""The palm grid: sides, their directions and cell arithmetic."""

from __future__ import annotations

from typing import Final, Literal, get_args

Side = Literal["up", "down", "left", "right"]
Cell = tuple[int, int]

SIDES: Final[tuple[Side, ...]] = get_args(Side)

# +Y is distal (away from the wrist), +X is the designer's right when looking at the palmar side.
DIRECTION: Final[dict[Side, Cell]] = {
    "up": (0, 1),
    "down": (0, -1),
    "left": (-1, 0),
    "right": (1, 0),
}

OPPOSITE: Final[dict[Side, Side]] = {
    "up": "down",
    "down": "up",
    "left": "right",
    "right": "left",
}


def is_side(name: str) -> bool:
    return name in DIRECTION


def step(cell: Cell, side: Side) -> Cell:
    dx, dy = DIRECTION[side]
    return (cell[0] + dx, cell[1] + dy)


def format_cell(cell: Cell) -> str:
    return f"({cell[0]}, {cell[1]})"
