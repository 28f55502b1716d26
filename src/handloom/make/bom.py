"""The bill of materials: printed parts, stock parts, motors and cables, as rows and CSV."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass

import numpy as np

from handloom.parts.cables import Cable
from handloom.parts.dimensions import DIMENSIONS as D


@dataclass(frozen=True)
class BomRow:
    item: str
    kind: str  # printed, pin, bushing, screw, motor, cable
    quantity: int
    volume_mm3: float | None = None
    mass_g: float | None = None
    length_mm: float | None = None
    print_time_min: float | None = None
    file: str = ""
    notes: str = ""


COLUMNS = (
    "item",
    "kind",
    "quantity",
    "volume_mm3",
    "mass_g",
    "length_mm",
    "print_time_min",
    "file",
    "notes",
)


def cable_loop_length(flexor: Cable, extensor: Cable) -> float:
    """One closed loop per driven joint: both routed paths, the run from the mounting face to the
    motor's spool and back, half a turn around the spool, and a knot allowance at each end."""
    spool = 2 * D.motor_spool_offset + np.pi * D.spool_diameter / 2
    return flexor.length + extensor.length + spool + 2 * D.cable_tie_allowance


def cable_rows(
    cables: tuple[Cable, ...], in_box: dict[tuple[str, str], float] | None = None
) -> list[BomRow]:
    """One row per driven joint's loop. With ``in_box`` (each cable's way through the motor box,
    by joint and side), the loop is two cables, each knotted at its joint and in its spool."""
    by_joint: dict[str, dict[str, Cable]] = {}
    for cable in cables:
        by_joint.setdefault(cable.joint, {})[cable.side] = cable
    rows = []
    for joint, sides in sorted(by_joint.items(), key=lambda item: _node_number(item[0])):
        a, b = sorted(sides.values(), key=lambda c: c.side)
        if in_box is None:
            length = cable_loop_length(a, b)
            how = f"routed {a.side} {a.length:.1f} mm, {b.side} {b.length:.1f} mm"
        else:
            cut = [c.length + in_box[(joint, c.side)] + 2 * D.cable_tie_allowance for c in (a, b)]
            length = sum(cut)
            how = (
                f"cut in two: {a.side} {cut[0]:.0f} mm, {b.side} {cut[1]:.0f} mm, each knotted at "
                "its joint and in its spool's knot pocket"
            )
        rows.append(
            BomRow(
                item=f"cable loop for {joint}",
                kind="cable",
                quantity=1,
                length_mm=round(length, 1),
                notes=f"{D.cable_diameter:.1f} mm Spectra; {how}",
            )
        )
    return rows


def to_csv(rows: list[BomRow]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow(["" if getattr(row, c) is None else getattr(row, c) for c in COLUMNS])
    return buffer.getvalue()


def _node_number(name: str) -> int:
    digits = "".join(ch for ch in name if ch.isdigit())
    return int(digits) if digits else 0
