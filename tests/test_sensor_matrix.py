"""Sensing matrices: every selected stitch becomes a crossing, fibres reach the edge, and the
crossings nobody asked for are as few as any choice of wire exits allows (and reported)."""

from __future__ import annotations

from itertools import product

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT
from handloom.design_file import load_design
from handloom.knit.cover import CoverError, CoverSpec, knit_points, unfold
from handloom.knit.sensor_matrix import MAX_COLUMNS, sensor_matrix
from handloom.knit.stitch_mesh import StitchMesh, stitch_mesh
from handloom.parts.assembly import assemble


def _mesh() -> StitchMesh:
    design, _ = load_design(ROOT / "examples" / "wing_screw.json")
    assembly = assemble(design)
    spec = CoverSpec("c", ("left", "palmar", "right"), start="s2")
    return stitch_mesh(unfold(assembly, knit_points(assembly), spec))


MESH = _mesh()


def _crossings(mesh, rows, cols, row_exits, col_exits):
    """All crossings for given exits, the slow way."""
    points = set()
    for course, exit_r in zip(rows, row_exits, strict=True):
        mine = [n for c, n in SELECTED if c == course]
        c = mesh.courses[course]
        span = (c.left, max(mine)) if exit_r == "left" else (min(mine), c.right)
        for needle, exit_c in zip(cols, col_exits, strict=True):
            theirs = [k for k, n in SELECTED if n == needle]
            col = (0, max(theirs)) if exit_c == "bottom" else (min(theirs), len(mesh.courses) - 1)
            if span[0] <= needle <= span[1] and col[0] <= course <= col[1]:
                points.add((course, needle))
    return points


SELECTED: list[tuple[int, int]] = []


def test_a_grid_selection_makes_exactly_its_points():
    chosen = [(c, n) for c in (20, 40, 60) for n in (18, 22)]
    matrix = sensor_matrix(MESH, chosen)
    assert len(matrix.rows) == 3 and len(matrix.columns) == 2
    assert {matrix.crossing_stitch(i, j) for i, j in matrix.points} == set(chosen)
    assert matrix.unasked == ()
    for row in matrix.rows:  # every row reaches an edge of its course
        course = MESH.courses[row.course]
        assert row.span[0] == course.left if row.exit == "left" else row.span[1] == course.right
    for col in matrix.columns:
        assert col.span[0] == 0 if col.exit == "bottom" else col.span[1] == len(MESH.courses) - 1


def test_an_unavoidable_extra_crossing_is_reported():
    # a column with points above and below row 40, and row 40 with points either side of it:
    # they cross whatever the exits
    chosen = [(20, 20), (60, 20), (40, 15), (40, 25)]  # within the 72 courses
    matrix = sensor_matrix(MESH, chosen)
    assert [matrix.crossing_stitch(*p) for p in matrix.unasked] == [(40, 20)]
    assert {matrix.crossing_stitch(i, j) for i, j in matrix.points} >= set(chosen)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(
    st.lists(
        st.tuples(st.integers(2, 70), st.sampled_from([13, 16, 19, 22, 25, 28])),
        min_size=1,
        max_size=6,
        unique=True,
    )
)
def test_the_exits_chosen_make_the_fewest_extra_crossings(chosen):
    matrix = sensor_matrix(MESH, chosen)
    realised = {matrix.crossing_stitch(i, j) for i, j in matrix.points}
    assert realised >= set(chosen), "every selected stitch is a sensing point"
    SELECTED[:] = sorted(set(chosen))
    rows = sorted({c for c, _ in chosen})
    cols = sorted({n for _, n in chosen})
    best = min(
        len(_crossings(MESH, rows, cols, re, ce) - set(chosen))
        for re in product(("left", "right"), repeat=len(rows))
        for ce in product(("bottom", "top"), repeat=len(cols))
    )
    assert len(matrix.unasked) == best


def test_selections_it_cannot_realise_say_why():
    with pytest.raises(CoverError, match="no stitch at course 5, needle 2"):
        sensor_matrix(MESH, [(5, 2)])
    too_many = [(30, 11 + 2 * k) for k in range(MAX_COLUMNS + 1)]
    with pytest.raises(CoverError, match="its own yarn carrier"):
        sensor_matrix(MESH, too_many)


def test_both_loops_of_an_increase_face_are_one_sensing_point():
    from handloom.shape.record import shape_from_record

    design, record = load_design(ROOT / "examples" / "egg.json")
    assembly = assemble(design)
    points = knit_points(assembly, shape_from_record(assembly, record.shape, "egg"))
    mesh = stitch_mesh(unfold(assembly, points, CoverSpec("c", ("palmar",), start="j7")))
    checked = 0
    for face in (s for s in mesh.stitches if s.kind == "increase"):
        loops = [place for place, index in mesh.by_place.items() if index == face.id]
        assert len(loops) == 2
        matrix = sensor_matrix(mesh, loops)
        assert len(matrix.rows) == 1 and len(matrix.columns) == 1 and len(matrix.points) == 1
        assert matrix.asked == {(face.course, face.needle)}
        checked += 1
    assert checked, "the egg's wide tips make increases"
