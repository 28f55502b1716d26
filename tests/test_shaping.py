"""Shaping keeps up with the shape: on random patterns (steep tapers, steps, both edges at once)
every course is as wide as the pattern within one stitch, or the cover is refused naming the
course; and the programs that shape several needles a course run clean on the virtual machine
and knit the stitch mesh."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT
from handloom.design_file import load_design
from handloom.knit.cover import CoverError, CoverSpec, Patch, Pattern, knit_points
from handloom.knit.knitout import knitout
from handloom.knit.programs import LAYERS, cover_mesh, expected_run
from handloom.knit.sensor_matrix import sensor_matrix
from handloom.knit.shaping import MAX_RACK
from handloom.knit.stitch_mesh import Gauge, StitchMesh, stitch_mesh
from handloom.knit.virtual_machine import run_on_machine
from handloom.parts.assembly import assemble
from handloom.shape.control_points import Shape
from handloom.shape.edits import Edit, apply_edit
from handloom.shape.record import shape_from_record

GAUGE = Gauge(55, 80)  # 1.82 mm stitches, 1.25 mm courses


def _flat_pattern(levels: list[tuple[float, float, float]]) -> Pattern:
    """A flat strip through (height, left x, right x) levels, bottom first: one patch a step."""
    patches = []
    for (y0, l0, r0), (y1, l1, r1) in itertools.pairwise(levels):
        flat = np.array([[l0, y0], [r0, y0], [r1, y1], [l1, y1]])
        quad = np.column_stack([flat, np.zeros(4)])
        inside = np.array([(l0 + r0) / 2, (y0 + y1) / 2, -5.0])
        patches.append(Patch("n", "palmar", flat, quad, inside))
    return Pattern(CoverSpec("strip", ("palmar",), start="n"), tuple(patches), ("n",))


def _pattern_width(levels: list[tuple[float, float, float]], y: float) -> float:
    """The pattern's width at height ``y``, in stitches (read from the levels, not the mesh)."""
    for (y0, l0, r0), (y1, l1, r1) in itertools.pairwise(levels):
        if y0 <= y <= y1:
            v = (y - y0) / (y1 - y0)
            return float((r0 + v * (r1 - r0)) - (l0 + v * (l1 - l0))) / GAUGE.stitch_width
    raise AssertionError(f"{y} is outside the pattern")


def _edges_at(flat: np.ndarray, y: float) -> list[float]:
    """Where a trapezoid's left and right sides cross height ``y`` (none if it does not)."""
    (x0, y0), (x1, _), (x2, y2), (x3, _) = flat
    if not y0 <= y <= y2 or y2 == y0:
        return []
    v = (y - y0) / (y2 - y0)
    return [x0 + v * (x3 - x0), x1 + v * (x2 - x1)]


@st.composite
def strips(draw: st.DrawFn) -> list[tuple[float, float, float]]:
    """Strips 10–40 stitches wide whose edges move independently: gentle or steep slopes, and
    steps (a level a hair above the one before)."""
    y, left, right = 0.0, -draw(st.floats(8, 30)), draw(st.floats(8, 30))
    levels = [(y, left, right)]
    for _ in range(draw(st.integers(2, 6))):
        y += draw(st.sampled_from([0.05, 3.0, 8.0, 15.0]))  # a step, or a slope
        left = -draw(st.floats(8, 36))
        right = draw(st.floats(8, 36))
        levels.append((y, left, right))
    y += draw(st.floats(5, 15))
    levels.append((y, left, right))
    return levels


def _runs_clean_and_knits_the_mesh(mesh: StitchMesh) -> list[str]:
    """Run both layers' programs (no sensing) on the virtual machine; return them."""
    matrix = sensor_matrix(mesh, [])
    programs = []
    for layer in LAYERS:
        program = knitout(mesh, matrix, layer)
        run = run_on_machine(program, f"strip-{layer}.k")
        assert (run.yarn_loops, run.from_nothing, run.merged) == expected_run(mesh)
        assert run.unsecured == 1 and run.left_on_needles == 0
        programs.append(program)
    return programs


def _edge(levels: list[tuple[float, float, float]], y: float, side: int) -> float:
    """The pattern's left (side 1) or right (side 2) edge at height ``y``, in stitches."""
    for low, high in itertools.pairwise(levels):
        if low[0] <= y <= high[0]:
            v = (y - low[0]) / (high[0] - low[0])
            return (low[side] + v * (high[side] - low[side])) / GAUGE.stitch_width
    raise AssertionError(f"{y} is outside the pattern")


def _fastest_widening(levels: list[tuple[float, float, float]], k: int, h: float) -> float:
    """How far either edge of the pattern moves out by course ``k`` over the fewest courses,
    in needles a course (the machine follows up to MAX_RACK)."""
    fastest = 0.0
    for j in range(1, k + 1):
        y, before = (k + 0.5) * h, (k - j + 0.5) * h
        out = max(_edge(levels, before, 1) - _edge(levels, y, 1),
                  _edge(levels, y, 2) - _edge(levels, before, 2))  # fmt: skip
        fastest = max(fastest, (out + 1) / j)  # a needle's rounding at either end
    return fastest


@settings(max_examples=40, deadline=None, derandomize=True)
@given(strips())
def test_every_course_is_as_wide_as_the_pattern_within_a_stitch(levels):
    pattern = _flat_pattern(levels)
    try:
        mesh = stitch_mesh(pattern, GAUGE)
    except CoverError as error:  # only a widening faster than the machine can follow
        assert re.search(r"course \d+ \(.* mm up the pattern\) widens faster", str(error))
        k = int(re.search(r"course (\d+)", str(error)).group(1))  # type: ignore[union-attr]
        h = pattern.height / round(pattern.height / GAUGE.course_height)
        assert _fastest_widening(levels, k, h) > MAX_RACK, "refused what the machine can knit"
        return
    h = mesh.course_height
    for course in mesh.courses:
        want = _pattern_width(levels, (course.index + 0.5) * h)
        assert abs(course.count - want) <= 1, (course, want)


@settings(max_examples=4, deadline=None, derandomize=True)
@given(strips())
def test_random_shaped_strips_knit_clean_on_the_machine(levels):
    try:  # a coarse gauge keeps the machine runs short
        mesh = stitch_mesh(_flat_pattern(levels), Gauge(30, 45))
    except CoverError:
        return
    _runs_clean_and_knits_the_mesh(mesh)


def test_steep_tapers_and_a_step_are_knitted_by_several_needles_a_course():
    # widens by ~3 needles a course each side, then drops 12 needles each side at once
    levels = [(0.0, -10.0, 10.0), (6.0, -30.0, 30.0), (6.05, -8.0, 8.0), (16.0, -8.0, 8.0)]
    mesh = stitch_mesh(_flat_pattern(levels), GAUGE)
    changes = [c.left_change for c in mesh.courses] + [c.right_change for c in mesh.courses]
    assert max(changes) >= 3 and min(changes) <= -10
    assert any(c.left_bind_off and c.ends_on == "left" for c in mesh.courses) or any(
        c.right_bind_off and c.ends_on == "right" for c in mesh.courses
    ), "one of the two edges drops at the end of its course"
    for course in mesh.courses:
        want = _pattern_width(levels, (course.index + 0.5) * mesh.course_height)
        assert abs(course.count - want) <= 1
    program = _runs_clean_and_knits_the_mesh(mesh)[0]
    rackings = {int(line.split()[1]) for line in program.splitlines() if line.startswith("rack")}
    assert max(abs(r) for r in rackings) == 3 <= MAX_RACK  # multi-needle fans, in reach


def test_a_widening_faster_than_the_machine_is_refused_naming_the_course():
    # 10 needles more on each side from one course to the next: no fan reaches that far
    levels = [(0.0, -10.0, 10.0), (8.0, -10.0, 10.0), (8.05, -28.0, 28.0), (20.0, -28.0, 28.0)]
    with pytest.raises(CoverError, match=r"cover strip: course 6 \(8\.1 mm up the pattern\) "
                       r"widens faster than knitting can follow"):  # fmt: skip
        stitch_mesh(_flat_pattern(levels), GAUGE)


@pytest.mark.parametrize("factor", [1.0, 1.3])
def test_the_egg_covers_follow_their_widened_tips(factor):
    """The egg's tips are 1.5× wide; widened 1.3× more (about 2×), each finger cover's courses
    still hold the pattern's width within a stitch (the tip flap's steep drop included)."""
    design, record = load_design(ROOT / "examples" / "egg.json")
    assembly = assemble(design)
    shape = shape_from_record(assembly, record.shape, "egg")
    if factor != 1.0:
        shape = apply_edit(assembly, shape, Edit("widen", part="t9", by=factor))
    assert isinstance(shape, Shape) and record.sensors is not None
    points = knit_points(assembly, shape)
    cover = record.sensors.covers[0]
    mesh = cover_mesh(assembly, points, cover)
    h, w = mesh.course_height, mesh.gauge.stitch_width
    for course in mesh.courses:
        y = (course.index + 0.5) * h
        ends = [x for p in mesh.pattern.patches for x in _edges_at(p.flat, y)]
        assert abs(course.count - (max(ends) - min(ends)) / w) <= 1, course
    _runs_clean_and_knits_the_mesh(mesh)
