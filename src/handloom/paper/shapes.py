"""The shapes of the paper's four hands, as the named edits that make them (section IV)."""

from __future__ import annotations

from handloom.design_file import ShapeRecord
from handloom.grammar.design import Design
from handloom.parts.assembly import assemble
from handloom.shape.control_points import Shape, rest_shape
from handloom.shape.edits import Edit, apply_edit

PAPER_SHAPES: dict[str, tuple[Edit, ...]] = {
    # A 45 × 60 mm egg: the two outer fingertips become 30 mm pads (1.5 × the 20 mm tip).
    "egg": (Edit("widen", part="t9", by=1.5), Edit("widen", part="t19", by=1.5)),
    # The finger's base is lengthened and sheared so the tip meets the wing off the axis.
    "wing_screw": (Edit("lengthen", finger=1, by=1.5), Edit("shear", finger=1, by=15)),
    # The lower fingers' solids are lengthened and bent toward the palm around a 65 mm bottle.
    "water_bottle": (
        *(Edit("lengthen", part=f"s{n}", by=1.3) for n in (14, 15, 16, 17, 20, 21, 22, 23)),
        Edit("bend", finger=1, by=25, direction="through"),
        Edit("bend", finger=2, by=25, direction="through"),
    ),
    # The fingers taper toward their tips, and the thumb's fingertip is narrowed.
    "scissors": (
        Edit("taper", finger=1, by=0.85),
        Edit("taper", finger=2, by=0.85),
        Edit("taper", finger=3, by=0.85),
        Edit("widen", part="t15", by=0.85),
    ),
}


def paper_shape(name: str, design: Design) -> Shape:
    """The paper's shape of hand ``name`` (its edits applied to ``design``, checked as any)."""
    assembly = assemble(design)
    shape = rest_shape(assembly)
    for edit in PAPER_SHAPES[name]:
        shape = apply_edit(assembly, shape, edit)
    return shape


def paper_shape_record(name: str, design: Design) -> ShapeRecord | None:
    """The shape section of the paper's hand ``name``, as its example file stores it."""
    from handloom.shape.record import record_from_shape

    return record_from_shape(assemble(design), paper_shape(name, design), PAPER_SHAPES[name])
