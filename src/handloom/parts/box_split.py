"""A motor box too large for the printer, cut into pieces that each fit, pinned together.

The first cut is at x = 0, through the middle of the wrist plate and the back plate, with two
dowel pins across it in each plate (the palm's four screws and the arm's flange screws then
hold the two middle pieces). Boxes wider than that still leaves for the printer are cut again,
at the same distance apart on both sides, outside both plates: there, where only the floor and
the rim are, each cut is pinned through a **foot** under the floor, a block that straddles the
cut, as thick as a pin needs, at the front and the back of the floor. Each outer piece is held
by its pins and a drop of epoxy in each hole.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from handloom.errors import HandloomError
from handloom.parts import solids
from handloom.parts.box_layout import PLATE_BOTTOM, BoxLayout
from handloom.parts.box_solids import (
    FLOOR_BOTTOM,
    PLATE_HALF,
    SLOT_HALF_Z,
    back_plate_y,
    flange_centre_z,
)
from handloom.parts.checks import lay_flat
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.dimensions import Printer
from handloom.parts.motor_specs import BOX, Flange
from handloom.parts.print_parts import to_trimesh
from handloom.parts.solids import Solid

FOOT_HEIGHT = 6.0  # below the floor: a pin's hole with a wall above and below it
FOOT_WIDTH = 10.0  # along y
FOOT_INSET = 9.0  # the feet's centres from the floor's front and back, along y
MOST_PIECES = 12
BIG = 1000.0


class BoxSplitError(HandloomError):
    """The motor box does not fit the printer even cut into pieces."""


def split_points(layout: BoxLayout, flange: Flange) -> list[tuple[float, float]]:
    """(y, z) of the dowel pins across the cut at x = 0: two in the back plate beyond the
    flange's screws, two in the wrist plate below its cable slot."""
    back = back_plate_y(layout) - BOX.back_plate / 2
    zc = flange_centre_z(flange)
    reach = max(flange.pitch_circle / 2 + 6.0, 14.0)
    wrist = PLATE_BOTTOM + BOX.wrist_plate / 2
    return [(back, zc - reach), (back, zc + reach), (wrist, FLOOR_BOTTOM + 8.0),
            (wrist, (FLOOR_BOTTOM - SLOT_HALF_Z) / 2)]  # fmt: skip


def _pin(x: float, y: float, z: float) -> tuple[Solid, Solid]:
    """A pin across the cut at x, and its hole."""
    depth = D.split_pin_length / 2 + D.split_pin_hole_extra
    half = D.split_pin_length / 2
    hole = solids.cylinder((x - depth, y, z), (x + depth, y, z), D.split_pin_hole_diameter / 2)
    pin = solids.cylinder((x - half, y, z), (x + half, y, z), D.split_pin_diameter / 2)
    return pin, hole


def _floor_span(box: Solid, x: float) -> tuple[float, float]:
    """The floor's extent along y where the cut at x crosses it (from the box's own faces)."""
    mesh = to_trimesh(box)
    section = mesh.section(plane_origin=[x, 0.0, FLOOR_BOTTOM + 1.0], plane_normal=[1, 0, 0])
    if section is None:
        raise BoxSplitError(f"the motor box has no floor at x = {x:.0f} mm to pin a cut through")
    ys = np.asarray(section.vertices)[:, 1]
    return float(ys.min()), float(ys.max())


def _outer_cuts(box: Solid, layout: BoxLayout, flange: Flange, pieces_a_side: int) -> list[float]:
    """The cuts outside both plates (x > 0; mirrored), ``pieces_a_side`` - 1 of them, evenly
    spaced from the plates' edge to the box's side."""
    if pieces_a_side <= 1:
        return []
    lo, hi = np.asarray(box.bounding_box())[[0, 3]]
    reach = max(abs(float(lo)), abs(float(hi)))
    plates = max(flange.outer / 2 + 4.0, PLATE_HALF) + D.split_pin_length / 2 + 2.0
    step = max(reach / pieces_a_side, (reach - plates) / (pieces_a_side - 1) if reach > plates
               else 0.0)  # fmt: skip
    first = max(plates, reach - step * (pieces_a_side - 1))
    return [first + step * k for k in range(pieces_a_side - 1)]


def _cut(
    box: Solid, middle: list[tuple[float, float]], cuts: list[float]
) -> tuple[list[Solid], list[Solid]]:
    """The box with its feet and pin holes, cut at x = 0 (pinned at ``middle``'s (y, z)) and
    at ±``cuts``: the pieces from -x to +x, and the pins."""
    feet, holes, pins = [], [], []
    for y, z in middle:
        pin, hole = _pin(0.0, y, z)
        pins.append(pin)
        holes.append(hole)
    for sign in (-1, 1):
        for c in cuts:
            x = sign * c
            front, back = _floor_span(box, x)
            centres = [back - FOOT_INSET, front + FOOT_INSET]
            if centres[0] - centres[1] < FOOT_WIDTH + 2.0:
                centres = [(front + back) / 2]
            for y in centres:
                half = D.split_pin_length / 2 + D.split_pin_hole_extra + 3.0
                feet.append(solids.box((x - half, y - FOOT_WIDTH / 2, FLOOR_BOTTOM - FOOT_HEIGHT),
                                       (x + half, y + FOOT_WIDTH / 2, FLOOR_BOTTOM + 0.01)))
                pin, hole = _pin(x, y, FLOOR_BOTTOM - FOOT_HEIGHT / 2 + 1.0)
                pins.append(pin)
                holes.append(hole)
    drilled = solids.subtract(solids.union([box, *feet]), holes)
    edges = [-BIG, *sorted([-c for c in cuts] + [0.0] + list(cuts)), BIG]
    pieces = [drilled ^ solids.box((a, -BIG, -BIG), (b, BIG, BIG))
              for a, b in pairwise(edges)]  # fmt: skip
    return pieces, pins


def piece_names(count: int) -> list[str]:
    """The pieces' names from -x to +x: ``left`` and ``right`` next to the middle cut, then
    ``left-2``, ``right-2`` and so on outward."""
    half = count // 2
    left = [f"left-{k}" if k > 1 else "left" for k in range(half, 0, -1)]
    return left + [f"right-{k}" if k > 1 else "right" for k in range(1, half + 1)]


def split_box(
    box: Solid, layout: BoxLayout, flange: Flange, printer: Printer
) -> tuple[list[tuple[str, Solid]], list[Solid]]:
    """The box cut into as few pieces as fit ``printer`` (two halves at x = 0 first), with the
    dowel pins that line them up: the named pieces from -x to +x, and the pins."""
    middle = split_points(layout, flange)
    for pieces_a_side in range(1, MOST_PIECES // 2 + 1):
        cuts = _outer_cuts(box, layout, flange, pieces_a_side)
        pieces, pins = _cut(box, middle, cuts)
        if all(lay_flat(to_trimesh(p), printer) is not None for p in pieces):
            return list(zip(piece_names(len(pieces)), pieces, strict=True)), pins
    size = np.ptp(np.asarray(box.bounding_box()).reshape(2, 3), axis=0)
    raise BoxSplitError(
        f"the motor box ({' × '.join(f'{v:.0f}' for v in size)} mm) does not fit the "
        f"{printer.name} even cut into {MOST_PIECES} pieces: choose a larger printer"
    )


__all__ = ["BoxSplitError", "split_box"]
