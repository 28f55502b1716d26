"""The sensing matrix that realises a selection of stitches.

One knitted layer carries the sensing fibre along courses (rows), the other along wales
(columns); a sensing point is where a row crosses a column. Each selected stitch puts a row in
its course and a column on its needle. A line must reach the fabric's edge to be wired out, so
a row runs from its exit edge (left or right) to the farthest selected stitch it serves, and a
column from its exit edge (the cast-on below or the bind-off above, or where its wale starts or
ends at a shaped edge) to the farthest selected stitch. The exits are chosen to make as few
crossings that nobody asked for as possible (exactly: every choice of column exits is tried, and
each row then takes its better side); those that remain are reported.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Final, Literal

from handloom.knit.cover import CoverError
from handloom.knit.stitch_mesh import StitchMesh

MAX_COLUMNS: Final = 9  # each column's fibre has its own carrier: 10 carriers, one for the yarn


@dataclass(frozen=True)
class Row:
    """A fibre inlaid along ``course`` over needles ``span`` (inclusive), wired out ``exit``."""

    course: int
    span: tuple[int, int]
    exit: Literal["left", "right"]


@dataclass(frozen=True)
class Column:
    """A fibre inlaid along the wale of ``needle`` over courses ``span``, wired out ``exit``."""

    needle: int
    span: tuple[int, int]
    exit: Literal["bottom", "top"]


@dataclass(frozen=True)
class SensorMatrix:
    rows: tuple[Row, ...]
    columns: tuple[Column, ...]
    points: tuple[tuple[int, int], ...]  # (row index, column index) of every crossing
    asked: frozenset[tuple[int, int]]  # (course, needle) the designer selected

    def crossing_stitch(self, row: int, column: int) -> tuple[int, int]:
        return (self.rows[row].course, self.columns[column].needle)

    @property
    def unasked(self) -> tuple[tuple[int, int], ...]:
        return tuple(p for p in self.points if self.crossing_stitch(*p) not in self.asked)


def _needles(mesh: StitchMesh, course: int) -> str:
    if not 0 <= course < len(mesh.courses):
        return "none"
    c = mesh.courses[course]
    return f"{c.left}–{c.right}"


def _wale_run(mesh: StitchMesh, needle: int, courses: list[int]) -> tuple[int, int]:
    """The run of consecutive courses holding ``needle`` that contains all of ``courses``."""
    has = [c.left <= needle <= c.right for c in mesh.courses]
    lo, hi = min(courses), max(courses)
    if not all(has[lo : hi + 1]):
        raise CoverError(
            f"cover {mesh.pattern.cover.name}: needle {needle} leaves the fabric between courses "
            f"{lo} and {hi}, so one column cannot reach both selected stitches"
        )
    while lo > 0 and has[lo - 1]:
        lo -= 1
    while hi + 1 < len(has) and has[hi + 1]:
        hi += 1
    return lo, hi


def sensor_matrix(mesh: StitchMesh, selected: list[tuple[int, int]]) -> SensorMatrix:
    """Rows, columns and crossings for the selected (course, needle) stitches."""
    name = mesh.pattern.cover.name
    for course, needle in selected:
        if mesh.stitch_at(course, needle) is None:
            raise CoverError(
                f"cover {name}: there is no stitch at course {course}, needle {needle} "
                + (
                    f"(course {course} has needles {_needles(mesh, course)})"
                    if 0 <= course < len(mesh.courses)
                    else f"(the pattern has courses 0–{len(mesh.courses) - 1})"
                )
            )
    # both loops of an increase face are one stitch: take the face's own needle
    chosen = sorted({(c, mesh.stitches[mesh.by_place[(c, n)]].needle) for c, n in selected})
    row_courses = sorted({c for c, _ in chosen})
    col_needles = sorted({n for _, n in chosen})
    if len(col_needles) > MAX_COLUMNS:
        raise CoverError(
            f"cover {name}: the selection needs {len(col_needles)} columns; each column's fibre "
            f"needs its own yarn carrier, so one cover can have at most {MAX_COLUMNS}"
        )
    in_row = {c: [n for cc, n in chosen if cc == c] for c in row_courses}
    in_col = {n: [c for c, nn in chosen if nn == n] for n in col_needles}
    runs = {n: _wale_run(mesh, n, in_col[n]) for n in col_needles}

    def row_span(course: int, exit: str) -> tuple[int, int]:
        c = mesh.courses[course]
        return (c.left, max(in_row[course])) if exit == "left" else (min(in_row[course]), c.right)

    def quiet(course: int, needle: int) -> bool:
        return needle not in mesh.shaped_after(course)

    def col_span(needle: int, exit: str) -> tuple[int, int] | None:
        """The column's courses toward ``exit``: they start and end on courses where its needle
        is not shaped next (a tuck there would ride along with a moved loop), or None."""
        run_lo, run_hi = runs[needle]
        first, last = min(in_col[needle]), max(in_col[needle])
        if exit == "bottom":
            starts = [k for k in range(run_lo, first + 1) if quiet(k, needle)]
        else:
            starts = [k for k in range(first, run_lo - 1, -1) if quiet(k, needle)]
        if exit == "bottom":
            ends = [k for k in range(last, run_hi + 1) if quiet(k, needle)]
        else:
            ends = [k for k in range(run_hi, last - 1, -1) if quiet(k, needle)]
        return (starts[0], ends[0]) if starts and ends else None

    for needle in col_needles:
        if col_span(needle, "bottom") is None and col_span(needle, "top") is None:
            course = max(in_col[needle])
            raise CoverError(
                f"cover {name}: the stitch at course {course}, needle {needle} is on an edge the "
                "next course shapes, where no column fibre can be held: choose one a needle in"
            )

    asked = frozenset(chosen)
    best: tuple[tuple[int, int], list[Row], list[Column]] | None = None
    for exits in product(("bottom", "top"), repeat=len(col_needles)):
        spans = [col_span(n, e) for n, e in zip(col_needles, exits, strict=True)]
        if any(span is None for span in spans):
            continue
        columns = [
            Column(n, span, e)  # type: ignore[arg-type]
            for n, span, e in zip(col_needles, spans, exits, strict=True)
            if span is not None
        ]
        rows, extra, length = [], 0, 0
        for course in row_courses:
            options = []
            for exit in ("left", "right"):
                span = row_span(course, exit)
                crossed = [
                    col for col in columns
                    if span[0] <= col.needle <= span[1] and col.span[0] <= course <= col.span[1]
                ]  # fmt: skip
                unasked = sum((course, col.needle) not in asked for col in crossed)
                options.append((unasked, span[1] - span[0], exit, span))
            unasked, size, exit, span = min(options)
            rows.append(Row(course, span, exit))  # type: ignore[arg-type]
            extra += unasked
            length += size
        length += sum(col.span[1] - col.span[0] for col in columns)
        if best is None or (extra, length) < best[0]:
            best = ((extra, length), rows, columns)
    assert best is not None
    _, rows, columns = best
    points = tuple(
        (i, j)
        for i, row in enumerate(rows)
        for j, col in enumerate(columns)
        if row.span[0] <= col.needle <= row.span[1] and col.span[0] <= row.course <= col.span[1]
    )
    return SensorMatrix(tuple(rows), tuple(columns), points, asked)
