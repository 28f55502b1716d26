"""Knitout for one layer of a sensor cover: the stitch mesh as single jersey on the front bed,
with the sensing fibre inlaid by its own carriers.

Yarn (carrier 1): inserted with the hook, alternating-tuck cast-on, courses back and forth with
the edges shaped as the stitch mesh says (``shaping``: edge loops fanned out or in through the
back bed, at most the machine's racking apart, with a tuck on each needle a fan-out leaves empty;
a chain bind-off for steep drops, before the course at the edge it starts from, after it at the
other, the yarn carried out there by a miss), a chain bind-off at the top, out.

Sensing fibre, ``rows`` layer: after the course of each row, carrier 2 comes in on the hook,
tucks every ``inlay_interval`` needles across the row's span (leftward, as the hook requires;
both ends always), and goes out: each row is its own length of fibre, cut at both ends. The
next course's knits hold the tucks. No tuck goes on a needle the next course shapes (a loop
moved with a tuck riding along would stack more loops on one needle than it holds).

``columns`` layer: each column has its own carrier (2, 3, …) that tucks on its needle every
``inlay_interval`` courses of its span, back and forth, so the fibre runs up the wale.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Final, Literal

from handloom.errors import HandloomError
from handloom.knit.sensor_matrix import Row, SensorMatrix
from handloom.knit.shaping import EDGES, Course, course_faces, fan_moves
from handloom.knit.stitch_mesh import StitchMesh

Layer = Literal["rows", "columns"]
YARN: Final = 1
TAIL_STITCHES: Final = 2  # knits on the last bind-off loop, so it can be knotted


@dataclass(frozen=True)
class KnitSettings:
    """Machine settings: the fibre is tucked every ``inlay_interval`` needles (rows) or courses
    (columns); ``stitch_number`` is the SWG's loop-length setting for every knitting pass
    (``x-stitch-number``, the DAT's R6; transfers keep 0)."""

    inlay_interval: int = 2
    stitch_number: int = 5
    machine: str = "SWG091N2"
    gauge: int = 15

    def __post_init__(self) -> None:
        if not 0 <= self.stitch_number <= 255:  # one byte in the DAT's stitch-number line
            raise KnitSettingsError(f"stitch number {self.stitch_number}: it must be 0 to 255")


class KnitSettingsError(HandloomError):
    """A knitting setting the machine files cannot hold; the message names it."""


class _Program:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.rack_now = 0
        self.last_direction: dict[int, str] = {}

    def op(self, line: str) -> None:
        self.lines.append(line)

    def rack(self, r: int) -> None:
        if r != self.rack_now:
            self.lines.append(f"rack {r}")
            self.rack_now = r

    def fan(self, moves: list[tuple[int, int]]) -> None:
        """Move front loops to other front needles (src, dst) at once: all to the back bed at
        racking 0, then back at each racking in turn (the loops keep their order)."""
        if not moves:
            return
        self.rack(0)
        for src, _ in moves:
            self.op(f"xfer f{src} b{src}")
        for shift in sorted({dst - src for src, dst in moves}):
            self.rack(shift)
            for src, dst in moves:
                if dst - src == shift:
                    self.op(f"xfer b{src} f{dst}")
        self.rack(0)

    def move_loop(self, src: int, dst: int) -> None:
        """Front needle ``src``'s loops onto front needle ``dst`` (next to it), via the back."""
        self.rack(0)
        self.op(f"xfer f{src} b{src}")
        self.rack(dst - src)
        self.op(f"xfer b{src} f{dst}")
        self.rack(0)


def _bind_off(p: _Program, needles: list[int], direction: str, carrier: int) -> None:
    """Chain bind-off along ``needles`` (in knitting order): knit one, move it onto the next."""
    for here, there in itertools.pairwise(needles):
        p.op(f"knit {direction} f{here} {carrier}")
        p.move_loop(here, there)


def _between(start: int, end: int) -> list[int]:
    """Needles from ``start`` to ``end``, both included, in that order."""
    step = 1 if end >= start else -1
    return list(range(start, end + step, step))


def knitout(
    mesh: StitchMesh,
    matrix: SensorMatrix,
    layer: Layer,
    settings: KnitSettings | None = None,
    title: str = "",
) -> str:
    settings = settings or KnitSettings()
    p = _Program()
    cover = mesh.pattern.cover.name
    p.op(";!knitout-2")
    p.op(f";;Machine: {settings.machine}")
    p.op(f";;Gauge: {settings.gauge}")
    p.op(";;Carriers: 1 2 3 4 5 6 7 8 9 10")
    p.op(f";{title or 'handloom'}: cover {cover}, {layer} layer")
    p.op(f";{len(mesh.courses)} courses, {mesh.loop_count} stitches; carrier 1: yarn")
    if layer == "rows":
        p.op(f";carrier 2: sensing fibre, {len(matrix.rows)} rows")
    else:
        for j, col in enumerate(matrix.columns):
            p.op(f";carrier {j + 2}: sensing fibre, column {j} (needle {col.needle})")
    p.op(f"x-stitch-number {settings.stitch_number}")
    courses = mesh.courses
    first = courses[0]
    p.op(f"inhook {YARN}")
    needles = list(range(first.right, first.left - 1, -1))
    for n in needles[0::2]:
        p.op(f"tuck - f{n} {YARN}")
    p.op(f"releasehook {YARN}")
    for n in reversed(needles[1::2]):
        p.op(f"tuck + f{n} {YARN}")
    rows = {row.course: row for row in matrix.rows}
    for k, course in enumerate(courses):
        d = course.direction
        prev = courses[k - 1] if k else None
        if prev is not None:
            for side in EDGES:
                p.fan(fan_moves(prev, course, side))
            start = course.starts_on
            if course.binds_off(start):  # the yarn is here: bind off, then knit from the end
                _bind_off(p, _between(prev.edge(start), course.edge(start)), d, YARN)
        new = {f.needle for f in course_faces(prev, course) if f.kind == "increase"} if k else set()
        across = range(course.left, course.right + 1)
        for n in across if d == "+" else reversed(across):
            p.op(f"{'tuck' if n in new else 'knit'} {d} f{n} {YARN}")
        far = course.ends_on
        if prev is not None and course.binds_off(far):
            # the yarn is carried out past the loops to drop, and bound off back in onto the edge
            back = "-" if d == "+" else "+"
            p.op(f"miss {d} f{prev.edge(far)} {YARN}")
            _bind_off(p, _between(prev.edge(far), course.edge(far)), back, YARN)
        # the next course's shaping moves loops off these needles or onto them: a tuck riding
        # along would stack more loops on one needle than it holds
        busy = mesh.shaped_after(k)
        if layer == "rows" and k in rows:
            _inlay_row(p, rows[k], course, busy, settings.inlay_interval)
        if layer == "columns":
            _inlay_columns(p, matrix, k, busy, settings.inlay_interval)
    last = courses[-1]
    d = "-" if last.direction == "+" else "+"
    order = list(range(last.left, last.right + 1))
    chain = order if d == "+" else order[::-1]
    _bind_off(p, chain, d, YARN)
    for i in range(TAIL_STITCHES + 1):
        tail_dir = d if i % 2 == 0 else ("-" if d == "+" else "+")
        p.op(f"knit {tail_dir} f{chain[-1]} {YARN}")
    p.op(f"outhook {YARN}")
    p.op(f"drop f{chain[-1]}")
    return "\n".join(p.lines) + "\n"


def _inlay_row(p: _Program, row: Row, course: Course, busy: set[int], interval: int) -> None:
    """The row's fibre, tucked every ``interval`` needles of its span (both ends; off the
    needles the next course shapes, where it floats instead)."""
    lo, hi = row.span
    tucks = list(range(hi, lo - 1, -interval))
    if tucks[-1] != lo:
        tucks.append(lo)
    held = [n for n in tucks if n not in busy]
    if not held:  # the whole span is being shaped: hold it on the nearest quiet needle
        quiet = [n for n in range(course.left, course.right + 1) if n not in busy]
        held = [min(quiet, key=lambda n: abs(2 * n - lo - hi))] if quiet else tucks[:1]  # exact
    tucks = held
    p.op("inhook 2")
    for n in tucks:
        p.op(f"tuck - f{n} 2")
    p.op("releasehook 2")
    p.op("outhook 2")


def _inlay_columns(
    p: _Program, matrix: SensorMatrix, course: int, busy: set[int], interval: int
) -> None:
    """Each column's carrier tucks on its needle every ``interval`` courses of its span, back and
    forth (skipping a course whose next course shapes that needle)."""
    for j, col in enumerate(matrix.columns):
        lo, hi = col.span
        if not lo <= course <= hi:
            continue
        carrier = j + 2
        due = (course - lo) % interval == 0 or course == hi
        quiet = col.needle not in busy
        if course == lo:
            p.op(f"inhook {carrier}")
            p.op(f"tuck - f{col.needle} {carrier}")
            p.op(f"releasehook {carrier}")
            p.last_direction[carrier] = "-"
        elif due and quiet:
            d = "+" if p.last_direction[carrier] == "-" else "-"
            p.op(f"tuck {d} f{col.needle} {carrier}")
            p.last_direction[carrier] = d
        if course == hi:
            p.op(f"outhook {carrier}")
