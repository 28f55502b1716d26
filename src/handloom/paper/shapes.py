"""The shapes of the paper's four hands, as the named edits that make them (section IV).

Each hand's edits follow the paper's words for its design (quoted in docs/paper-hands.md); the
numbers come from the object it handles and the print checks every edit must pass.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from handloom.design_file import ShapeRecord
from handloom.discrete import to_decimals
from handloom.grammar.design import Design
from handloom.parts.assembly import Assembly, assemble
from handloom.shape.control_points import Shape, rest_shape
from handloom.shape.edits import Edit, apply_edit, component_frame

EGG_WIDTH = 45.0  # mm: a large hen's egg is about 45 × 60 mm
# Egg: the lower fork (finger 1, on k3) holds the egg's wide base. The hand is mirror-symmetric,
# so either fork can be the lower one; it is mounted with finger 1 below.
EGG_LOWER_TIPS = ("t9", "t12")
EGG_UPPER_TIPS = ("t16", "t19")
# Each lower tip flares toward the other at its end by this much. At rest the gap between the two
# pads' ends is 29 mm, two thirds of the egg's width, so its base would sit on two pad edges; 12 mm
# each closes it to 5 mm and makes each pad 36 mm (1.5 ×) wide at the end.
EGG_FLARE = 12.0

WING_SCREW_OFFSET = 20.0  # mm: half the 24 mm tip, plus an 8 mm hub radius the tip must clear
WING_SCREW_BASE = 1.5  # the base solid 30 → 45 mm: it leans 24° for the offset, not 34°, and its
# walls thin to 0.88 ×, not 0.72 ×

BOTTLE_SOLIDS = ((8, 9, 10, 11), (14, 15, 16, 17), (20, 21, 22, 23))  # upper, lower left, right
BOTTLE_LENGTHEN = 1.2  # each solid 30 → 36 mm
BOTTLE_TURN = 6.0  # degrees each solid leans more than the one before: 6°, 12°, 18°, 24°; the
# last leaves a 66° cage corner, clear of the 60° a printable edge needs


def _egg_edits(assembly: Assembly) -> tuple[Edit, ...]:
    """Flare both lower fingertips toward each other: the side of each tip's cage that faces the
    other tip moves out across the finger, by ``EGG_FLARE`` at the end and in proportion along
    the adapter and tip, so the two pads widen toward their ends."""
    design = assembly.design
    points = assembly.cage.points
    centres = {
        name: points[assembly.cage.index[design.node(name).id]].mean(axis=0)
        for name in EGG_LOWER_TIPS
    }
    edits: list[Edit] = []
    for name, partner in (EGG_LOWER_TIPS, EGG_LOWER_TIPS[::-1]):
        tip = design.node(name)
        assert tip.parent is not None
        adapter = design.nodes[tip.parent]
        origin, along, across, _, tip_length = component_frame(assembly, points, tip.id)
        adapter_length = component_frame(assembly, points, adapter.id)[4]
        toward = across if (centres[partner] - origin) @ across > 0 else -across
        index = assembly.cage.index[tip.id]
        for vertex in index:
            if (points[vertex] - origin) @ toward <= 0:
                continue
            at_end = (points[vertex] - origin) @ along > tip_length / 2
            share = 1.0 if at_end else adapter_length / (adapter_length + tip_length)
            moved = points[vertex] + EGG_FLARE * share * toward
            where = f"egg flare: {tip.name}'s vertex {int(vertex)}"
            x, y, z = (float(c) for c in to_decimals(moved, 6, where))
            edits.append(Edit("move", vertex=int(vertex), to=(x, y, z)))
    return tuple(edits)


def _wing_screw_edits(assembly: Assembly) -> tuple[Edit, ...]:
    """Lengthen and shear the base solid only: the solids after it move over unchanged, so the
    fingertip stays parallel to the wrist's axis, offset from it."""
    return (
        Edit("lengthen", part="s2", by=WING_SCREW_BASE),
        Edit("shear", part="s2", by=WING_SCREW_OFFSET),
    )


def _water_bottle_edits(assembly: Assembly) -> tuple[Edit, ...]:
    """Lengthen and shear every solid toward the palm side, each leaning ``BOTTLE_TURN`` more than
    the one before, so all three fingers curve."""
    edits: list[Edit] = []
    length = 30.0 * BOTTLE_LENGTHEN
    for finger in BOTTLE_SOLIDS:
        for n in finger:
            edits.append(Edit("lengthen", part=f"s{n}", by=BOTTLE_LENGTHEN))
        for step, n in enumerate(finger, start=1):
            lean = np.radians(BOTTLE_TURN * step)
            offset = float(to_decimals(length * np.tan(lean), 2, f"s{n}'s shear"))
            edits.append(Edit("shear", part=f"s{n}", by=offset, direction="through"))
    return tuple(edits)


def _scissors_edits(assembly: Assembly) -> tuple[Edit, ...]:
    """The fingers taper toward their tips, and the thumb's fingertip is narrowed."""
    return (
        Edit("taper", finger=1, by=0.85),
        Edit("taper", finger=2, by=0.85),
        Edit("taper", finger=3, by=0.85),
        Edit("widen", part="t10", by=0.85),
    )


PAPER_EDITS: dict[str, Callable[[Assembly], tuple[Edit, ...]]] = {
    "egg": _egg_edits,
    "wing_screw": _wing_screw_edits,
    "water_bottle": _water_bottle_edits,
    "scissors": _scissors_edits,
}


def paper_edits(name: str, assembly: Assembly) -> tuple[Edit, ...]:
    """The edits that shape hand ``name`` from its rest cage, in order."""
    return PAPER_EDITS[name](assembly)


def paper_shape(name: str, design: Design) -> Shape:
    """The paper's shape of hand ``name`` (its edits applied to ``design``, checked as any)."""
    assembly = assemble(design)
    shape = rest_shape(assembly)
    for edit in paper_edits(name, assembly):
        shape = apply_edit(assembly, shape, edit)
    return shape


def paper_shape_record(name: str, design: Design) -> ShapeRecord | None:
    """The shape section of the paper's hand ``name``, as its example file stores it."""
    from handloom.shape.record import record_from_shape

    assembly = assemble(design)
    return record_from_shape(assembly, paper_shape(name, design), paper_edits(name, assembly))
