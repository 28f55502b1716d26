"""Property: every random complete design that does not collide with itself builds into parts
that print — watertight, manifold, one body, walls thick enough, no overlaps, cables clear."""

from __future__ import annotations

import numpy as np
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from geometry_helpers import check_design
from handloom.grammar.design import Design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.parts.collisions import cage_collisions
from handloom.parts.dimensions import DEFAULT_PRINTER, DIMENSIONS, PRINTERS
from handloom.parts.fitting_steps import collision_of

GRAMMAR = reference_grammar()


@st.composite
def collision_free_designs(draw: st.DrawFn) -> Design:
    seed = draw(st.integers(min_value=0, max_value=2**32 - 1))
    size = draw(st.integers(min_value=4, max_value=24))
    return random_design(GRAMMAR, seed, size=size, veto=collision_of)


@settings(
    max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
@given(collision_free_designs())
def test_random_designs_build_into_printable_parts(design: Design) -> None:
    checked = check_design(design)
    assert cage_collisions(checked.assembly) == []
    assert checked.overlaps == ()
    assert checked.blocked == ()
    printer = PRINTERS[DEFAULT_PRINTER]
    for report in checked.reports:
        problems = [p for p in report.problems if "fit the printer" not in p]
        assert problems == [], report.name
        assert report.min_wall >= DIMENSIONS.min_wall
        if report.orientation is None:
            # Only a part that cannot fit in any orientation is reported as not fitting.
            part = next(p for p in checked.parts.parts if p.name == report.name)
            _, extents = trimesh.bounds.oriented_bounds(part.mesh())
            assert np.any(np.sort(extents) > np.sort(printer.build_volume))
    for joint in checked.assembly.joints:
        cables = [c for c in checked.parts.routing.cables if c.joint == joint.node]
        assert len(cables) == 2
