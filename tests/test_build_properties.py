"""Property: every random complete design that ``rules`` offers, of every size ``handloom random``
makes, builds as ``handloom build`` builds it on the default printer, motor box and splits in:
every check passes (watertight, manifold, one body, walls thick enough, fits the printer, no
overlaps, cables clear, the box's servos and cables clear of the hand)."""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from handloom.grammar.design import Design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.make.build import build
from handloom.parts.collisions import cage_collisions
from handloom.parts.dimensions import DIMENSIONS
from handloom.parts.fitting_steps import collision_of

GRAMMAR = reference_grammar()


@st.composite
def collision_free_designs(draw: st.DrawFn) -> Design:
    seed = draw(st.integers(min_value=0, max_value=2**32 - 1))
    size = draw(st.integers(min_value=2, max_value=40))  # what `handloom random --size` takes
    return random_design(GRAMMAR, seed, size=size, veto=collision_of)


@settings(
    max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
@given(collision_free_designs())
def test_random_designs_build_with_every_check_passing(design: Design) -> None:
    with tempfile.TemporaryDirectory() as folder:
        result = build(design, Path(folder), pictures=False, check_knitting=False)
    assert result.problems == []
    assert cage_collisions(result.assembly) == []
    assert result.box is not None and result.box_problems == ()
    for report in (*result.reports, *result.box_reports):
        assert report.problems == [] and report.orientation is not None, report.name
        assert report.min_wall >= DIMENSIONS.min_wall
    for joint in result.assembly.joints:
        cables = [c for c in result.parts.routing.cables if c.joint == joint.node]
        assert len(cables) == 2


def test_a_forked_finger_whose_pieces_once_joined_into_slivers_is_closed_as_written() -> None:
    """The property's find (a random design of 47 steps): joined lazily, its segment-j18 (a
    phalanx, a three-way fork and two joints' plates) had 8 edges in four faces once written as
    float32. Its pieces are now worked out one by one before they are joined."""
    from handloom.design_file import load_design
    from handloom.parts.assembly import assemble
    from handloom.parts.checks import check_part
    from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
    from handloom.parts.print_parts import print_parts

    design, _ = load_design(Path(__file__).parent / "data" / "forked-fingers.json")
    parts = print_parts(assemble(design))
    for part in parts.parts:
        report = check_part(part.name, part.solid, part.mesh(), PRINTERS[DEFAULT_PRINTER])
        assert report.shared_edges == 0 and report.problems == [], (part.name, report.problems)
