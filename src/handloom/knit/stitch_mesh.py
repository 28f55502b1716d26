"""The stitch mesh of a cover: every face one real stitch, sized by the yarn gauge.

Courses are rows of the flat pattern, one course height apart (the pattern's height divided
evenly). Each course holds as many stitches as its length does, on consecutive needles of one
bed; needle ``n`` spans ``n`` to ``n + 1`` stitch widths across the pattern. Where the count
changes, the edges shape, the way a flat V-bed knits them:

* a decrease moves the edge loop onto its neighbour before the course (two loops knit as one: a
  pentagon with two stitches below it and one above);
* an increase tucks one new needle at the end of a course that ends on that edge (the new loop
  and the edge stitch share one pentagon with one stitch below and two above), so an edge grows by
  at most one needle every other course;
* a drop by more than one needle at the edge a course starts from is bound off there.

Course 0 sits on the cast-on; the last course is bound off. Each face keeps where it is on the
hand (position and outward normal) through the pattern's patches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final, Literal

import numpy as np
from numpy.typing import NDArray

from handloom.knit.cover import CoverError, Pattern, pattern_points_to_hand

Array = NDArray[np.float64]
StitchKind = Literal["knit", "increase", "decrease"]
NEEDLE_MARGIN: Final = 10  # empty needles left of the pattern on the machine bed
BED_NEEDLES: Final = 540  # SWG091N2


@dataclass(frozen=True)
class Gauge:
    """The knitter's gauge: stitches and courses per 10 cm of relaxed fabric. The defaults are
    our reading of single jersey in acrylic on the paper's 15-gauge SWG091N2 (the source papers do
    not state theirs): 55 stitches (1.82 mm) and 80 courses (1.25 mm) per 10 cm."""

    stitches_per_10cm: float = 55.0
    courses_per_10cm: float = 80.0

    @property
    def stitch_width(self) -> float:
        return 100.0 / self.stitches_per_10cm

    @property
    def course_height(self) -> float:
        return 100.0 / self.courses_per_10cm


@dataclass(frozen=True)
class Course:
    """Course ``index``: needles ``left`` … ``right``, knitted in ``direction``; what happens at
    each edge before it: ``+1`` a new needle tucked, ``-1`` a transfer decrease, ``-d`` (d ≥ 2)
    a bind-off of d stitches."""

    index: int
    left: int
    right: int
    direction: Literal["+", "-"]
    left_change: int = 0
    right_change: int = 0

    @property
    def count(self) -> int:
        return self.right - self.left + 1


@dataclass(frozen=True)
class Stitch:
    """One face: the stitch at ``needle`` in ``course`` (an increase face also holds the new loop
    beside it). ``polygon`` is its outline on the flat pattern (4 or 5 corners)."""

    id: int
    course: int
    needle: int
    kind: StitchKind
    polygon: Array
    centre: Array
    node: str
    side: str
    position: Array
    normal: Array

    @property
    def loops(self) -> int:
        return 2 if self.kind == "increase" else 1


@dataclass(frozen=True)
class StitchMesh:
    pattern: Pattern
    gauge: Gauge
    course_height: float  # the pattern's height divided evenly into courses
    courses: tuple[Course, ...]
    stitches: tuple[Stitch, ...]
    by_place: dict[tuple[int, int], int] = field(default_factory=dict)

    def stitch_at(self, course: int, needle: int) -> Stitch | None:
        """The face holding the loop made at (course, needle), if the pattern has one there."""
        index = self.by_place.get((course, needle))
        return None if index is None else self.stitches[index]

    @property
    def loop_count(self) -> int:
        """Loops knitted in the courses (the machine must make exactly these)."""
        return sum(c.count for c in self.courses)

    def shaped_after(self, course: int) -> set[int]:
        """The needles whose loops the next course's shaping moves, or moves loops onto: a tuck
        on one of them in ``course`` would ride along and overload a needle."""
        if course + 1 >= len(self.courses):
            return set()
        now, following = self.courses[course], self.courses[course + 1]
        out: set[int] = set()
        if following.right_change < 0:
            out |= set(range(following.right, now.right + 1))
        if following.left_change < 0:
            out |= set(range(now.left, following.left + 1))
        return out

    def counts(self) -> dict[StitchKind, int]:
        out: dict[StitchKind, int] = {"knit": 0, "increase": 0, "decrease": 0}
        for s in self.stitches:
            out[s.kind] += 1
        return out


def _course_span(pattern: Pattern, y: float) -> tuple[float, float]:
    spans = []
    for patch in pattern.patches:
        (x0, y0), (x1, _), (x2, y2), (x3, _) = patch.flat
        if y0 - 1e-9 <= y <= y2 + 1e-9 and y2 > y0:
            v = (y - y0) / (y2 - y0)
            spans.append((x0 + v * (x3 - x0), x1 + v * (x2 - x1)))
    if not spans:
        raise CoverError(f"cover {pattern.cover.name}: the pattern has a gap at {y:.1f} mm")
    spans.sort()
    left, right = spans[0]
    for a, b in spans[1:]:
        if a > right + 1e-6:
            raise CoverError(
                f"cover {pattern.cover.name}: at {y:.1f} mm up the pattern the course would be "
                "in two pieces; a cover's courses must each be one piece"
            )
        right = max(right, b)
    return left, right


def _shape_edges(targets: list[tuple[int, int]]) -> list[Course]:
    """Needles of each course, as close to ``targets`` as a flat V-bed can shape them."""
    courses: list[Course] = []
    for k, (want_left, want_right) in enumerate(targets):
        direction: Literal["+", "-"] = "-" if k % 2 == 0 else "+"
        if k == 0:
            courses.append(Course(0, want_left, want_right, direction))
            continue
        prev = courses[-1]
        left, right, left_change, right_change = prev.left, prev.right, 0, 0
        # right edge: tuck on a course ending there (+), bind off from a course starting there (-)
        if want_right > prev.right and direction == "+":
            right_change = 1
        elif want_right < prev.right:
            drop = prev.right - want_right
            right_change = -drop if drop >= 2 and direction == "-" else -1
        if want_left < prev.left and direction == "-":
            left_change = 1
        elif want_left > prev.left:
            drop = want_left - prev.left
            left_change = -drop if drop >= 2 and direction == "+" else -1
        right += right_change
        left -= left_change
        if right - left < 1:  # keep two needles at least: the edges never cross
            left, right, left_change, right_change = prev.left, prev.right, 0, 0
        courses.append(Course(k, left, right, direction, left_change, right_change))
    return courses


def stitch_mesh(pattern: Pattern, gauge: Gauge | None = None) -> StitchMesh:
    gauge = gauge or Gauge()
    w = gauge.stitch_width
    height = pattern.height
    count = max(2, round(height / gauge.course_height))
    h = height / count
    targets = []
    for k in range(count):
        left, right = _course_span(pattern, (k + 0.5) * h)
        targets.append((math.floor(left / w + 0.5), math.floor(right / w + 0.5) - 1))
    narrow = next((k for k, (a, b) in enumerate(targets) if b - a < 1), None)
    if narrow is not None:
        raise CoverError(
            f"cover {pattern.cover.name}: at {(narrow + 0.5) * h:.1f} mm up the pattern it is "
            f"narrower than two stitches of {w:.2f} mm; a finer gauge would knit it"
        )
    offset = NEEDLE_MARGIN - min(t[0] for t in targets)
    courses = _shape_edges([(a + offset, b + offset) for a, b in targets])
    widest = max(c.right for c in courses) + NEEDLE_MARGIN
    if widest > BED_NEEDLES:
        raise CoverError(
            f"cover {pattern.cover.name}: {widest} needles do not fit the machine's "
            f"{BED_NEEDLES}; a coarser gauge or a smaller cover would"
        )

    def corner(course_line: int, needle_line: int) -> tuple[float, float]:
        return ((needle_line - offset) * w, course_line * h)

    faces: list[tuple[int, int, StitchKind, Array]] = []
    for course in courses:
        k = course.index
        new_right = course.right if course.right_change == 1 else None
        new_left = course.left if course.left_change == 1 else None
        for n in range(course.left, course.right + 1):
            if n in (new_left, new_right):
                continue  # the new loop belongs to its neighbour's increase face
            top = [corner(k + 1, n + 1), corner(k + 1, n)]
            bottom = [corner(k, n), corner(k, n + 1)]
            kind: StitchKind = "knit"
            if k and course.right_change < 0 and n == course.right:
                bottom.append(corner(k, n + 2))  # the loop moved (or bound off) onto it
                kind = "decrease"
            if k and course.left_change < 0 and n == course.left:
                bottom.insert(0, corner(k, n - 1))
                kind = "decrease"
            if n + 1 == new_right:
                top = [corner(k + 1, n + 2), corner(k + 1, n + 1), corner(k + 1, n)]
                kind = "increase"
            if n - 1 == new_left:
                top = [corner(k + 1, n + 1), corner(k + 1, n), corner(k + 1, n - 1)]
                kind = "increase"
            faces.append((k, n, kind, np.array(bottom + top)))
    centres = np.array([polygon.mean(axis=0) for *_, polygon in faces])
    patch_of, positions, normals = pattern_points_to_hand(pattern, centres)
    stitches: list[Stitch] = []
    by_place: dict[tuple[int, int], int] = {}
    for index, (k, n, kind, polygon) in enumerate(faces):
        patch = pattern.patches[int(patch_of[index])]
        stitches.append(
            Stitch(index, k, n, kind, polygon, centres[index], patch.node, patch.side,
                   positions[index], normals[index])
        )  # fmt: skip
        by_place[(k, n)] = index
        course = courses[k]
        if course.right_change == 1 and n + 1 == course.right:
            by_place[(k, n + 1)] = index
        if course.left_change == 1 and n - 1 == course.left:
            by_place[(k, n - 1)] = index
    return StitchMesh(pattern, gauge, h, tuple(courses), tuple(stitches), by_place)
