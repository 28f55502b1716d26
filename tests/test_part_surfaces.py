"""Every printed part is a closed 2-manifold as its STL file holds it (issue 23): features a
boolean keeps at double precision but that float32 cannot tell apart are collapsed before the
part is checked and written, in one place (``solids.rounded_to_float32``)."""

from __future__ import annotations

from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.parts.assembly import assemble
from handloom.parts.checks import check_part
from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
from handloom.parts.fitting_steps import collision_of
from handloom.parts.print_parts import print_parts


def test_a_segment_whose_pieces_meet_within_micrometres_is_written_closed() -> None:
    # random --size 40 --seed 36: segment-j28's flat end lies 5 µm off a rounded edge's tangent
    # line; the boolean left zero-area triangles there, and the STL touched itself (4 edges in
    # more than two faces).
    design = random_design(reference_grammar(), 36, size=40, veto=collision_of)
    part = next(p for p in print_parts(assemble(design)).parts if p.name == "segment-j28")
    report = check_part(part.name, part.solid, part.mesh(), PRINTERS[DEFAULT_PRINTER])
    assert report.shared_edges == 0 and report.open_edges == 0
    assert report.problems == []
