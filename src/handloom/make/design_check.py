"""A design file checked whole, as a build reads it: its derivation replays (done on load), its
shape can be made on the assembly, and every sensor cover can be knitted with its sensing
stitches on it. Every command that loads a file calls this, so a file that ``build`` would
refuse is refused by ``show`` and ``rules`` too, with the same message."""

from __future__ import annotations

from handloom.design_file import DesignRecord
from handloom.grammar.design import Design
from handloom.knit.sensor_edits import checked
from handloom.parts.assembly import assemble
from handloom.shape.record import shape_from_record


def check_design_file(design: Design, record: DesignRecord, source: str) -> None:
    """Raise the shape's or the covers' error (naming ``source``) if the file cannot be built
    as written; a partial design is checked as far as it goes (its covers once complete)."""
    if record.shape is None and record.sensors is None:
        return
    assembly = assemble(design)
    shape = shape_from_record(assembly, record.shape, source) if record.shape else None
    if record.sensors is not None and record.sensors.covers:
        checked(assembly, shape, record.sensors)
