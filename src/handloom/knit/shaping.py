"""How a cover's edges follow its pattern, course by course, as a flat V-bed can knit them.

Each course may move each edge by several needles:

* **widen** by ``m`` (at most the machine's racking, 4): the edge's outer ``m`` loops fan out
  through the back bed, the outermost by ``m`` needles, the next by ``m - 1``, …, leaving one
  empty needle inside each moved loop; the course tucks those (each increase a pentagon with one
  loop below and two above);
* **narrow** by ``m`` (at most 4): the outer ``2m`` loops fan in by pairs, so ``m`` needles
  each hold two loops, which the course knits as one (a pentagon with two below, one above);
* **narrow** by more: a chain bind-off. At the edge the course starts from it runs before the
  course; at the other edge, where the yarn only arrives at the end of the course, the yarn is
  carried out along the loops to drop and the chain runs back in, onto the new edge, after the
  course. Each bound-off stretch is one edge of the fabric.

No transfer racks further than the machine can, and no needle holds more than two yarn loops.
Widening faster than 4 needles a course at an edge (or than the edge has loops to fan out)
cannot be knitted: the cover is refused, naming the course.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

MAX_RACK: Final = 4  # the SWG091N2's racking limit (virtual_knitting_machine: maximum_rack)
MAX_FLOAT: Final = 20  # the longest float the machine allows (maximum_float): a carried bind-off
Side = Literal["left", "right"]
EDGES: Final[tuple[Side, Side]] = ("left", "right")


@dataclass(frozen=True)
class Course:
    """Course ``index``: needles ``left`` … ``right``, knitted in ``direction``; how each edge
    moved from the course before: ``+m`` widened (fan-out), ``-m`` narrowed (fan-in, or bound
    off when ``*_bind_off``)."""

    index: int
    left: int
    right: int
    direction: Literal["+", "-"]
    left_change: int = 0
    right_change: int = 0
    left_bind_off: bool = False
    right_bind_off: bool = False

    @property
    def count(self) -> int:
        return self.right - self.left + 1

    @property
    def starts_on(self) -> Side:
        """The edge the yarn is at when the course begins."""
        return "right" if self.direction == "-" else "left"

    @property
    def ends_on(self) -> Side:
        return "left" if self.direction == "-" else "right"

    def change(self, side: Side) -> int:
        return self.left_change if side == "left" else self.right_change

    def binds_off(self, side: Side) -> bool:
        return self.left_bind_off if side == "left" else self.right_bind_off

    def edge(self, side: Side) -> int:
        return self.left if side == "left" else self.right


def outward(side: Side) -> int:
    return -1 if side == "left" else 1


def fan_moves(prev: Course, course: Course, side: Side) -> list[tuple[int, int]]:
    """The loops the edge's fan moves before ``course``: (from needle, to needle), front bed."""
    change, out, edge = course.change(side), outward(side), prev.edge(side)
    if course.binds_off(side) or change == 0:
        return []
    if change > 0:  # loop i in from the edge moves out by m - i
        return [(edge - out * i, edge - out * i + out * (change - i)) for i in range(change)]
    m = -change
    moves = []
    for j in range(m):  # pair j (0 innermost) lands on the needle m - 1 - j... in from the edge
        land = edge - out * (2 * m - 1 - j)
        for loop in (edge - out * (2 * m - 1 - 2 * j), edge - out * (2 * m - 2 - 2 * j)):
            if loop != land:
                moves.append((loop, land))
    return moves


def shaped_needles(prev: Course, course: Course, side: Side) -> set[int]:
    """Needles of ``prev`` whose loops ``course``'s shaping at ``side`` moves or moves onto."""
    change, out, edge = course.change(side), outward(side), prev.edge(side)
    if change == 0:
        return set()
    if course.binds_off(side):
        reach = -change
    elif change > 0:
        reach = change - 1
    else:
        reach = -2 * change - 1
    return {edge - out * i for i in range(reach + 1)}


def loops_used(change: int, bind_off: bool) -> int:
    """Loops of the course before that an edge's shaping takes (they must not overlap)."""
    if change == 0:
        return 0
    if bind_off:
        return -change + 1  # the dropped loops and the needle the chain ends on
    return change if change > 0 else -2 * change


def _edge_step(want: int, now: int, side: Side) -> tuple[int, bool]:
    """The change toward ``want`` from ``now`` at one edge, and whether it binds off."""
    grow = (want - now) * outward(side)
    if grow > 0:
        return min(grow, MAX_RACK), False
    if grow < -MAX_RACK:
        return max(grow, -MAX_FLOAT), True
    return grow, False


def _ease(change: int, bind_off: bool, carried: bool) -> tuple[int, bool]:
    """One needle less of shaping at an edge (a short bind-off becomes a fan-in, unless the
    edge's needle cannot take one)."""
    change += -1 if change > 0 else 1
    return change, bind_off and change < 0 and (carried or change < -MAX_RACK)


def shape_edges(targets: list[tuple[int, int]]) -> list[Course]:
    """Needles of each course, as close to ``targets`` as the machine can shape them."""
    courses: list[Course] = []
    carried: set[Side] = set()  # edges bound off after the course before (see below)
    for k, (want_left, want_right) in enumerate(targets):
        direction: Literal["+", "-"] = "-" if k % 2 == 0 else "+"
        if k == 0:
            courses.append(Course(0, want_left, want_right, direction))
            continue
        prev = courses[-1]
        left, left_off = _edge_step(want_left, prev.left, "left")
        right, right_off = _edge_step(want_right, prev.right, "right")
        # a needle holding a carried bind-off's end already holds two loops: no fan-in onto it,
        # so a narrowing there binds off (the yarn starts there: any count of needles will do)
        left_off = left_off or ("left" in carried and left < 0)
        right_off = right_off or ("right" in carried and right < 0)
        # the two edges' shaping may not share loops, and at least two needles stay
        while (
            loops_used(left, left_off) + loops_used(right, right_off) > prev.count
            or prev.count + left + right < 2
        ):
            if abs(left) >= abs(right):
                left, left_off = _ease(left, left_off, "left" in carried)
            else:
                right, right_off = _ease(right, right_off, "right" in carried)
        course = Course(
            k, prev.left - left, prev.right + right, direction, left, right, left_off, right_off
        )
        carried = {s for s in EDGES if course.binds_off(s) and s == course.ends_on}
        courses.append(course)
    return courses


@dataclass(frozen=True)
class FaceSpan:
    """One stitch of a course, in needles: the loops it is pulled through (``below``, of the
    course before) and the loops it makes (``holds``); ``needle`` names it."""

    needle: int
    kind: Literal["knit", "increase", "decrease"]
    below: tuple[int, ...]
    holds: tuple[int, ...]


def _edge_faces(prev: Course, course: Course, side: Side) -> tuple[list[FaceSpan], set[int]]:
    """The shaped faces at one edge, and the needles of ``prev`` they are pulled through."""
    change, out, edge = course.change(side), outward(side), prev.edge(side)
    faces: list[FaceSpan] = []
    if change == 0:
        return faces, set()
    if course.binds_off(side):
        new_edge = course.edge(side)
        started = side == course.starts_on  # the chain ends on the new edge before the course
        below = (new_edge, new_edge + out) if started else (new_edge,)
        faces.append(FaceSpan(new_edge, "decrease" if started else "knit", below, (new_edge,)))
        return faces, set(range(min(new_edge, edge), max(new_edge, edge) + 1))
    if change > 0:
        for i in range(change):
            source = edge - out * i
            land = source + out * (change - i)
            faces.append(FaceSpan(land - out, "increase", (source,), (land - out, land)))
        return faces, {edge - out * i for i in range(change)}
    m = -change
    for j in range(m):
        loops = (edge - out * (2 * m - 1 - 2 * j), edge - out * (2 * m - 2 - 2 * j))
        land = edge - out * (2 * m - 1 - j)
        faces.append(FaceSpan(land, "decrease", loops, (land,)))
    return faces, {edge - out * i for i in range(2 * m)}


def course_faces(prev: Course | None, course: Course) -> list[FaceSpan]:
    """Every stitch of ``course``, left to right (on the cast-on when ``prev`` is None)."""
    if prev is None:
        return [FaceSpan(n, "knit", (n,), (n,)) for n in range(course.left, course.right + 1)]
    left_faces, left_used = _edge_faces(prev, course, "left")
    right_faces, right_used = _edge_faces(prev, course, "right")
    middle = [
        FaceSpan(n, "knit", (n,), (n,))
        for n in range(prev.left, prev.right + 1)
        if n not in left_used and n not in right_used
    ]
    return sorted(left_faces + middle + right_faces, key=lambda f: f.needle)
