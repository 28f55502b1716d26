"""The stitch mesh of a cover: every face one real stitch, sized by the yarn gauge.

Courses are rows of the flat pattern, one course height apart (the pattern's height divided
evenly). Each course holds as many stitches as its length does, on consecutive needles of one
bed; needle ``n`` spans ``n`` to ``n + 1`` stitch widths across the pattern. Where the count
changes, the edges shape as a flat V-bed knits them (``shaping``): several needles a course by
fanning edge loops out or in through the back bed, or a chain bind-off for a steep drop; an
increase is a pentagon with one stitch below and two above, a decrease one with two below and one
above. A course is as wide as the pattern there, within one stitch; a pattern that widens faster
than the machine can follow is refused, naming the course.

Course 0 sits on the cast-on; the last course is bound off. Each face keeps where it is on the
hand (position and outward normal) through the pattern's patches.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Final, Literal

import numpy as np
from numpy.typing import NDArray

from handloom.discrete import TOLERANCE, exceeds, nearest
from handloom.knit.cover import CoverError, Pattern, pattern_points_to_hand
from handloom.knit.shaping import MAX_RACK, Course, course_faces, shape_edges, shaped_needles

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
        return shaped_needles(now, following, "left") | shaped_needles(now, following, "right")

    def counts(self) -> dict[StitchKind, int]:
        out: dict[StitchKind, int] = {"knit": 0, "increase": 0, "decrease": 0}
        for s in self.stitches:
            out[s.kind] += 1
        return out


def _course_span(pattern: Pattern, y: float, course: int = 0) -> tuple[float, float]:
    name = pattern.cover.name
    spans = []
    for index, patch in enumerate(pattern.patches):
        (x0, y0), (x1, _), (x2, y2), (x3, _) = patch.flat
        if y2 - y0 <= TOLERANCE:
            continue

        def what(end: str, index: int = index) -> str:
            return f"cover {name}: course {course} ({y:.3f} mm up), the {end} of patch {index}"

        if not exceeds(y0, y, lambda: what("bottom")) and not exceeds(y, y2, lambda: what("top")):
            v = (y - y0) / (y2 - y0)
            spans.append((x0 + v * (x3 - x0), x1 + v * (x2 - x1)))
    if not spans:
        raise CoverError(f"cover {pattern.cover.name}: the pattern has a gap at {y:.1f} mm")
    spans.sort()
    left, right = spans[0]
    for a, b in spans[1:]:
        if exceeds(a, right, f"cover {name}: course {course}, a gap at {right:.3f} mm across"):
            raise CoverError(
                f"cover {pattern.cover.name}: at {y:.1f} mm up the pattern the course would be "
                "in two pieces; a cover's courses must each be one piece"
            )
        right = max(right, b)
    return left, right


def _refuse_lagging(
    pattern: Pattern, courses: list[Course], spans: list[tuple[float, float]], h: float, w: float
) -> None:
    """Refuse a cover whose knitting cannot keep within a stitch of its pattern's width (spans
    in needles): the shape changes faster than the edges can be shaped."""
    for course, (left, right) in zip(courses, spans, strict=True):
        off = f"cover {pattern.cover.name}: course {course.index}, its width off the pattern's"
        if not exceeds(abs(course.count - (right - left)) * w, w, off):
            continue
        k = course.index
        gap = {"left": course.left - left, "right": right - (course.right + 1)}
        side = max(gap, key=lambda s: abs(gap[s]))
        how = "widens" if gap[side] > 0 else "narrows"
        before = courses[k - 1].count if k else 0
        raise CoverError(
            f"cover {pattern.cover.name}: course {k} ({(k + 0.5) * h:.1f} mm up the pattern) "
            f"{how} faster than knitting can follow: it needs {right - left:.1f} stitches after "
            f"{before}, and a course's edge can gain at most {MAX_RACK} needles (the machine "
            f"racks {MAX_RACK}); it would knit {course.count}. Widen the shape more gradually"
        )


def stitch_mesh(pattern: Pattern, gauge: Gauge | None = None) -> StitchMesh:
    gauge = gauge or Gauge()
    w = gauge.stitch_width
    height = pattern.height
    name = pattern.cover.name
    count = max(2, nearest(height, gauge.course_height, f"cover {name}: its course count"))
    h = height / count
    spans = [_course_span(pattern, (k + 0.5) * h, k) for k in range(count)]
    targets = [
        (nearest(a, w, f"cover {name}: course {k}, its left edge"),
         nearest(b, w, f"cover {name}: course {k}, its right edge") - 1)
        for k, (a, b) in enumerate(spans)
    ]  # fmt: skip
    narrow = next((k for k, (a, b) in enumerate(targets) if b - a < 1), None)
    if narrow is not None:
        raise CoverError(
            f"cover {pattern.cover.name}: at {(narrow + 0.5) * h:.1f} mm up the pattern it is "
            f"narrower than two stitches of {w:.2f} mm; a finer gauge would knit it"
        )
    offset = NEEDLE_MARGIN - min(t[0] for t in targets)
    courses = shape_edges([(a + offset, b + offset) for a, b in targets])
    _refuse_lagging(pattern, courses, [(a / w + offset, b / w + offset) for a, b in spans], h, w)
    widest = max(c.right for c in courses) + NEEDLE_MARGIN
    if widest > BED_NEEDLES:
        raise CoverError(
            f"cover {pattern.cover.name}: {widest} needles do not fit the machine's "
            f"{BED_NEEDLES}; a coarser gauge or a smaller cover would"
        )

    def corner(course_line: int, needle_line: int) -> tuple[float, float]:
        return ((needle_line - offset) * w, course_line * h)

    faces: list[tuple[int, int, StitchKind, Array]] = []
    holds: list[tuple[int, ...]] = []
    for k, course in enumerate(courses):
        for face in course_faces(courses[k - 1] if k else None, course):
            low, high = min(face.below), max(face.below) + 1
            bottom = [corner(k, n) for n in range(low, high + 1)]
            top = [corner(k + 1, n) for n in range(max(face.holds) + 1, min(face.holds) - 1, -1)]
            faces.append((k, face.needle, face.kind, np.array(bottom + top)))
            holds.append(face.holds)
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
        for needle in holds[index]:
            by_place[(k, needle)] = index
    return StitchMesh(pattern, gauge, h, tuple(courses), tuple(stitches), by_place)
