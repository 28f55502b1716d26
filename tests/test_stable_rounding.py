"""Geometry that does not flip on the last bit: the discretisation helpers (``handloom.discrete``),
the shipped examples and reference programs checked for sitting clear of every flip point, and
the paper hands' shapes perturbed by 1e-9 mm giving the same sensors and the same programs."""

from __future__ import annotations

from dataclasses import replace
from functools import cache
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import reference_dat_cases
from handloom.design_file import CoverRecord, load_design
from handloom.discrete import (
    MARGIN,
    TOLERANCE,
    exceeds,
    first_least,
    floor_index,
    half_up,
    nearest,
    to_decimals,
    watch,
)
from handloom.knit.cover import Pattern, knit_points, unfold
from handloom.knit.programs import LAYERS, cover_mesh, cover_spec, knit_cover
from handloom.knit.sensor_selection import grid_selection
from handloom.knit.stitch_mesh import Gauge, stitch_mesh
from handloom.paper.hands import PAPER_HANDS
from handloom.paper.sensors import PAPER_COVERS, WRAP, paper_sensors_record
from handloom.paper.shapes import paper_shape_record
from handloom.parts.assembly import Assembly, assemble
from handloom.shape.control_points import Shape
from handloom.shape.record import shape_from_record

ROOT = reference_dat_cases.ROOT
WIDTH = Gauge().stitch_width  # 100/55 mm: a 20 mm side is 11 stitches, exactly on the grid


# --- the helpers -------------------------------------------------------------------------------


@pytest.mark.parametrize("off", [0.0, 1e-9, -1e-9, 0.9 * TOLERANCE, -0.9 * TOLERANCE])
def test_a_value_within_the_tolerance_of_half_a_stitch_is_a_tie_and_goes_up(off):
    # the egg's three 20 mm sides: 33 stitches, centred, put the edges at ±16.5 stitch widths
    assert nearest(16.5 * WIDTH + off, WIDTH) == 17
    assert nearest(-16.5 * WIDTH + off, WIDTH) == -16
    assert floor_index(11 * WIDTH + off, WIDTH) == 11


def test_rounding_flips_only_at_the_tolerance_short_of_the_boundary():
    half = 16.5 * WIDTH
    assert nearest(half - TOLERANCE - 10 * MARGIN, WIDTH) == 16
    assert nearest(half - TOLERANCE + 10 * MARGIN, WIDTH) == 17
    assert nearest(16.2 * WIDTH, WIDTH) == 16 and nearest(16.8 * WIDTH, WIDTH) == 17
    assert floor_index(11 * WIDTH - TOLERANCE - 10 * MARGIN, WIDTH) == 10
    assert not exceeds(5.0 + 0.5 * TOLERANCE, 5.0) and exceeds(5.0 + 2 * TOLERANCE, 5.0)
    with pytest.raises(ValueError, match="positive"):
        nearest(1.0, 0.0)


def test_whole_number_grids_round_halves_up_exactly():
    assert [half_up(n, 2) for n in (-3, -1, 1, 3, 4)] == [-1, 0, 1, 2, 2]
    assert half_up(33, 6) == 6 and half_up(32, 6) == 5  # 5.5 up, 5.33 down
    with pytest.raises(ValueError, match="positive denominator"):
        half_up(1, 0)


def test_the_least_of_candidates_within_the_tolerance_is_the_first():
    costs = np.array([[0.0, 0.0], [1e-12, 0.0], [0.0, 1e-12], [2 * TOLERANCE, 0.0], [3.0, 1.0]])
    assert first_least(costs).tolist() == [0, 0, 0, 1, 1]
    # a preference decides among ties only: the middle side of three (left, palmar, right)
    prefer = np.array([11.0, 0.0])
    assert first_least(costs, prefer=prefer).tolist() == [1, 1, 1, 1, 1]
    assert first_least(np.array([[0.0, 2 * TOLERANCE]]), prefer=prefer).tolist() == [0]


def test_watching_names_a_value_at_its_flip_point_and_nothing_else():
    flip = 16.5 * WIDTH - TOLERANCE
    with watch() as found:
        nearest(16.5 * WIDTH, WIDTH, "a tie")
        nearest(16.2 * WIDTH, WIDTH, "a plain value")
        nearest(flip + MARGIN / 10, WIDTH, "cover X: course 3, its right edge")
        first_least(np.array([[0.0, TOLERANCE]]), lambda row: f"point {row}")
    assert [f.what for f in found] == ["cover X: course 3, its right edge", "point 0, candidate 1"]
    said = str(found[0])
    assert "cover X: course 3, its right edge" in said and f"{flip!r}" in said
    assert found[0].boundary == pytest.approx(16.5 * WIDTH) and found[0].result == 17
    with watch() as outside:
        pass
    nearest(flip, WIDTH, "not watched")
    assert outside == []


def test_values_written_to_the_files_decimals_are_noted_only_on_their_last_bits():
    with watch() as found:
        written = to_decimals([1.2345674, 1.0000005, 30.0], 6, "$.shape.cage.t9")
    assert written.tolist() == [1.234567, 1.000001, 30.0]  # as numpy writes them
    assert [f.what for f in found] == ["$.shape.cage.t9 [1]"]
    assert found[0].boundary == pytest.approx(1.0000005)


# --- shipped examples and reference programs: stable, not only equal ---------------------------


def _unstable(found: list[Any]) -> str:
    return "values on the edge of a rounding, where the last bit decides:\n  " + "\n  ".join(
        str(f) for f in found
    )


def test_the_shipped_examples_and_reference_programs_sit_clear_of_every_flip_point():
    """Every value the paper hands' recipes round (the shape's edits and the cage written to the
    file's decimals, the sensing grid) and every value the knitting of the shipped examples and
    of the reference DAT cases rounds sits clear of where its rounding flips (MARGIN; LAST_BITS
    for the file's decimals): a patch release or another processor cannot move it."""
    with watch() as found:
        for name, hand in PAPER_HANDS.items():
            design = hand.design()
            paper_sensors_record(name, design, paper_shape_record(name, design))
    programs, knitting = reference_dat_cases.knitted_cases()  # watched as they were knitted
    assert not [*found, *knitting], _unstable([*found, *knitting])
    assert len(programs) == 34


def test_a_cover_on_the_edge_of_a_stitch_is_named_by_the_stability_check():
    """The check can fail: the egg's finger3 pattern moved so its left edge sits at the flip
    point is reported by cover, course, value and boundary."""
    assembly, points, _ = _hand("egg")
    pattern = unfold(
        assembly, points, cover_spec(CoverRecord(name="finger3", start="j14", sides=WRAP))
    )
    left = min(p.flat[:, 0].min() for p in pattern.patches)  # -16.5 stitches, a tie
    shift = np.array([-TOLERANCE + MARGIN / 10 - (left - (-16.5 * WIDTH)), 0.0])
    moved = Pattern(
        pattern.cover,
        tuple(replace(p, flat=p.flat + shift) for p in pattern.patches),
        pattern.nodes,
    )
    with watch() as found:
        stitch_mesh(moved)
    assert found, "a left edge at its flip point was not reported"
    said = _unstable(found)
    assert "cover finger3: course 0, its left edge" in said
    assert f"{-16.5 * WIDTH!r}" in said or "boundary -30.0" in said


# --- perturbed by 1e-9 mm: the same stitches, needles and programs ------------------------------


@cache
def _hand(name: str) -> tuple[Assembly, Any, Any]:
    """The shipped hand: its assembly, its knitting mesh in its shape, and its shape."""
    design, record = load_design(ROOT / "examples" / f"{name}.json")
    assembly = assemble(design)
    shape = shape_from_record(assembly, record.shape, name)
    return assembly, knit_points(assembly, shape), (shape, record)


def _paper_knitting(name: str, shape: Shape) -> tuple[tuple[Any, ...], dict[str, str]]:
    """The paper's sensing stitches of each cover, chosen afresh on ``shape``, and the
    knitout of both layers of each."""
    assembly = _hand(name)[0]
    points = knit_points(assembly, shape)
    sensing, programs = [], {}
    for paper in PAPER_COVERS[name]:
        record = CoverRecord(name=paper.name, start=paper.start, sides=WRAP)
        mesh = cover_mesh(assembly, points, record)
        chosen = tuple(grid_selection(mesh, *paper.grid, side="palmar", on=paper.on))
        sensing.append((paper.name, chosen))
        knit = knit_cover(assembly, points, record.model_copy(update={"sensing": chosen}),
                          mesh=mesh)  # fmt: skip
        programs |= {knit.file_stem(layer): knit.programs[layer] for layer in LAYERS}
    return tuple(sensing), programs


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    name=st.sampled_from(list(PAPER_HANDS)),
    seed=st.integers(0, 2**32 - 1),
    rigid=st.booleans(),
)
def test_the_paper_hands_perturbed_by_a_nanometre_knit_the_same(name, seed, rigid):
    """Every cage control point moved by up to 1e-9 mm (each its own way, or all together):
    the same sensing stitches as the shipped file, and the same knitout as the reference data
    holds for it, byte for byte."""
    _, _, (shape, record) = _hand(name)
    rng = np.random.default_rng(seed)
    size = (1, 3) if rigid else shape.points.shape
    nudged = Shape(shape.points + rng.uniform(-1e-9, 1e-9, size=size))
    sensing, programs = _paper_knitting(name, nudged)
    shipped = tuple((c.name, c.sensing) for c in record.sensors.covers)
    assert sensing == shipped, f"{name}: the sensing stitches moved under a 1e-9 mm nudge"
    for stem, text in programs.items():
        shipped_program, _ = reference_dat_cases.read_case(f"paper-{name}-{stem}")
        assert text == shipped_program, f"{name} {stem}: the knitout changed under a 1e-9 mm nudge"
